"""``l1arm bench``'s sweep section: a sweep's throughput with local workers and on a Dask cluster.

A fixed sweep (the paper's sinusoid over Γ × ωc, no critical delay: each batch is pure
simulation) is run with 1 and 2 local worker processes and on a ``LocalCluster`` of 1 and 2
worker processes (127.0.0.1), reported as simulated seconds per wall second and as the speed-up
of 2 workers over 1. The results of every way are the same rows (the sweep tests check that).
"""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

from .sweep import SweepResult, run_sweep

SPEC = """name: bench-sweep
scenario: sinusoid
set: {{duration: {duration}}}
grid:
  controller.gamma: {{logspace: [3, 6, 16]}}
  controller.omega_c: [8, 12, 16, 20, 24, 30, 36, 40]
metrics: [status, max_rms_error]
"""


def _run(spec_path: str, **kwargs) -> SweepResult:
    return run_sweep(spec_path, workers=kwargs.get("workers"), scheduler=kwargs.get("scheduler"), stderr=io.StringIO())


def sweep_bench(quick: bool = False) -> dict:
    """Throughput of one sweep (128 cells) by local processes and a LocalCluster, 1 and 2 workers."""
    from distributed import LocalCluster  # the bench shows the cluster path; runs need no cluster

    duration = 1.0 if quick else 5.0
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        spec_path = str(Path(tmp) / "bench-sweep.yaml")
        Path(spec_path).write_text(SPEC.format(duration=duration), encoding="utf-8")
        for workers in (1, 2):
            r = _run(spec_path, workers=workers)
            rows.append({"how": "local processes", "workers": workers, "cells": r.cells,
                         "simulated_seconds": r.simulated_seconds, "wall_time": r.wall_time,
                         "throughput": r.throughput})
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                              dashboard_address=None) as cluster:
                r = _run(spec_path, scheduler=cluster.scheduler_address)
            rows.append({"how": "Dask LocalCluster", "workers": workers, "cells": r.cells,
                         "simulated_seconds": r.simulated_seconds, "wall_time": r.wall_time,
                         "throughput": r.throughput})
    for row in rows:
        one = next(x for x in rows if x["how"] == row["how"] and x["workers"] == 1)
        row["speedup_vs_one_worker"] = row["throughput"] / one["throughput"]
    return {"cells": rows[0]["cells"], "duration": duration, "rows": rows}


def format_sweep(b: dict) -> str:
    lines = [f"sweep ({b['cells']} cells of the {b['duration']:g} s sinusoid, Γ x ωc, no trajectory)",
             f"  {'how':18s} {'workers':>7s} {'wall s':>7s} {'x real time':>11s} {'vs 1 worker':>11s}"]
    for r in b["rows"]:
        lines.append(f"  {r['how']:18s} {r['workers']:7d} {r['wall_time']:7.2f} {r['throughput']:11.1f} "
                     f"{r['speedup_vs_one_worker']:10.2f}x")
    return "\n".join(lines)
