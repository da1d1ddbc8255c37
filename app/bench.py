"""``l1arm bench``: real-time factors, time per step, and the accuracy of the default step.

Speed is reported here, never asserted in a test. The accuracy check runs each scenario at the
default settings and at a quarter of both steps (control period and plant sub-step) and reports
the relative difference of every metric against the 0.5 % target.
"""

from __future__ import annotations

import dataclasses
import platform
import time

import numpy as np
import pinocchio as pin

from .scenario import load_scenario
from .sim import make_simulation
from .summary import summarize

ACCURACY_TARGET = 0.005
_OTHER_ROBOT_SET = ["reference.offset=home", "reference.amplitude=0.3", "initial.q=reference"]


def _speed(name: str, overrides: list[str], duration: float | None) -> dict:
    sc = load_scenario(name, overrides)
    if duration is not None:
        sc = dataclasses.replace(sc, duration=duration)
    res = make_simulation(sc).run()
    steps = len(res.t)
    return {"scenario": name, "robot": sc.robot, "sim_time": res.sim_time, "wall_time": res.wall_time,
            "real_time_factor": res.real_time_factor, "us_per_step": 1e6 * res.wall_time / max(steps, 1),
            "status": res.status}


def _quarter(sc):
    return dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, dt=sc.sim.dt / 4))


def _metrics(summary: dict) -> dict[str, float]:
    out = {}
    for key in ("rms_error", "max_abs_u", "settling_time", "overshoot", "ee_error_rms", "max_force"):
        if key in summary and summary[key] is not None:
            vals = summary[key] if isinstance(summary[key], list) else [summary[key]]
            for j, v in enumerate(vals):
                if v is not None:
                    out[f"{key}[{j}]" if len(vals) > 1 else key] = v
    return out


def accuracy(name: str, duration: float | None = None) -> dict:
    sc = load_scenario(name)
    if duration is not None:
        sc = dataclasses.replace(sc, duration=duration)
    fine = _quarter(sc)
    a = _metrics(summarize(make_simulation(sc).run()))
    b = _metrics(summarize(make_simulation(fine).run()))
    rows = {}
    for key in a:
        ref = b.get(key)
        if ref is None:
            continue
        scale = abs(ref)
        if key.startswith("overshoot"):
            scale = 1.0  # a fraction of α already; relative to ~0 is meaningless
        rel = abs(a[key] - ref) / scale if scale > 1e-12 else abs(a[key] - ref)
        rows[key] = {"default": a[key], "quarter_step": ref, "relative_difference": rel,
                     "within_target": rel <= ACCURACY_TARGET}
    return {"scenario": name, "dt": sc.sim.dt, "substeps": sc.sim.substeps, "quarter_dt": fine.sim.dt,
            "metrics": rows, "all_within_target": all(r["within_target"] for r in rows.values())}


def _component_times() -> dict:
    from controllers import L1Config, L1Controller
    from robots import Plant, load_robot

    n = 20000
    aba_by_robot = {}
    for name in ("paper-arm", "ur5", "panda"):
        rb = load_robot(name)
        m, d = rb.model, rb.model.createData()
        q, z = pin.neutral(m), np.zeros(m.nv)
        t0 = time.perf_counter()
        for _ in range(n):
            pin.aba(m, d, q, z, z)
        aba_by_robot[name] = 1e6 * (time.perf_counter() - t0) / n
    robot = load_robot("paper-arm")
    tau = np.zeros(3)
    ctrl = L1Controller(L1Config(), 3, 0.001)
    r = np.array([0.1, -0.2, 0.05])
    t0 = time.perf_counter()
    for _ in range(n):
        ctrl.step(r)
    c = (time.perf_counter() - t0) / n
    plant = Plant(robot, [0.3, 0.4, 0.5])
    plant.set_servo(5.0, 5.0)
    t0 = time.perf_counter()
    for _ in range(n // 2):
        plant.step(0.001, tau, tau, substeps=2)
    p = (time.perf_counter() - t0) / (n // 2)
    return {"pin_aba_us": aba_by_robot["paper-arm"], "pin_aba_us_by_robot": aba_by_robot,
            "l1_controller_step_us": c * 1e6, "plant_period_2_substeps_us": p * 1e6}


def run_bench(quick: bool = False) -> dict:
    dur = 2.0 if quick else None
    speed = [_speed(n, [], dur) for n in ("step", "sinusoid", "delay", "base-motion", "velocity-noise")]
    for robot in ("ur5", "panda"):
        speed.append(_speed("sinusoid", [f"robot={robot}"] + _OTHER_ROBOT_SET, dur))
    try:
        speed.append(_speed("switching", [], dur))
    except Exception:  # noqa: BLE001 - the scenario exists once Section 5 is built
        pass
    acc = [accuracy(n, 2.0 if quick else None) for n in ("step", "sinusoid")]
    if not quick:
        acc.append(accuracy("switching"))
    return {"machine": {"python": platform.python_version(), "processor": platform.machine()},
            "speed": speed, "components": _component_times(), "accuracy": acc,
            "accuracy_target": ACCURACY_TARGET}


def format_bench(b: dict) -> str:
    lines = ["speed (one core; wall time includes recording the trajectory)",
             f"  {'scenario':16s} {'robot':10s} {'sim s':>6s} {'wall s':>7s} {'x real time':>11s} {'us/step':>8s}"]
    for s in b["speed"]:
        lines.append(f"  {s['scenario']:16s} {s['robot']:10s} {s['sim_time']:6.1f} {s['wall_time']:7.3f} "
                     f"{s['real_time_factor']:11.1f} {s['us_per_step']:8.1f}")
    c = b["components"]
    lines.append("components: pin.aba " + ", ".join(f"{k} {v:.2f} us" for k, v in c["pin_aba_us_by_robot"].items())
                 + f"; L1 step {c['l1_controller_step_us']:.1f} us; plant period (2 sub-steps, paper arm) "
                 f"{c['plant_period_2_substeps_us']:.1f} us; the rest of a period is the simulation's Python")
    for a in b["accuracy"]:
        lines.append(f"accuracy {a['scenario']}: dt {a['dt'] * 1e3:g} ms x {a['substeps']} sub-steps against "
                     f"{a['quarter_dt'] * 1e3:g} ms (target {b['accuracy_target'] * 100:g} %): "
                     + ("all within" if a["all_within_target"] else "NOT all within"))
        for k, r in a["metrics"].items():
            lines.append(f"    {k:22s} {r['default']:.6g} vs {r['quarter_step']:.6g}: "
                         f"{r['relative_difference'] * 100:.3f} %{'' if r['within_target'] else '  <-- over'}")
    return "\n".join(lines)
