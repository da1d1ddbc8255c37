"""``l1arm bench``'s controller section: what each controller type costs, alone and batched.

For the paper arm's sinusoid at 1 ms: every type's single-run real-time factor (trajectory
recorded, as ``l1arm run``) and its per-run throughput at B = 16 (no trajectory, as a sweep runs
it), so the model-based laws' Pinocchio calls (rnea, three joint-torque regressors per period)
show beside the numpy-only ones.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from app.config import load_scenario
from app.sim import run_batch, run_scenario
from controllers import CONTROLLER_TYPES
from robots import load_robot

BATCH = 16


def controllers_bench(quick: bool = False) -> list[dict]:
    duration = 1.0 if quick else 5.0
    robot = load_robot("paper-arm")
    rows = []
    for kind in CONTROLLER_TYPES:
        sc = dataclasses.replace(load_scenario("sinusoid", [f"controller.type={kind}"]), duration=duration)
        single = run_scenario(sc)
        t0 = time.perf_counter()
        results = run_batch([sc] * BATCH, record_trajectory=False, robots={robot.name: robot})
        wall = time.perf_counter() - t0
        sim_seconds = float(np.sum([r.sim_time for r in results]))
        rows.append({"controller": kind, "status": single.status, "single_real_time_factor": single.real_time_factor,
                     "batch_size": BATCH, "per_run_real_time_factor": sim_seconds / wall})
    return rows


def format_controllers(rows: list[dict]) -> str:
    lines = ["controllers (paper arm, sinusoid, 1 ms; x real time per run, one core)",
             f"  {'controller':18s} {'single':>8s} {'B=' + str(BATCH):>8s}"]
    for r in rows:
        note = "" if r["status"] == "ok" else f"  ({r['status']}: the run ends early, the figures are not its cost)"
        lines.append(f"  {r['controller']:18s} {r['single_real_time_factor']:8.1f} {r['per_run_real_time_factor']:8.1f}{note}")
    return "\n".join(lines)
