"""The ghost: an optional second controller run in lockstep with the main run, drawn translucent.

It is a second ``Simulation`` (a batch of one), not a second row of the main run's batch: the
engine's batch has one controller type, and the ghost's type may differ. The loop steps it right
after the main run in the same tick, to the same control period, so both see the same reference,
the same disturbances (the same scenario: the same seed and noise stream, base motion, the delay
ramped alike) and the same wrist positions; in command following it has its own IK (eq. 35 on its
own q), force sensor and switching supervisor (its own task).

- Built with the main run (Reset, a new task or robot): the same settings, the ghost's controller.
- Turned on mid-run, or restarted after it froze: a fork of the main run's state at that moment
  (``Simulation.fork``: plant, delay-line history, noise streams, task) with the ghost's controller
  swapped in where it differs (a new type starts from r̂ = r, as the main run's does).
- A ghost that diverges or raises is frozen: it keeps its last good pose and says why; the main
  run never notices. Nothing here writes to the main Simulation.
"""

from __future__ import annotations

import logging
import traceback
from dataclasses import dataclass, field, replace

import numpy as np

from app.sim import Simulation

from .allowed_values import RefusedValue, flag
from .controller_settings import ControllerSettings, fold_controller_fields
from .live_changes import apply_controller, apply_disturbances
from .live_scenario import build_simulation
from .running_rms import RunningRms
from .settings import Settings
from .status import short_reason

log = logging.getLogger("l1arm.dashboard")


@dataclass(frozen=True)
class GhostSettings:
    """What the ghost's folder sets: on or off, and its controller (the type that differs most at a
    glance by default: pd sags under gravity)."""

    on: bool = False
    controller: ControllerSettings = field(default_factory=lambda: ControllerSettings(controller_type="pd"))

    def __post_init__(self):
        flag("ghost on", self.on)
        if not isinstance(self.controller, ControllerSettings):
            raise RefusedValue("ghost controller", self.controller, "a ControllerSettings")

    def with_(self, **changes) -> "GhostSettings":
        """A copy with ``changes``; a controller field's name (``k_d=8``) changes the controller."""
        return replace(self, **fold_controller_fields(changes, self.controller))

    def controller_of(self, main: Settings) -> Settings:
        """The main settings with the ghost's controller: the ghost's run is this scenario."""
        return main.with_(controller=self.controller)


