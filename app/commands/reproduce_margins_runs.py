"""The computations behind the report's margin section, as independent jobs run on worker processes.

The section's grid (static hold and sinusoid × ωc × Γ and the reference system; linear / Floquet
margins; the simulated search at three horizons; the ρ ratchet's run; the paper-gap runs; the
``margin-vs-dt`` study) is a list of jobs, each a module-level function of picklable arguments
returning plain data. The searches of one scenario and horizon run in lockstep
(``critical_search.bracket_searches``: each round's delays of every case in one batch, cheaper per
run than the 16 of one search, so that 4 delays per round suffice), the Floquet margins one job per case.
``run_jobs`` runs them on ``workers`` spawned processes, biggest first, and calls ``progress``
as each ends; a failing job ends the section with its error (nothing half-written: the parent
writes every file).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Callable

import numpy as np

from app.analysis.critical_search import bracket_searches, with_delay
from app.analysis.delay_search_args import DEFAULT_HIGH_S, DEFAULT_RESOLUTION_S, DelaySearchArgs
from app.analysis.linear_margin.engine_state import get_rho
from app.analysis.linear_margin.margin import compute_margin
from app.analysis.process_pool import run_in_processes
from app.config import load_scenario
from app.errors import AppError
from app.sim.simulation import Simulation

SEARCH_RESOLUTION_S, SEARCH_HIGH_S = DEFAULT_RESOLUTION_S, DEFAULT_HIGH_S
SEARCH_POINTS = 4  # delays per case and round: 4 rounds of 4 (16 runs) instead of 3 of 16 (48); the cases fill the batch
DRAG_DELAYS_S = (0.150, 0.154, 0.156)  # [s] around the dashboard's 20 s search of the drag task (154 ms)


def case_label(omega_c: float, gamma: float | None = None) -> str:
    """A case's label (its key in the results): L1 at (ωc, Γ), or the reference system at ωc (``gamma`` None)."""
    return f"reference system, ωc = {omega_c:g}" if gamma is None else f"l1, ωc = {omega_c:g}, Γ = {gamma:.0e}"


def cases(omegas, gammas) -> list[tuple[str, list[str]]]:
    """(label, --set overrides) of every case: L1 over ωc × Γ, then the reference system per ωc."""
    out = []
    for w in omegas:
        out += [(case_label(w, g), [f"controller.omega_c={w}", f"controller.gamma={g}"]) for g in gammas]
        out.append((case_label(w), [f"controller.omega_c={w}", "controller.type=reference-system"]))
    return out


def _margin(name: str, sets: list[str], method: str) -> dict:
    """The margin's fields, or ``error``: the first line of why there is none."""
    try:
        r = compute_margin(load_scenario(name, sets), method)
    except AppError as exc:
        return {"error": str(exc).splitlines()[0]}
    return {"margin": r.margin, "continuous_margin": r.continuous_margin, "rho": r.rho, "wall_time": r.wall_time,
            "crossover_frequency": r.crossover_frequency}


def linear_job(case_list: list) -> dict:
    """Per case: the step hold's linear margin at dt = 1 ms and at the step's own 0.25 ms."""
    return {"linear": {label: {"1ms": _margin("step", ["sim.dt=0.001", "duration=4", *sets], "linear"),
                               "fine": _margin("step", ["duration=4", *sets], "linear")} for label, sets in case_list}}


def floquet_job(label: str, sets: list[str]) -> dict:
    """One case's Floquet margin along the sinusoid at dt = 1 ms, at the undelayed orbit's ρ."""
    return {"floquet": {label: _margin("sinusoid", sets, "floquet")}}


def search_job(name: str, base_sets: list[str], case_list: list, horizon: float) -> dict:
    """Every case's simulated critical delay (the largest bounded delay [s]) over ``horizon`` [s], in lockstep:
    rows [scenario, case, horizon, delay]."""
    scs = [load_scenario(name, [*base_sets, *sets, f"duration={horizon}"]) for _, sets in case_list]
    found = bracket_searches(scs, DelaySearchArgs(None, SEARCH_RESOLUTION_S, SEARCH_HIGH_S), SEARCH_POINTS)
    return {"search": [[name, label, horizon, s.found.bounded_max] for (label, _), s in zip(case_list, found)]}


def ratchet_job(delay_s: float, duration: float = 60.0, every: int = 50) -> dict:
    """ρ(t) of the sinusoid run from rest with the delay on from t = 0: t, ρ, how it ended."""
    sim = Simulation(with_delay(load_scenario("sinusoid"), delay_s, duration))
    t, rho = [], []
    while sim.t < duration - 1e-9 and sim.step() is not None:
        if sim.k % every == 0:
            t.append(sim.t)
            rho.append(get_rho(sim.engine, 0))
    end = f"diverged at {sim.t:.1f} s" if sim.status != "ok" else f"bounded to {duration:g} s"
    return {"ratchet": {"t": t, "rho": rho, "end": end, "delay": delay_s}}


