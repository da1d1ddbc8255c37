"""``l1arm sweep``: validate the spec and every cell, plan, run the units, write and print the results.

Nothing runs before the spec, every cell's scenario and every robot variant are checked;
``--plan`` stops after the plan. ``--json`` prints {name, cells, runs, simulated_seconds,
wall_time, throughput, workers, scheduler, out, results}; throughput is simulated seconds per
wall-clock second of this session. ``--scheduler tcp://HOST:PORT`` sends the units to a Dask cluster.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from app.analysis.scheduler import check_address, connect, worker_threads
from app.analysis.sweep_run import estimate, execute, plan_units
from app.analysis.sweep_spec import load_spec
from app.errors import UsageError

from .sweep_files import SweepFolder, to_csv
from .sweep_progress import SweepProgress

MAX_PRINTED_ROWS = 20


def default_workers() -> int:
    return os.cpu_count() or 1


def run_sweep(spec_path: str, overrides: list[str], workers: int | None, out: Path | None, as_json: bool,
              plan_only: bool, resume: bool, scheduler: str | None = None, stdout=None, stderr=None) -> int:
    stdout = sys.stdout if stdout is None else stdout
    if scheduler is not None and workers is not None:
        raise UsageError("--workers: the scheduler's cluster decides the workers; give --workers or --scheduler")
    workers = default_workers() if workers is None else workers
    if workers < 1:
        raise UsageError(f"--workers: expected an integer >= 1, got {workers}")
    if scheduler is not None:
        check_address(scheduler)
    if resume and out is None:
        raise UsageError("--resume: give the --out folder of the sweep to resume")
    spec = load_spec(spec_path, overrides)
    cells = spec.cells()
    units = plan_units(cells, spec.critical is not None)
    runs_est, wall_est = estimate(spec, cells, units, workers)
    if plan_only:
        plan = {"name": spec.name, "cells": len(cells), "batches": len(units), "runs": runs_est,
                "estimated_wall_time": wall_est, "workers": workers, "axes": {a: len(v) for a, v in spec.axes.items()}}
        if as_json:
            print(json.dumps(plan), file=stdout)
        else:
            print(f"sweep {spec.name}: {len(cells)} cells in {len(units)} batches, about {runs_est} runs; "
                  f"estimated {wall_est:.1f} s on {workers} worker(s) (nothing run)", file=stdout)
        return 0
    folder = SweepFolder(out, spec, resume) if out is not None else None
    client = connect(scheduler) if scheduler is not None else None
    try:
        return _run(spec, cells, units, workers, folder, out, as_json, stdout, stderr, client)
    finally:
        if client is not None:
            client.close()


def _run(spec, cells, units, workers, folder, out, as_json, stdout, stderr, client) -> int:
    if client is not None:
        workers = worker_threads(client)
    rows = dict(folder.rows) if folder is not None else {}
    todo = [u for u in units if not all(c in rows for c in u.cells)]
    totals = {"runs": 0, "simulated": 0.0}
    wall0 = time.perf_counter()
    with SweepProgress(spec.name, len(cells), stderr) as progress:
        progress.start_from(sum(len(u.cells) for u in units) - sum(len(u.cells) for u in todo))

        def on_done(result) -> None:
            for row in result.rows:
                rows[row["cell"]] = row
            if folder is not None:
                folder.add(result.rows)
            totals["runs"] += result.runs
            totals["simulated"] += result.simulated_seconds
            progress.update(len(rows), totals["runs"])

        execute(spec, cells, todo, workers, on_done, client)
    wall = time.perf_counter() - wall0
    ordered = [rows[k] for k in sorted(rows)]
    files = []
    if folder is not None:
        from .sweep_figures import write_figures  # matplotlib only when files are asked for

        write_figures(folder.dir, spec, ordered)
        files = [str(p) for p in folder.files()]
    summary = {"name": spec.name, "cells": len(cells), "runs": totals["runs"],
               "simulated_seconds": totals["simulated"], "wall_time": wall,
               "throughput": totals["simulated"] / wall if wall > 0 else None, "workers": workers,
               "scheduler": None if client is None else client.scheduler.address, "out": None if out is None else str(out),
               "skipped_batches": len(units) - len(todo), "results": ordered}
    if as_json:
        print(json.dumps(summary, allow_nan=False), file=stdout)
        return 0
    print(f"sweep {spec.name}: {len(cells)} cells, {totals['runs']} runs, {totals['simulated']:.0f} simulated s "
          f"in {wall:.1f} s ({summary['throughput'] or 0:.1f}x real time, {workers} worker(s); "
          f"{summary['skipped_batches']} batches already done)", file=stdout)
    text = to_csv(ordered).splitlines()
    for line in text[: MAX_PRINTED_ROWS + 1]:
        print("  " + line, file=stdout)
    if len(text) > MAX_PRINTED_ROWS + 1:
        print(f"  ... {len(text) - 1 - MAX_PRINTED_ROWS} more rows" + (" in results.csv" if files else ""), file=stdout)
    for f in files:
        print(f"  wrote {f}", file=stdout)
    return 0