class Ghost:
    """Explicit state: the settings, the ghost's Simulation (None when off), why it froze ("" if it
    runs), its last good pose (Pinocchio order) and the errors it raised."""

    def __init__(self, settings: GhostSettings | None = None):
        self.settings = settings if settings is not None else GhostSettings()
        self.sim: Simulation | None = None
        self.frozen_reason = ""
        self.q_pin: np.ndarray | None = None
        self.errors = 0
        self.original_from: float | None = None  # [s] the ghost is the original run of a branch made here
        self._replay: list = []  # the original's inputs still to apply: (period, function of the run)
        self.rms: RunningRms | None = None  # q − qd since the ghost (re)started

    @property
    def running(self) -> bool:
        return self.sim is not None and not self.frozen_reason

    def tasks(self, main: Simulation) -> list:
        """The tasks a wrist drag or the attach box acts on: the main run's, then the ghost's (not
        while it replays the original run's own inputs)."""
        return [main.task] + ([self.sim.task] if self.running and not self._replay else [])

    def start_original(self, sim: Simulation, inputs: list, settings: GhostSettings, t_branch: float) -> None:
        """After a branch: the ghost is the original run from the branch point (``sim``, at that
        period), replaying the original's inputs (``inputs``: (period, function)) at their periods,
        so that it goes on bit for bit as the original did; it follows no live change."""
        self.settings, self.sim, self.frozen_reason = settings, sim, ""
        self._replay, self.original_from = list(inputs), t_branch
        self._restarted()
        self._keep_pose()

    # -- life cycle -------------------------------------------------------------------------
    def rebuild(self, main: Settings, robot) -> None:
        """With the main run's rebuild: a fresh run of the same settings with the ghost's controller."""
        self.frozen_reason, self._replay, self.original_from = "", [], None
        self.sim = build_simulation(self.settings.controller_of(main), robot) if self.settings.on else None
        self._restarted()
        self._keep_pose()

    def take(self, values: dict, main_sim: Simulation, main: Settings) -> bool:
        """Pop the inbox's "ghost.<field>" values out of ``values`` and apply them; whether any came."""
        changes = {k.split(".", 1)[1]: values.pop(k) for k in [k for k in values if k.startswith("ghost.")]}
        if changes:
            self.apply(changes, main_sim, main)
        return bool(changes)

    def apply(self, changes: dict, main_sim: Simulation, main: Settings) -> None:
        """New ghost settings ("on", "controller"; validated by ``GhostSettings``): off drops the ghost; on (or a change
        while frozen) forks the main run; a change while running swaps its controller live."""
        old, new = self.settings, self.settings.with_(**changes)
        self.settings, self._replay, self.original_from = new, [], None
        if not new.on:
            self.sim, self.frozen_reason, self.q_pin = None, "", None
            return
        if self.sim is None or self.frozen_reason:
            self.sim, self.frozen_reason = main_sim.fork(), ""
            self._restarted()
            reference = main.controller  # the fork has the main run's controller: change what differs from it
        else:
            reference = old.controller
        apply_controller(self.sim, new.controller, reference, main.robot)
        self._keep_pose()

    def follow(self, s: Settings, changed: set[str], old: Settings) -> None:
        """The main run's live disturbance and task changes, applied to the ghost alike."""
        if self.running and self.original_from is None:  # the original of a branch keeps its own
            apply_disturbances(self.sim, s, changed, old)

    # -- stepping ---------------------------------------------------------------------------
    def catch_up(self, main_sim: Simulation) -> str:
        """Step the ghost to the main run's control period (same delay); the reason if it froze now."""
        sim = self.sim
        if not self.running or sim.k >= main_sim.k:
            return ""
        if sim.delay_seconds != main_sim.delay_seconds and self.original_from is None:
            sim.set_delay(main_sim.delay_seconds)
        try:
            while sim.k < main_sim.k:
                while self._replay and self._replay[0][0] <= sim.k:
                    self._replay.pop(0)[1](sim)
                sim.step()
                self.rms.add(sim.last)
                if sim.status == "diverged":
                    return self._freeze(f"diverged at t = {sim.diverged_at:.3f} s: {short_reason(sim.reason)}")
        except Exception as exc:  # noqa: BLE001 - the ghost freezes; the main run and the server go on
            self.errors += 1
            log.error("the ghost raised:\n%s", traceback.format_exc())
            return self._freeze(f"raised {type(exc).__name__}: {exc}")
        self._keep_pose()
        return ""

    def _freeze(self, reason: str) -> str:
        self.frozen_reason = reason
        return reason

    def _restarted(self) -> None:
        self.rms = None if self.sim is None else RunningRms(self.sim.robot.nv)

    def _keep_pose(self) -> None:
        if self.sim is None:
            self.q_pin = None
            return
        q = np.array(self.sim.plant.q_pin)
        if np.all(np.isfinite(q)):
            self.q_pin = q

    # -- what the views show ----------------------------------------------------------------
    def note(self, main_sim: Simulation) -> str:
        """One line for the ghost's folder: how it tracks against the main run, or why it froze."""
        s = self.settings
        name = s.controller.controller_type if self.original_from is None else \
            f"the original run (branched at t = {self.original_from:.3f} s)"
        if self.sim is None:
            return "Off. Ticked, a second controller runs beside this one on the same task and disturbances."
        if self.frozen_reason:
            return (f"⚠ **Ghost frozen** ({name}): {self.frozen_reason}. The main run goes on; "
                    "change the ghost's type or gains, or Reset, to restart it.")
        ghost, main = self.sim.last, main_sim.last
        if ghost is None or main is None:
            return f"Ghost *{name}* runs in lockstep with the main run."
        e_ghost, e_main = float(np.max(np.abs(ghost.q - ghost.qd))), float(np.max(np.abs(main.q - main.qd)))
        return f"Ghost *{name}*: |q − qd|∞ = {e_ghost:.3g} rad (main {e_main:.3g} rad)."