def drag_job(delays_s: tuple, settle_s: float = 3.5) -> dict:
    """The dashboard's drag task: its hold's linear margin at the undelayed run's ρ, and for each delay
    the ρ a run from rest with that delay reaches in ``settle_s`` [s] and the margin at that ρ."""
    from app.dashboard.live_scenario import scenario_for
    from app.dashboard.settings import Settings

    sc = scenario_for(dataclasses.replace(Settings(), mode="drag"))
    base = compute_margin(sc, "linear")
    rows = []
    for d in delays_s:
        sim = Simulation(with_delay(sc, d, settle_s))
        while sim.t < settle_s - 1e-9 and sim.step() is not None:
            pass
        rho = get_rho(sim.engine, 0)
        rows.append([d, rho, compute_margin(sc, "linear", rho=rho).margin])
    return {"drag": {"margin": base.margin, "rho": base.rho, "rows": rows}}


def merge(into: dict, part: dict) -> None:
    """A job's dict into the section's: lists extend, dicts update, the rest is set."""
    for key, value in part.items():
        if isinstance(value, list) and isinstance(into.get(key), list):
            into[key].extend(value)
        elif isinstance(value, dict) and isinstance(into.get(key), dict):
            into[key].update(value)
        else:
            into[key] = value


def paper_gap_job(payloads: tuple) -> dict:
    """Per payload: [payload, the reference system's max RMS error on the sinusoid, the shoulder's
    inverse-dynamics torque along the reference (RMS, peak) [N m]]."""
    from app.analysis.summary import summarize
    from app.sim import run_scenario
    from app.sim.build import load_scenario_robot
    from robots import RigidBodyDynamics

    rows = []
    for m in payloads:
        sc = load_scenario("sinusoid", ["controller.type=reference-system", f"robot.payload={m}"])
        res = run_scenario(sc)
        dt = sc.sim.dt
        v = np.gradient(res.qd, dt, axis=0)
        tau = RigidBodyDynamics(load_scenario_robot(sc, {})).inverse_dynamics(res.qd, v, np.gradient(v, dt, axis=0))
        rows.append([m, summarize(res)["max_rms_error"], float(np.sqrt(np.mean(tau[:, 0] ** 2))),
                     float(np.max(np.abs(tau[:, 0])))])
    return {"paper_gap": rows}


def dt_study_job(out_dir: str) -> dict:
    """The ``margin-vs-dt`` study's rows, run into OUT/studies/margin-vs-dt (replaced if there), in this process."""
    from .reproduce_studies import _run

    return {"dt_study": _run("margin-vs-dt", Path(out_dir), workers=1)}


def run_jobs(jobs: list[tuple], workers: int, progress: Callable[[str], None] = lambda m: None,
             out: dict | None = None, save: Callable[[dict], None] = lambda res: None) -> dict:
    """Each job ``(function, *args)`` on ``workers`` processes (in this one for 1), in the order given,
    skipping those ``out["done"]`` names; the union of their dicts merged into ``out``, ``save(out)``
    after each job (a run stopped part-way keeps every finished job)."""
    out = {"done": []} if out is None else out
    out.setdefault("done", [])
    jobs = [j for j in jobs if job_key(j) not in out["done"]]
    t0 = time.perf_counter()

    def done(i, part):
        merge(out, part)
        out["done"].append(job_key(jobs[i]))
        save(out)
        progress(f"margins: job {i + 1}/{len(jobs)} ({job_key(jobs[i])[:70]}) done at {time.perf_counter() - t0:.0f} s")

    if workers <= 1:
        for i, (fn, *args) in enumerate(jobs):
            done(i, fn(*args))
        return out
    run_in_processes([(fn, tuple(args)) for fn, *args in jobs], workers, done)
    return out


def section_jobs(out_dir: Path, omegas, gammas, horizons, search: bool, sinusoid: bool, ratchet_delay_s: float,
                 payloads: tuple, dt_study: bool) -> list[tuple]:
    """The section's jobs, in the order a partial run is most useful in: the quick margins, the paper
    gap, the ratchet's run and the dt study, then the searches at the shortest horizon, the Floquet
    margins (one job per case) and the longer horizons; each search job every case of one scenario and
    horizon (their rounds share one batch of ~70 runs)."""
    cl = cases(omegas, gammas)
    jobs = [(linear_job, cl), (paper_gap_job, tuple(payloads)), (ratchet_job, ratchet_delay_s), (drag_job, DRAG_DELAYS_S)]
    if dt_study:
        jobs.append((dt_study_job, str(out_dir)))
    searches = [[(search_job, name, base, cl, h) for name, base in (("step", ["sim.dt=0.001"]), ("sinusoid", []))
                 if name == "step" or sinusoid] for h in sorted(horizons)] if search else []
    floquet = [(floquet_job, label, sets) for label, sets in cl] if sinusoid else []
    return jobs + (searches[0] if searches else []) + floquet + [j for group in searches[1:] for j in group]


def job_key(job: tuple) -> str:
    """A job's name in the data file (what a later run skips as done): function and arguments."""
    fn, *args = job
    return fn.__name__ + repr([a if not isinstance(a, list) or not a or not isinstance(a[0], tuple)
                               else [c[0] for c in a] for a in args])


def ms(x) -> str:
    """[s] as ms with one decimal; — for none, ∞ for unbounded."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    return "∞" if math.isinf(x) else f"{x * 1e3:.1f}"
