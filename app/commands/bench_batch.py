"""``l1arm bench``'s batched section: per-run throughput of the engine for B runs in lockstep.

For the paper arm's sinusoid at 1 ms: the single run's real-time factor and, in the same process,
B = 1, 16, 64, 256 runs with mixed Γ and delays (no trajectory recorded, as a sweep runs them),
reported as simulated seconds per wall second per core, with the time split between Pinocchio
(the ABA calls), the controller and the rest (an instrumented second pass; the split's own
overhead is not in the throughput figures).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from app.config import Scenario, load_scenario
from app.sim import run_batch, run_scenario
from app.sim.batch_run import record, tracking_source
from app.sim.engine import BatchSimulation
from robots import batch_aba, load_robot

BATCH_SIZES = (1, 16, 64, 256)


def mixed_batch(base: Scenario, size: int) -> list[Scenario]:
    """``size`` variants of ``base``: Γ log-spaced over 1e4 … 1e6, delays 0 … 120 ms on u."""
    out = []
    for k in range(size):
        gamma = 10.0 ** (4.0 + 2.0 * k / max(size - 1, 1))
        delay = 0.03 * (k % 5)
        out.append(dataclasses.replace(base, controller=dataclasses.replace(base.controller, gamma=gamma),
                                       delay=dataclasses.replace(base.delay, seconds=delay)))
    return out


class _TimedPin:
    """Stands in for the ``pinocchio`` module inside ``robots.batch_aba``, timing its ABA calls."""

    def __init__(self, pin):
        self._pin, self.seconds = pin, 0.0

    def __getattr__(self, name):
        return getattr(self._pin, name)

    def aba(self, *args):
        t0 = time.perf_counter()
        out = self._pin.aba(*args)
        self.seconds += time.perf_counter() - t0
        return out

    def abaInParallel(self, *args):  # noqa: N802 - Pinocchio's name
        t0 = time.perf_counter()
        out = self._pin.abaInParallel(*args)
        self.seconds += time.perf_counter() - t0
        return out


def _split(scenarios: list[Scenario], robot) -> dict:
    """Wall-time fractions (Pinocchio, controller, rest) of one instrumented batch run."""
    sim = BatchSimulation(scenarios, robot, tracking_source(robot))
    timed = _TimedPin(batch_aba.pin)
    step, ctrl_time = sim.controller.step, [0.0]

    def timed_step(*args, **kwargs):
        t0 = time.perf_counter()
        out = step(*args, **kwargs)
        ctrl_time[0] += time.perf_counter() - t0
        return out

    sim.controller.step = timed_step
    batch_aba.pin = timed
    try:
        t0 = time.perf_counter()
        record(sim, int(round(scenarios[0].duration / sim.dt)), keep=False)
        wall = time.perf_counter() - t0
    finally:
        batch_aba.pin = timed._pin
    return {"pinocchio": timed.seconds / wall, "controller": ctrl_time[0] / wall,
            "rest": max(0.0, 1.0 - (timed.seconds + ctrl_time[0]) / wall)}


def batched_bench(quick: bool = False, batch_sizes=BATCH_SIZES) -> dict:
    duration = 1.0 if quick else 20.0
    base = dataclasses.replace(load_scenario("sinusoid"), duration=duration)
    robot = load_robot(base.robot)
    single = run_scenario(base)
    rows = []
    for size in batch_sizes:
        scenarios = mixed_batch(base, size)
        t0 = time.perf_counter()
        results = run_batch(scenarios, record_trajectory=False, robots={robot.name: robot})
        wall = time.perf_counter() - t0
        sim_seconds = float(np.sum([r.sim_time for r in results]))
        rows.append({"batch_size": size, "wall_time": wall, "sim_seconds": sim_seconds,
                     "per_run_real_time_factor": sim_seconds / wall,
                     "us_per_run_period": 1e6 * wall / (sim_seconds / base.sim.dt),
                     "diverged": sum(r.status != "ok" for r in results),
                     "time_split": _split(scenarios, robot)})
    single_rtf = single.real_time_factor
    for row in rows:
        row["throughput_vs_single"] = row["per_run_real_time_factor"] / single_rtf
    return {"scenario": "sinusoid", "robot": robot.name, "dt": base.sim.dt, "duration": duration, "threads": 1,
            "single_run_real_time_factor": single_rtf, "batches": rows}


def format_batched(b: dict) -> str:
    lines = [f"batched ({b['robot']} {b['scenario']}, {b['duration']:g} s at {b['dt'] * 1e3:g} ms, one thread, "
             f"mixed Γ and delays, no trajectory): single run {b['single_run_real_time_factor']:.1f}x real time",
             f"  {'B':>4s} {'x real time per run':>20s} {'vs single':>9s} {'us/run/period':>14s} "
             f"{'pinocchio':>9s} {'controller':>10s} {'rest':>6s}"]
    for r in b["batches"]:
        s = r["time_split"]
        lines.append(f"  {r['batch_size']:4d} {r['per_run_real_time_factor']:20.1f} {r['throughput_vs_single']:8.1f}x "
                     f"{r['us_per_run_period']:14.2f} {s['pinocchio'] * 100:8.0f}% {s['controller'] * 100:9.0f}% "
                     f"{s['rest'] * 100:5.0f}%" + (f"  ({r['diverged']} diverged)" if r["diverged"] else ""))
    return "\n".join(lines)
