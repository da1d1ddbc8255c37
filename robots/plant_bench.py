"""Measure the batched plant's ABA paths (a ``pin.aba`` loop vs ``pin.abaInParallel``) per run and period.

Not a test: ``l1arm bench`` reports what it returns, and ``robots/batch_plant.py`` documents the
threshold chosen from it.
"""

from __future__ import annotations

import time

import numpy as np

from .batch_plant import BatchPlant
from .model import Robot


def measure(robot: Robot, batch_sizes=(1, 4, 16, 64, 256), periods: int = 200, substeps: int = 2,
            num_threads: int = 1, repeats: int = 3) -> dict:
    """Micro-benchmark: µs per run per control period (dt = 1 ms, ``substeps`` sub-steps, servo on,
    ramped feed-forward) for the ``loop`` and ``parallel`` methods at each batch size; best of
    ``repeats``. Returns {"batch_sizes": [...], "loop": [...], "parallel": [...], ...}."""
    rng = np.random.default_rng(0)
    out = {"robot": robot.name, "batch_sizes": [int(b) for b in batch_sizes], "periods": periods,
           "substeps": substeps, "num_threads": num_threads}
    for method in ("loop", "parallel"):
        times = []
        for B in batch_sizes:
            q0 = robot.home + 0.1 * rng.standard_normal((B, robot.nv))
            plant = BatchPlant(robot, q0, None, num_threads, method=method)
            plant.set_servo(5.0, 5.0)
            tau = np.zeros((B, robot.nv))
            plant.step(0.001, tau, tau, substeps)  # build the pool outside the timing
            best = np.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                for _ in range(periods):
                    plant.step(0.001, tau, tau, substeps)
                best = min(best, time.perf_counter() - t0)
            times.append(best / (periods * B) * 1e6)
        out[method] = times
    return out
