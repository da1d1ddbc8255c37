"""``l1arm bench``'s components section: what one live run costs, part by part, against its targets.

Measured in one process at one moment, in the thread's CPU time (``time.thread_time``: a busy
machine's preemptions drop out; the best of ``repeats`` short timings), the project's run and the
plain-Python reference interleaved: ``pin.aba`` of the paper arm, a plant period (2 sub-steps) against its two ABA
calls, one L1 step (B = 1), the paper's sinusoid as ``l1arm run`` runs it (trajectory recorded),
the dashboard's drag task alone and with a ghost (a second B = 1 ``Simulation`` stepped after it,
as app/dashboard/ghost.py does; no viser here), the switching run, and the plain-Python RK4
reference of the same model (``bench_plain_python``) side by side with the project's run, and the
sinusoid's period part by part (``bench_breakdown``: where the time goes, for the next change).
The targets are issue 22's; ``meets`` says which hold in this measurement.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pinocchio as pin

from app.config import load_scenario
from app.sim import make_simulation, run_scenario
from controllers import ControllerConfig, L1Batch
from robots import BatchPlant, load_robot

from .bench_breakdown import format_breakdown, sinusoid_breakdown
from .bench_plain_python import plain_python_sinusoid

TARGETS = {"plant_period_over_aba": 2.0, "l1_step_us": 5.0, "sinusoid_real_time_factor": 40.0,
           "drag_us_per_period": 60.0, "drag_with_ghost_us_per_period": 100.0,
           "switching_real_time_factor": 5.0, "speedup_over_plain_python": 8.0}
_AT_MOST = {"plant_period_over_aba", "l1_step_us", "drag_us_per_period", "drag_with_ghost_us_per_period"}


_clock = time.thread_time  # [s] CPU time of this thread


def _best(fn, calls: int, repeats: int) -> float:
    """Best over ``repeats`` of the mean CPU seconds per call of ``fn()`` over ``calls`` calls."""
    best = np.inf
    for _ in range(repeats):
        t0 = _clock()
        for _ in range(calls):
            fn()
        best = min(best, (_clock() - t0) / calls)
    return best


def _run_us(scenario) -> float:
    """CPU µs per control period of ``run_scenario`` (trajectory recorded, as ``l1arm run``)."""
    t0 = _clock()
    res = run_scenario(scenario)
    return 1e6 * (_clock() - t0) / max(len(res.t), 1)


def _drag_pair(duration: float, ghost: bool, repeats: int) -> float:
    """µs per period of the dashboard's drag task at 1 ms (a live run), with or without a ghost (pd)."""
    sc = load_scenario("drag", [f"duration={duration}", "sim.dt=0.001"])
    best = np.inf
    for _ in range(repeats):
        sims = [make_simulation(sc)]
        if ghost:
            sims.append(make_simulation(sc, sims[0].robot))
            sims[1].set_controller_type("pd")
        steps = int(round(duration / sc.sim.dt))
        t0 = _clock()
        for _ in range(steps):
            for sim in sims:
                sim.step()
        best = min(best, (_clock() - t0) / steps)
    return 1e6 * best


