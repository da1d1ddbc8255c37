"""Running a sweep: its cells grouped into the engine's batches, the units of work, run in processes.

A unit is one ``group_batches`` group of cells (at most ``MAX_BATCH``): their runs step in lockstep in one
``run_batch(record_trajectory=False)``; a cell's critical delay (``critical_search``) runs in the
same unit, its rounds batched over delays. Units are numbered in ``group_batches``' order, which
the spec fixes, so a resumed sweep knows which are finished. ``--workers N`` runs units in N
processes (``ProcessPoolExecutor``, spawned: the parent may run a progress thread).
"""

from __future__ import annotations

import math
import time
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Callable, Iterable

from app.config import Scenario
from app.errors import AppError
from app.sim import group_batches
from app.sim.batch_run import run_group

from .critical_search import POINTS, bracket_search
from .process_pool import run_in_processes
from .summary import finite_or_none, summarize
from .sweep_margins import MARGIN_METRICS, margin_metrics
from .sweep_spec import Cell, CriticalDelaySpec, SweepSpec

# cost model of --plan's estimate, measured on the 2-core development machine (README "Sweeps"): one
# control period of a batch of B paper-arm runs costs about PERIOD_S + RUN_S * B seconds, a batch
# BATCH_S to set up
PERIOD_S, RUN_S, BATCH_S = 40e-6, 3e-6, 0.05
SEARCH_RUN_S = 6.5e-6  # per run in a critical-delay round, where diverged runs step masked (measured)
# runs per unit: B = 64 costs 3.7 µs per run-period against 5.1 at 32 and 87 alone; units of at most
# this many let --workers share a large grid
MAX_BATCH = 64
CRITICAL_BATCH = 4  # cells per unit with critical_delay: each cell's search is ~3 batches of 16 runs per horizon


@dataclass(frozen=True)
class Unit:
    index: int
    cells: tuple[int, ...]


@dataclass(frozen=True)
class UnitResult:
    index: int
    rows: list[dict]
    runs: int
    simulated_seconds: float  # [s]
    wall_time: float  # [s] in the worker


def plan_units(cells: list[Cell], critical: bool = False) -> list[Unit]:
    """The engine's batches cut to at most ``MAX_BATCH`` runs (``CRITICAL_BATCH`` cells when each has a
    critical-delay search, which then costs most); the same for any --workers (resume)."""
    size = CRITICAL_BATCH if critical else MAX_BATCH
    chunks = [idx[i:i + size] for idx in group_batches([c.scenario for c in cells]) for i in range(0, len(idx), size)]
    return [Unit(i, tuple(cells[k].index for k in idx)) for i, idx in enumerate(chunks)]


def _critical_key(horizon: float) -> str:
    return format(horizon, "g")


def run_unit(index: int, cells: list[tuple[int, dict, Scenario]], metrics: tuple[str, ...],
             critical: CriticalDelaySpec | None) -> UnitResult:
    """Run one unit (in a worker process): a row per cell, {cell, axis values..., metrics...}."""
    wall0 = time.perf_counter()
    scenarios = [sc for _, _, sc in cells]
    results = run_group(scenarios, record_trajectory=False)  # plan_units grouped them: one batch
    runs, simulated = len(results), sum(r.sim_time for r in results)
    rows = []
    for (cell, values, sc), res in zip(cells, results):
        summary = summarize(res)
        row = {"cell": cell, **values}
        row.update({m: summary[m] for m in metrics if m != "critical_delay" and m not in MARGIN_METRICS})
        row.update(margin_metrics(sc, metrics))  # the horizon-free margins (sweep_margins)
        if critical is not None:
            found = {}
            for args in critical.searches:
                horizon = args.horizon_for(sc)
                search = bracket_search(sc, args)
                runs, simulated = runs + search.found.runs, simulated + search.simulated_seconds
                found[_critical_key(horizon)] = finite_or_none(round(search.found.bounded_max, 9))  # k × res
            row["critical_delay"] = next(iter(found.values())) if len(found) == 1 else found
        rows.append(row)
    return UnitResult(index, rows, runs, simulated, time.perf_counter() - wall0)


def _unit_args(spec: SweepSpec, cells: list[Cell], unit: Unit) -> tuple:
    return (unit.index, [(c, cells[c].values, cells[c].scenario) for c in unit.cells], spec.metrics, spec.critical)


def estimate(spec: SweepSpec, cells: list[Cell], units: list[Unit], workers: int) -> tuple[int, float]:
    """(runs, wall time [s]) that the sweep is expected to take, from the cost model above."""
    runs, cost = 0, 0.0
    for unit in units:
        sc = cells[unit.cells[0]].scenario
        b = len(unit.cells)
        runs += b
        cost += BATCH_S + round(sc.duration / sc.sim.dt) * (PERIOD_S + RUN_S * b)
        if spec.critical is not None:
            grid = spec.critical.max / max(spec.critical.resolution, sc.sim.dt)
            rounds = 1 + math.ceil(math.log(max(grid / (POINTS - 1), 1.0)) / math.log(POINTS + 1))
            for h in spec.critical.horizons:
                steps = round((sc.duration if h is None else h) / sc.sim.dt)
                runs += b * rounds * POINTS
                cost += b * rounds * (BATCH_S + steps * (PERIOD_S + SEARCH_RUN_S * POINTS))
    return runs, cost / max(1, min(workers, len(units)))


def execute(spec: SweepSpec, cells: list[Cell], units: Iterable[Unit], workers: int,
            on_done: Callable[[UnitResult], None], client=None, on_wait: Callable[[str], None] = lambda m: None,
            worker_wait_s: float | None = None) -> None:
    """Run ``units``, calling ``on_done`` in the parent as each finishes (in any order): on a Dask
    ``client`` (``scheduler.connect``) when given, else in ``workers`` local processes. A worker
    process that dies ends the sweep with ``WorkerDied`` (the finished units were handed over)."""
    units = list(units)
    if client is not None:
        from .scheduler import run_on_cluster  # only with --scheduler

        run_on_cluster(client, [(run_unit, _unit_args(spec, cells, u)) for u in units], on_done, on_wait,
                       worker_wait_s)
        return
    if workers <= 1 or len(units) <= 1:
        for unit in units:
            on_done(run_unit(*_unit_args(spec, cells, unit)))
        return
    try:
        run_in_processes([(run_unit, _unit_args(spec, cells, u)) for u in units], workers, lambda _, r: on_done(r))
    except BrokenProcessPool:
        raise WorkerDied() from None


class WorkerDied(AppError):
    def __init__(self):
        super().__init__("a worker process died (killed, or out of memory); every batch finished before is "
                         "written whole: run the same command with --resume to continue")

