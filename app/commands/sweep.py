"""``l1arm sweep``: validate the spec and every cell, plan, run the units, write and print the results.

The library calls are ``plan_sweep`` (a ``SweepPlan``, nothing run) and ``run_sweep`` (a
``SweepResult``); ``main`` prints them. Nothing runs before the spec, every cell's scenario and
every robot variant are checked. ``--json`` prints ``SweepResult.as_json()``: {name, cells, runs,
simulated_seconds, wall_time, throughput, workers, scheduler, out, skipped_batches, results};
throughput is simulated seconds per wall-clock second of this session. ``--workers`` is capped at
what helps: the machine's cores and the sweep's batches (a note on stderr says so).
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from app.analysis.scheduler import check_address, connect, worker_threads
from app.analysis.sweep_run import estimate, execute, plan_units
from app.analysis.sweep_spec import SweepSpec, load_spec
from app.errors import UsageError
from app.outputs.sweep_files import SweepFolder, to_csv

from .options import add_overrides, positive_int
from .sweep_progress import SweepProgress

NAME = "sweep"
MAX_PRINTED_ROWS = 20


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep would run: cells, batches, runs and the estimated wall time [s] on ``workers``."""

    name: str
    cells: int
    batches: int
    runs: int
    estimated_wall_time: float
    workers: int
    axes: dict
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: every cell's row (``results``, by cell index) and what it cost."""

    name: str
    cells: int
    runs: int
    simulated_seconds: float  # [s]
    wall_time: float  # [s] of this session
    throughput: float | None  # simulated seconds per wall second
    workers: int
    scheduler: str | None
    out: str | None
    skipped_batches: int
    results: list = field(default_factory=list)
    files: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def as_json(self) -> dict:
        out = asdict(self)
        del out["files"], out["notes"]
        return out


def cores() -> int:
    return os.cpu_count() or 1


def choose_workers(requested: int | None, batches: int) -> tuple[int, tuple[str, ...]]:
    """Processes to run: ``requested`` (default: every core), capped at the cores and the batches; a note when capped."""
    cap = max(1, min(cores(), batches))
    if requested is None or requested <= cap:
        return min(cap, requested or cap), ()
    return cap, (f"--workers {requested}: using {cap} (this machine has {cores()} cores and the sweep "
                 f"{batches} batches; more processes would only compete)",)


def _spec(spec: str | SweepSpec, overrides) -> SweepSpec:
    return spec if isinstance(spec, SweepSpec) else load_spec(spec, list(overrides))


def plan_sweep(spec: str | SweepSpec, overrides=(), workers: int | None = None) -> SweepPlan:
    """The plan of a sweep: every cell built and checked, nothing run."""
    spec = _spec(spec, overrides)
    cells = spec.cells()
    units = plan_units(cells, spec.critical is not None)
    workers, notes = choose_workers(workers, len(units))
    runs, wall = estimate(spec, cells, units, workers)
    return SweepPlan(spec.name, len(cells), len(units), runs, wall, workers,
                     {a: len(v) for a, v in spec.axes.items()}, notes)


def run_sweep(spec: str | SweepSpec, overrides=(), workers: int | None = None, out: Path | None = None,
              resume: bool = False, scheduler: str | None = None, stderr=None,
              worker_wait_s: float | None = None) -> SweepResult:
    """Run every cell (skipping the batches ``resume`` finds done in ``out``); progress on ``stderr``.
    ``worker_wait_s`` [s]: how long a cluster without workers is waited for (``scheduler.WORKER_WAIT_S``)."""
    if scheduler is not None and workers is not None:
        raise UsageError("--workers: the scheduler's cluster decides the workers; give --workers or --scheduler")
    if scheduler is not None:
        check_address(scheduler)
    if resume and out is None:
        raise UsageError("--resume: give the --out folder of the sweep to resume")
    spec = _spec(spec, overrides)
    cells = spec.cells()
    units = plan_units(cells, spec.critical is not None)
    workers, notes = choose_workers(workers, len(units))
    stream = sys.stderr if stderr is None else stderr
    for note in notes:
        print(f"l1arm sweep: {note}", file=stream)
    folder = SweepFolder(out, spec, resume, cells) if out is not None else None
    client = connect(scheduler) if scheduler is not None else None
    try:
        if client is not None:
            workers = worker_threads(client)
        return _run(spec, cells, units, workers, folder, stream, client, notes, worker_wait_s)
    finally:
        if client is not None:
            client.close()


