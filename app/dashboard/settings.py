"""``Settings``: everything the panel sets for the main run (the task, the robot, its controller,
the disturbances, the switching rule, the speed); the simulation thread owns the current copy."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

from .controller_settings import ControllerSettings, fold_controller_fields

#: the dashboard's switching rule: follow above F_cr or V_cr, leave following only below
#: (1 − HYSTERESIS) × F_cr and V_cr, and stay in a mode at least DWELL_S. Measured on the paper arm
#: (a wrist dragged at 0.5–2 cm/s for 15 s): the paper's rule (h = 0, no dwell) switches 20–33
#: times, h = 0.5 still 11–18, h = 0.9 with a 0.5 s dwell once. The "paper's rule" checkbox
#: restores h = 0 and no dwell.
HYSTERESIS = 0.9
DWELL_S = 0.5  # [s]


@dataclass(frozen=True)
class Settings:
    """Everything the panel sets; the controller is one ``ControllerSettings``."""

    mode: str = "drag"
    robot: str = "paper-arm"
    controller: ControllerSettings = field(default_factory=ControllerSettings)
    delay_ms: float = 0.0
    applies_to: str = "adaptive"
    noise: float = 0.0
    base_motion: bool = False
    f_cr: float = 0.05
    v_cr: float = 0.05
    alpha: float = 1.0
    paper_rule: bool = False  # True: the paper's switching rule (no hysteresis, no dwell)
    speed: float = 1.0

    def with_(self, **changes) -> "Settings":
        """A copy with ``changes``; a controller field's name (``log10_gamma=6``) changes the controller."""
        return replace(self, **fold_controller_fields(changes, self.controller))

    @property
    def hysteresis(self) -> float:
        return 0.0 if self.paper_rule else HYSTERESIS

    @property
    def min_dwell(self) -> float:
        """[s]"""
        return 0.0 if self.paper_rule else DWELL_S

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


#: settings whose change rebuilds the simulation (the others act live)
REBUILD = {"mode", "robot"}
