"""Runs to the end: ``run_batch(scenarios)`` groups any list of scenarios into batches that may
share a step (``batch_key``), runs each in lockstep and returns one ``RunResult`` per scenario,
in order. ``record=False`` keeps no trajectory, only the running metrics (a sweep of thousands of
runs must not hold every trajectory). Command following stays single-run (``Simulation``).
"""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from app.config import Scenario
from robots import Kinematics, Robot

from . import _period_kernel
from .build import load_scenario_robot
from .engine import BatchSimulation, batch_key
from .results import TRAJECTORY_FIELDS, RunningMetrics, RunResult, check_run_size
from .tracking import TrackingTask


def group_batches(scenarios: list[Scenario]) -> list[list[int]]:
    """Indices of ``scenarios`` grouped by what one batch must share, in first-seen order."""
    groups: dict[tuple, list[int]] = defaultdict(list)
    for i, sc in enumerate(scenarios):
        groups[batch_key(sc)].append(i)
    return list(groups.values())


def record(sim: BatchSimulation, steps: int, keep: bool = True, on_step=None) -> list[RunResult]:
    """Advance ``sim`` by ``steps`` periods (or until every run has ended) and build each run's result.

    ``keep``: record every period's arrays ((steps, B, n) each, checked against the memory budget
    first); else keep ``RunningMetrics``. ``on_step()`` is called after each period (a task's log).
    """
    B, n = sim.B, sim.n
    if keep:
        check_run_size(steps, n, sim.dt, B)
        # one (fields × B, n) row per period, written by one kernel call (numpy's concatenate if a field
        # is not a float64 (B, n) array, e.g. another source's (n,) reference)
        block = np.empty((steps, len(TRAJECTORY_FIELDS) * B, n))
        arrays = {name: block[:, i * B:(i + 1) * B] for i, name in enumerate(TRAJECTORY_FIELDS)}  # (steps, B, n) views
        write, names = _period_kernel.record, tuple(TRAJECTORY_FIELDS)
    else:
        sq, peaks = np.zeros((B, n)), {k: np.zeros((B, n)) for k in ("u", "u_total", "r_tilde")}
    wall0 = time.perf_counter()
    for p in range(steps):
        last = sim.step(estimates=keep)
        if last is None:
            break
        if on_step is not None:
            on_step()
        if keep:
            try:
                write(block, p, last, names)
            except ValueError:
                np.concatenate([np.broadcast_to(last[name], (B, n)) for name in names], out=block[p])
        else:
            act = sim.active[:, None]
            e = last["q"] - last["qd"]
            sq += np.where(act, e * e, 0.0)
            for k, peak in peaks.items():
                np.maximum(peak, np.where(act, np.abs(last[k]), 0.0), out=peak)
    wall = (time.perf_counter() - wall0) / B  # each run's share of the batch's wall time
    results = []
    for k, sc in enumerate(sim.scenarios):
        done = int(sim.done[k])
        common = dict(scenario=sc, robot=sim.robot.name, status=sim.status[k], diverged_at=sim.diverged_at[k],
                      reason=sim.reason[k], sim_time=done * sim.dt, wall_time=wall, t=np.arange(done) * sim.dt)
        if keep:
            traj = {name: arrays[name][:done, k].copy() for name in TRAJECTORY_FIELDS}
            results.append(RunResult(**common, **traj))
        else:
            empty = {name: np.zeros((0, n)) for name in TRAJECTORY_FIELDS}
            running = RunningMetrics(sq[k].copy(), done, peaks["u"][k].copy(), peaks["u_total"][k].copy(),
                                     peaks["r_tilde"][k].copy())
            results.append(RunResult(**{**common, "t": np.zeros(0)}, **empty, running=running))
    return results


def tracking_source(robot: Robot):
    """The engine's source for trajectory-tracking runs of ``robot`` (a ``TrackingTask`` over the batch)."""
    kinematics = Kinematics(robot)
    return lambda sim: TrackingTask(sim.scenarios, robot, kinematics, sim.q0)


def run_batch(scenarios: list[Scenario], record_trajectory: bool = True,
              robots: dict[tuple, Robot] | None = None) -> list[RunResult]:
    """Every trajectory-tracking scenario run, batched where they may share a step; results in order.

    ``robots``: models already loaded, by ``build.robot_key`` (filled as robots are loaded)."""
    robots = {} if robots is None else robots
    results: list[RunResult | None] = [None] * len(scenarios)
    for idx in group_batches(scenarios):
        for i, res in zip(idx, run_group([scenarios[i] for i in idx], record_trajectory, robots)):
            results[i] = res
    return results


def run_group(group: list[Scenario], record_trajectory: bool = True,
              robots: dict[tuple, Robot] | None = None) -> list[RunResult]:
    """One batch: scenarios already grouped (one ``batch_key``, as ``group_batches`` gives them) in lockstep."""
    robot = load_scenario_robot(group[0], robots)
    sim = BatchSimulation(group, robot, tracking_source(robot))
    steps = int(round(group[0].duration / sim.dt))
    return record(sim, steps, record_trajectory)

