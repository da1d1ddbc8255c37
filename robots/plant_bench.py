"""Measure the batched plant's ABA paths (a ``pin.aba`` loop vs ``pin.abaInParallel``) per run and period.

Not a test: ``l1arm bench`` reports what it returns, and ``robots/batch_plant.py`` documents the
threshold chosen from it. On the 2-core development machine (µs per run per 1 ms period of 2
sub-steps, servo on, num_threads = 1, best of 5, machine shared), from which ``PARALLEL_MIN_RUNS`` = 2:

    B                     1      2      3      4      16     64     256
    paper-arm  loop       16.8   11.9   9.6    7.4    4.2    3.4    3.2
               parallel   19.6   11.0   7.4    5.8    2.6    1.7    1.5
    panda      loop       17.7   12.9   10.7   9.0    6.6    6.0    5.7
               parallel   19.5   12.0   9.4    7.5    4.4    3.7    3.5

abaInParallel wins from B = 2 on (the loop pays Python's per-call overhead, ≈ 1 µs per ABA); at
B = 1 the plain ``pin.aba`` wins and is what ``Plant`` needs anyway. The B = 1 figures include the
per-period numpy work that larger batches share.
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
