"""The scenario and simulation a panel state stands for (one source: the built-in scenarios)."""

from __future__ import annotations

from dataclasses import replace

from app.config import Scenario, for_robot, load_scenario
from app.sim import Simulation, make_simulation

from .allowed_values import RANGES
from .controller_settings import ControllerSettings, has_payload
from .settings import Settings

LIVE_DURATION_S = 1e9  # a live run has no end
LIVE_DT_S = 0.001  # every mode runs the 1 kHz controller here: interactive real time comes first
# (the CLI's step and switching scenarios use finer periods for their reported numbers)


def controller_values(config, c: ControllerSettings, robot: str) -> dict:
    """A folder's controller gains as fields of ``config`` (a ControllerConfig or the scenario's controller
    section), for the scenario and for live changes alike. A robot without a payload keeps its
    model's payload scale at 1 (there is nothing to scale)."""
    return {"gamma": c.gamma, "omega_c": c.omega_c, "regressor": c.regressor,
            "slotine_li": replace(config.slotine_li, gamma_a=c.gamma_a, k_d=c.k_d),
            "computed_torque": replace(config.computed_torque,
                                       payload_scale=c.payload_scale if has_payload(robot) else 1.0)}


def scenario_for(settings: Settings) -> Scenario:
    """The scenario a panel state stands for: the built-in one of its mode, on its robot
    (``for_robot``), with the panel's values put in by ``dataclasses.replace`` (validated again)."""
    s = settings
    sc = for_robot(load_scenario(s.mode), s.robot)
    changes = {
        "duration": LIVE_DURATION_S,
        "sim": replace(sc.sim, dt=LIVE_DT_S),
        "controller": replace(sc.controller, type=s.controller.controller_type,
                              **controller_values(sc.controller, s.controller, s.robot)),
        "delay": replace(sc.delay, seconds=s.delay_ms / 1000.0, applies_to=s.applies_to),
        "noise": replace(sc.noise, velocity=s.noise),
        "base_motion": replace(sc.base_motion, enabled=s.base_motion),
    }
    if sc.reference.type == "switching-task":
        changes["switching"] = replace(sc.switching, f_cr=s.f_cr, v_cr=s.v_cr, hysteresis=s.hysteresis,
                                       min_dwell=s.min_dwell)
    if sc.reference.type == "step":
        changes["reference"] = replace(sc.reference, alpha=s.alpha)
    return replace(sc, **changes)


def build_simulation(settings: Settings, robot=None) -> Simulation:
    """The Simulation for a panel state (``robot``: a loaded one to reuse); its delay line keeps
    the slider's longest delay of history, so a delay raised live reads commands really sent."""
    return make_simulation(scenario_for(settings), robot, delay_capacity_s=RANGES["delay_ms"].high / 1000.0)