def components_bench(quick: bool = False) -> dict:
    repeats = 3 if quick else 5
    n = 2000 if quick else 10000
    aba_by_robot = {}
    for name in ("paper-arm", "ur5", "panda"):
        rb = load_robot(name)
        m, d = rb.model, rb.model.createData()
        q, z = pin.neutral(m), np.zeros(m.nv)
        aba_by_robot[name] = 1e6 * _best(lambda: pin.aba(m, d, q, z, z), n, repeats)
    aba = aba_by_robot["paper-arm"] / 1e6
    robot = load_robot("paper-arm")
    plant = BatchPlant(robot, [[0.3, 0.4, 0.5]])  # the engine's plant, B = 1
    plant.set_servo(5.0, 5.0)
    tau = np.zeros((1, 3))
    period = _best(lambda: plant.step(0.001, tau, tau, substeps=2), n // 2, repeats)
    ctrl = L1Batch([ControllerConfig()], 3, 0.001)
    r = np.array([[0.1, -0.2, 0.05]])
    l1 = _best(lambda: ctrl.step(r), n, repeats)
    duration = 2.0 if quick else 10.0
    sinus = dataclasses.replace(load_scenario("sinusoid"), duration=duration)
    sinus_us, plain_us = np.inf, np.inf
    for _ in range(2 if quick else 3):  # side by side: the project's run, then the reference's
        sinus_us = min(sinus_us, _run_us(sinus))
        t0 = _clock()
        plain = plain_python_sinusoid(sinus, duration=min(duration, 2.0))
        plain_us = min(plain_us, 1e6 * (_clock() - t0) * sinus.sim.dt / plain["duration"])
    switching = load_scenario("switching", ["duration=2"] if quick else [])
    switching_us = min(_run_us(switching) for _ in range(2 if quick else 3))  # best of runs, as the others
    drag_s = 1.0 if quick else 5.0
    out = {
        "pin_aba_us": 1e6 * aba,
        "pin_aba_us_by_robot": aba_by_robot,
        "plant_period_2_substeps_us": 1e6 * period,
        "plant_period_over_aba": period / (2 * aba),
        "l1_step_us": 1e6 * l1,
        "sinusoid_us_per_period": sinus_us,
        "sinusoid_real_time_factor": 1e6 * sinus.sim.dt / sinus_us,
        "drag_us_per_period": _drag_pair(drag_s, False, repeats),
        "drag_with_ghost_us_per_period": _drag_pair(drag_s, True, repeats),
        "switching_us_per_period": switching_us,
        "switching_real_time_factor": 1e6 * switching.sim.dt / switching_us,
        "plain_python_us_per_period": plain_us,
        "speedup_over_plain_python": plain_us / sinus_us,
        "plain_python_metrics": plain["metrics"],
        "sinusoid_breakdown_us": sinusoid_breakdown(500 if quick else 2000, repeats),
        "clock": "thread CPU time",
        "targets": TARGETS,
    }
    out["meets"] = {k: (out[k] <= v if k in _AT_MOST else out[k] >= v) for k, v in TARGETS.items()}
    return out


def format_components(c: dict) -> str:
    t, ok = c["targets"], c["meets"]

    def mark(key: str) -> str:
        return f"(target {'≤' if key in _AT_MOST else '≥'} {t[key]:g}{'' if ok[key] else ', NOT met'})"

    return "\n".join([
        "components (one live run, B = 1; CPU time, best of short timings in one process; targets of issue 22)",
        "  pin.aba " + ", ".join(f"{k} {v:.2f} us" for k, v in c["pin_aba_us_by_robot"].items()),
        f"  plant period, 2 sub-steps {c['plant_period_2_substeps_us']:.2f} us"
        f" = {c['plant_period_over_aba']:.2f}x its ABA calls {mark('plant_period_over_aba')}",
        f"  L1 step {c['l1_step_us']:.2f} us {mark('l1_step_us')}",
        f"  sinusoid {c['sinusoid_us_per_period']:.1f} us/period, {c['sinusoid_real_time_factor']:.1f}x real time "
        f"{mark('sinusoid_real_time_factor')}",
        f"  drag task {c['drag_us_per_period']:.1f} us/period {mark('drag_us_per_period')}, with a ghost "
        f"{c['drag_with_ghost_us_per_period']:.1f} us {mark('drag_with_ghost_us_per_period')}",
        f"  switching {c['switching_us_per_period']:.1f} us/period, {c['switching_real_time_factor']:.1f}x real time "
        f"{mark('switching_real_time_factor')}",
        f"  plain-Python RK4 reference {c['plain_python_us_per_period']:.0f} us/period: the project is "
        f"{c['speedup_over_plain_python']:.1f}x faster {mark('speedup_over_plain_python')}",
        format_breakdown(c["sinusoid_breakdown_us"]),
    ])
