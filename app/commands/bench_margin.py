"""``l1arm bench``'s margin section: a linear margin, a Floquet margin and a 6 × 6 linear margin map, timed.

- linear: ``l1arm margin step`` (the settling run, Newton's refinement, the Jacobian, the crossing
  and its check), at the step's own dt (0.25 ms) and at 1 ms;
- floquet: ``l1arm margin sinusoid`` (the orbit, 9425 Jacobians, the monodromies of the search);
- map: the linear margin of the step's hold over Γ = 1e3…1e6 × ωc = 6…20 (6 × 6), at 1 ms: half the
  rows on each of 2 processes, each settling its 18 cells in one batch.

Issue 19's targets on the 2-core machine: a static margin < 2 s including the settling run, a
Floquet margin < 60 s, the map < 60 s. The wall times are this process's (the machine may be loaded:
compare figures measured at the same moment only).
"""

from __future__ import annotations

import time

import numpy as np

from app.analysis.linear_margin.margin import MarginResult, compute_margin, linear_results
from app.config import load_scenario

from .reproduce_margins_runs import run_jobs

GAMMAS = tuple(float(g) for g in np.logspace(3, 6, 6))
OMEGAS = (6.0, 8.0, 10.0, 12.0, 16.0, 20.0)
WORKERS = 2  # the 2-core machine's


def map_rows(omegas: tuple, gammas: tuple, sets: tuple) -> dict:
    """Rows of the map: {ωc: [linear margin [s] per Γ]}, their settling runs in one batch (``linear_results``)."""
    cells = [load_scenario("step", [*sets, f"controller.gamma={g}", f"controller.omega_c={w}"])
             for w in omegas for g in gammas]
    found = [r.margin if isinstance(r, MarginResult) else np.nan for r in linear_results(cells)]
    return {w: found[i * len(gammas):(i + 1) * len(gammas)] for i, w in enumerate(omegas)}


def linear_map(gammas=GAMMAS, omegas=OMEGAS, sets=("sim.dt=0.001", "duration=4"),
               workers: int = WORKERS) -> tuple[np.ndarray, float]:
    """The linear margins [s] (len(omegas), len(gammas)) of the step's hold and the wall time [s]
    (process start-up included): the cells are independent, so the rows are shared out to ``workers``
    processes, each settling its cells in one batch."""
    t0 = time.perf_counter()
    omegas = [float(w) for w in omegas]
    parts = [tuple(omegas[i::workers]) for i in range(workers) if omegas[i::workers]]
    rows = run_jobs([(map_rows, part, tuple(gammas), tuple(sets)) for part in parts], len(parts))
    return np.array([rows[w] for w in omegas]), time.perf_counter() - t0


def margin_bench(quick: bool = False) -> dict:
    """Wall times [s] and the margins [s] they gave."""
    rows = {}
    for name, sets in (("linear step (0.25 ms)", []), ("linear step (1 ms)", ["sim.dt=0.001"])):
        r = compute_margin(load_scenario("step", sets), "linear")
        rows[name] = {"margin": r.margin, "continuous_margin": r.continuous_margin, "wall_time": r.wall_time}
    if not quick:
        r = compute_margin(load_scenario("sinusoid", []), "floquet")
        rows["floquet sinusoid (1 ms)"] = {"margin": r.margin, "continuous_margin": None, "wall_time": r.wall_time}
    grid = (GAMMAS[:2], OMEGAS[:2]) if quick else (GAMMAS, OMEGAS)
    margins, wall = linear_map(*grid)
    rows[f"linear map {len(grid[1])} × {len(grid[0])} (1 ms)"] = {
        "margin": float(np.nanmin(margins)), "continuous_margin": None, "wall_time": wall}
    return rows


def format_margin(rows: dict) -> str:
    lines = ["margins (horizon-free; wall time of this process, machine possibly loaded):"]
    for name, r in rows.items():
        cont = "" if r["continuous_margin"] is None else f", continuous {r['continuous_margin'] * 1e3:.1f} ms"
        what = "smallest " if name.startswith("linear map") else ""
        lines.append(f"  {name:28s} {r['wall_time']:7.1f} s   ({what}margin {r['margin'] * 1e3:.1f} ms{cont})")
    return "\n".join(lines)