def _run(spec, cells, units, workers, folder, stream, client, notes, worker_wait_s) -> SweepResult:
    rows = dict(folder.rows) if folder is not None else {}
    todo = [u for u in units if not all(c in rows for c in u.cells)]
    totals = {"runs": 0, "simulated": 0.0}
    wall0 = time.perf_counter()
    with SweepProgress(spec.name, len(cells), stream) as progress:
        progress.start_from(sum(len(u.cells) for u in units) - sum(len(u.cells) for u in todo))

        def on_done(result) -> None:
            for row in result.rows:
                rows[row["cell"]] = row
            if folder is not None:
                folder.add(result.rows)
            totals["runs"] += result.runs
            totals["simulated"] += result.simulated_seconds
            progress.update(len(rows), totals["runs"])

        execute(spec, cells, todo, workers, on_done, client, progress.waiting, worker_wait_s)
    wall = time.perf_counter() - wall0
    ordered = [rows[k] for k in sorted(rows)]
    files: tuple[str, ...] = ()
    if folder is not None:
        from app.outputs.sweep_figures import write_figures  # matplotlib only when files are asked for

        write_figures(folder.dir, spec, ordered)
        files = tuple(str(p) for p in folder.files())
    return SweepResult(spec.name, len(cells), totals["runs"], totals["simulated"], wall,
                       totals["simulated"] / wall if wall > 0 else None, workers,
                       None if client is None else client.scheduler.address,
                       None if folder is None else str(folder.dir), len(units) - len(todo), ordered, files, notes)


def register(sub) -> None:
    sw = sub.add_parser(NAME, help="run a grid of scenarios (a sweep spec YAML); batched, in processes")
    sw.add_argument("spec")
    add_overrides(sw)
    sw.add_argument("--workers", type=positive_int("--workers"), default=None,
                    help="processes (default, and at most: the cores, and the sweep's batches)")
    sw.add_argument("--out", type=Path, help="write results.csv, results.jsonl, spec.yaml and figures here")
    sw.add_argument("--json", action="store_true", help="print one JSON object with every cell's results")
    sw.add_argument("--plan", action="store_true", help="print cells, runs and a wall-time estimate; run nothing")
    sw.add_argument("--resume", action="store_true", help="skip the batches already finished in --out")
    sw.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the batches on a Dask distributed cluster")
    sw.add_argument("--wait-for-workers", type=positive_int("--wait-for-workers"), default=None, metavar="S",
                    help="[s] with --scheduler: how long a cluster without workers is waited for (default 120)")
    sw.set_defaults(handler=main)


def main(args) -> int:
    if args.plan:
        plan = plan_sweep(args.spec, args.overrides, args.workers)
        for note in plan.notes:
            print(f"l1arm sweep: {note}", file=sys.stderr)
        if args.json:
            print(json.dumps({k: v for k, v in asdict(plan).items() if k != "notes"}))
        else:
            print(f"sweep {plan.name}: {plan.cells} cells in {plan.batches} batches, about {plan.runs} runs; "
                  f"estimated {plan.estimated_wall_time:.1f} s on {plan.workers} worker(s) (nothing run)")
        return 0
    result = run_sweep(args.spec, args.overrides, args.workers, args.out, args.resume, args.scheduler,
                       worker_wait_s=args.wait_for_workers)
    if args.json:
        print(json.dumps(result.as_json(), allow_nan=False))
        return 0
    print(f"sweep {result.name}: {result.cells} cells, {result.runs} runs, {result.simulated_seconds:.0f} simulated s "
          f"in {result.wall_time:.1f} s ({result.throughput or 0:.1f}x real time, {result.workers} worker(s); "
          f"{result.skipped_batches} batches already done)")
    text = to_csv(result.results).splitlines()
    for line in text[: MAX_PRINTED_ROWS + 1]:
        print("  " + line)
    if len(text) > MAX_PRINTED_ROWS + 1:
        print(f"  ... {len(text) - 1 - MAX_PRINTED_ROWS} more rows" + (" in results.csv" if result.files else ""))
    for f in result.files:
        print(f"  wrote {f}")
    return 0
