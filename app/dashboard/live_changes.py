"""Settings changed live, applied to a running Simulation between control periods.

The same functions act on the main run and on the ghost (``ghost.py``), so that both feel the
same disturbances and task settings; only the controller differs between them.
"""

from __future__ import annotations

from app.sim import Simulation

from .controller_settings import ControllerSettings
from .live_scenario import controller_values
from .settings import Settings


def apply_controller(sim: Simulation, new: ControllerSettings, old: ControllerSettings, robot: str) -> None:
    """The controller ``new`` where it differs from ``old`` (the one ``sim`` runs): its gains, then
    its type (a new type starts from r̂ = r; the run goes on)."""
    if new.with_(controller_type=old.controller_type) != old:
        sim.set_controller_config(sim.config.replace(**controller_values(sim.config, new, robot)))
    if new.controller_type != old.controller_type:
        sim.set_controller_type(new.controller_type)


def apply_disturbances(sim: Simulation, s: Settings, changed: set[str], old: Settings) -> None:
    """What acts on the plant and the task besides the controller: where the delay acts, velocity
    noise, base motion, the switching thresholds and rule, a step's target (the delay itself is
    ramped by the loop)."""
    if "applies_to" in changed:
        sim.set_delay(sim.delay_seconds, s.applies_to)
    if "noise" in changed:
        sim.set_noise(s.noise)
    if "base_motion" in changed:
        sim.set_base_motion(s.base_motion)
    if changed & {"f_cr", "v_cr"}:
        sim.task.set_thresholds(s.f_cr, s.v_cr)
    if "paper_rule" in changed and sim.supervisor is not None:
        sim.supervisor.hysteresis, sim.supervisor.min_dwell = s.hysteresis, s.min_dwell
    if "alpha" in changed and sim.task.set_step_alpha(s.alpha):
        sim.divergence.reference_jumped(sim.t, abs(s.alpha - old.alpha))  # a command, not a divergence
