"""``l1arm bench``: real-time factors, time per step, and the accuracy of the default step.

Speed is reported here, never asserted in a test. The accuracy check runs each scenario at the
default settings and at a quarter of both steps (control period and plant sub-step) and reports
the relative difference of every metric against the 0.5 % target.
"""

from __future__ import annotations

import dataclasses
import json
import platform
import time

import numpy as np
import pinocchio as pin

from app.analysis.summary import summarize
from app.config import for_robot, load_scenario
from app.sim import run_scenario
from controllers import ControllerConfig, L1Batch
from robots import Plant, load_robot

from .bench_batch import batched_bench, format_batched
from .bench_controllers import controllers_bench, format_controllers
from .bench_sweep import format_sweep, sweep_bench
from app.outputs.paper_numbers import PAPER

NAME = "bench"
ACCURACY_TARGET = 0.005
#: the paper's published value of a default-step metric, printed beside ours
PAPER_METRICS = {("sinusoid", "max_rms_error"): PAPER.sinusoid_rms_rad,
                 ("step", "max_settling_time"): PAPER.step_settling_time_s}


def _speed(name: str, robot: str | None, duration: float | None) -> dict:
    sc = load_scenario(name)
    if robot is not None:
        sc = for_robot(sc, robot)
    if duration is not None:
        sc = dataclasses.replace(sc, duration=duration)
    res = run_scenario(sc)
    steps = len(res.t)
    return {"scenario": name, "robot": sc.robot, "sim_time": res.sim_time, "wall_time": res.wall_time,
            "real_time_factor": res.real_time_factor, "us_per_step": 1e6 * res.wall_time / max(steps, 1),
            "status": res.status, "reason": res.reason}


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
    summary = summarize(run_scenario(sc))
    a = _metrics(summary)
    b = _metrics(summarize(run_scenario(fine)))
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
            "metrics": rows, "all_within_target": all(r["within_target"] for r in rows.values()),
            "paper": {key: {"ours": summary[key], "paper": value}
                      for (scenario, key), value in PAPER_METRICS.items() if scenario == name}}


def _component_times() -> dict:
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
    ctrl = L1Batch([ControllerConfig()], 3, 0.001)
    r = np.array([[0.1, -0.2, 0.05]])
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
    speed = [_speed(n, None, dur) for n in ("step", "sinusoid", "delay", "base-motion", "velocity-noise")]
    speed += [_speed("sinusoid", robot, dur) for robot in ("ur5", "panda")]
    speed.append(_speed("switching", None, dur))
    acc = [accuracy(n, 2.0 if quick else None) for n in ("step", "sinusoid")]
    if not quick:
        acc.append(accuracy("switching"))
    return {"machine": {"python": platform.python_version(), "processor": platform.machine()},
            "speed": speed, "components": _component_times(), "accuracy": acc, "batched": batched_bench(quick),
            "controllers": controllers_bench(quick), "sweep": sweep_bench(quick),
            "accuracy_target": ACCURACY_TARGET}


def format_bench(b: dict) -> str:
    lines = ["speed (one core; wall time includes recording the trajectory)",
             f"  {'scenario':16s} {'robot':10s} {'sim s':>6s} {'wall s':>7s} {'x real time':>11s} {'us/step':>8s}"]
    for s in b["speed"]:
        lines.append(f"  {s['scenario']:16s} {s['robot']:10s} {s['sim_time']:6.1f} {s['wall_time']:7.3f} "
                     f"{s['real_time_factor']:11.1f} {s['us_per_step']:8.1f}"
                     + ("" if s["status"] == "ok" else f"  {s['status'].upper()}: {s['reason']}"))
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
        for k, p in a["paper"].items():
            lines.append(f"    {k:22s} {p['ours']:.6g} (paper {p['paper']:g})")
    lines.append(format_batched(b["batched"]))
    lines.append(format_controllers(b["controllers"]))
    lines.append(format_sweep(b["sweep"]))
    return "\n".join(lines)


def register(sub) -> None:
    bench = sub.add_parser(NAME, help="real-time factors, time per step, accuracy against a quarter step")
    bench.add_argument("--json", action="store_true")
    bench.add_argument("--quick", action="store_true", help="shorter runs (for smoke tests)")
    bench.set_defaults(handler=main)


def main(args) -> int:
    from app.dashboard.bench import dashboard_bench, format_dashboard  # viser only for the bench's last section

    result = run_bench(quick=args.quick)
    result["dashboard"] = dashboard_bench(seconds=2.0 if args.quick else 10.0)  # the live run's real-time factor
    print(json.dumps(result) if args.json else format_bench(result) + "\n" + format_dashboard(result["dashboard"]))
    return 0
