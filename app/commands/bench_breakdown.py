"""``l1arm bench``'s breakdown of one period of the paper's sinusoid (B = 1): what each part costs.

Each part of ``BatchSimulation.step`` and of the recorder is timed alone on the state of a live run
(warmed up for 0.5 s), in the thread's CPU time, the best of ``repeats`` means over ``calls`` calls:
the plant's state read, the reference, the engine's own arithmetic (the period kernel's
``errors``: r and the divergence check's fast path; its ``feedforward``: u_T and the ramped
feed-forward), the L1 step, the plant period (2 sub-steps) with its two
``pin.aba`` calls apart, η̂, the recorder's write; ``whole_period`` is one ``step`` plus the write,
and ``glue`` what the whole costs beyond its parts (the calls between them, the period's dict).
The controller and the plant are stepped as copies, so the run itself is left where it was.
"""

from __future__ import annotations

import copy
import dataclasses
import time

import numpy as np

from app.config import load_scenario
from app.sim import TRAJECTORY_FIELDS, BatchSimulation
from app.sim import _period_kernel
from app.sim.batch_run import tracking_source
from app.sim.build import load_scenario_robot

_clock = time.thread_time  # [s] CPU time of this thread


def _best_us(fn, calls: int, repeats: int, fresh=None) -> float:
    """Best over ``repeats`` of the mean CPU µs per call of ``fn(x)``, x = ``fresh()`` made before each timing."""
    best = np.inf
    for _ in range(repeats):
        x = fresh() if fresh is not None else None
        t0 = _clock()
        for _ in range(calls):
            fn(x)
        best = min(best, (_clock() - t0) / calls)
    return 1e6 * best


def sinusoid_breakdown(calls: int = 2000, repeats: int = 5) -> dict[str, float]:
    """CPU µs of each part of one period of the paper's sinusoid at 1 ms (see the module doc)."""
    sc = dataclasses.replace(load_scenario("sinusoid"), duration=1000.0)
    robot = load_scenario_robot(sc)
    sim = BatchSimulation([sc], robot, tracking_source(robot))
    for _ in range(500):
        sim.step()
    plant, ctrl, dt = sim.plant, sim.controller, sim.dt
    q, v = plant.state()
    qd, qd_dot, qd_ddot = sim.source.reference(sim.t, q, v)
    lam, g, neg_g = sim._lam2, sim._g2, sim._neg_g2
    r, _ = _period_kernel.errors(q, v, v, qd, qd_dot, lam, sim._bound_min)
    u, u_rate = ctrl.x[:, 3].copy(), ctrl.x[:, 4].copy()

    def feedforward(_):
        return _period_kernel.feedforward(u, u, u_rate, r, g, neg_g, lam, qd, qd_dot, qd_ddot, None)

    _, ff, ff_rate = feedforward(None)
    solve, prefix, _ = plant._plan[1:]
    q_pin, v_pin, tau_pin = plant.q_pin[0], robot.to_pin(v)[0], robot.to_pin(ff)[0]
    block, names = np.empty((1, len(TRAJECTORY_FIELDS), robot.nv)), tuple(TRAJECTORY_FIELDS)

    def record(_):  # as app/sim/batch_run.record writes a period's row
        _period_kernel.record(block, 0, sim.last, names)

    def period(_):
        sim.step()
        record(None)

    parts = {
        "state_read": _best_us(lambda _: plant.state(), calls, repeats),
        "reference": _best_us(lambda _: sim.source.reference(sim.t, q, v), calls, repeats),
        "errors_and_divergence": _best_us(lambda _: _period_kernel.errors(q, v, v, qd, qd_dot, lam, sim._bound_min),
                                          calls, repeats),
        "feedforward": _best_us(feedforward, calls, repeats),
        "controller_step": _best_us(lambda c: c.step(r), calls, repeats, lambda: copy.deepcopy(ctrl)),
        "plant_period": _best_us(lambda p: p.step(dt, ff, ff_rate, sim.substeps), calls, repeats,
                                 lambda: copy.deepcopy(plant)),
        "of_which_pin_aba": sim.substeps * _best_us(lambda _: solve(*prefix, q_pin, v_pin, tau_pin), calls, repeats),
        "eta_hat": _best_us(lambda _: ctrl.eta_hat(), calls, repeats),
        "record_write": _best_us(record, calls, repeats),
    }
    whole = _best_us(period, calls, repeats)
    parts["whole_period"] = whole
    parts["glue"] = whole - sum(v for k, v in parts.items() if k not in ("whole_period", "of_which_pin_aba"))
    return parts


def format_breakdown(parts: dict[str, float]) -> str:
    order = [k for k in parts if k != "whole_period"]
    return ("  sinusoid period, part by part (us): " + ", ".join(f"{k} {parts[k]:.1f}" for k in order)
            + f"; whole {parts['whole_period']:.1f}")

