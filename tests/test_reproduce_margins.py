"""The report's margin section (app/commands/reproduce_margins*): its jobs, their merge and resume, its text."""

from __future__ import annotations

import json
import math

from app.commands import reproduce_margins as rm
from app.commands import reproduce_margins_runs as runs

OMEGAS, GAMMAS, HORIZONS = (12.0,), (1e4, 1e5), (30.0, 60.0)


def _square(x: float) -> dict:
    return {"squares": [x * x]}


def _named(name: str, value: float) -> dict:
    return {"by_name": {name: value}}


def test_jobs_merge_lists_and_dicts_and_skip_what_is_done():
    """run_jobs extends lists and updates dicts across jobs, saves after each, and skips the jobs already done."""
    saved = []
    jobs = [(_square, 2.0), (_square, 3.0), (_named, "a", 1.0), (_named, "b", 2.0)]
    out = runs.run_jobs(jobs, 1, save=lambda r: saved.append(json.loads(json.dumps(r))))
    assert sorted(out["squares"]) == [4.0, 9.0] and out["by_name"] == {"a": 1.0, "b": 2.0}
    assert len(saved) == 4 and len(saved[0]["done"]) == 1
    again = runs.run_jobs(jobs + [(_square, 5.0)], 1, out=json.loads(json.dumps(saved[1])))
    assert sorted(again["squares"]) == [4.0, 9.0, 25.0] and again["by_name"] == {"a": 1.0, "b": 2.0}


def test_the_jobs_cover_every_case_and_horizon_once():
    """section_jobs has one search per (scenario, horizon) over every case, one Floquet job per case, the quick jobs first."""
    jobs = runs.section_jobs(None, (8.0, 12.0), GAMMAS, HORIZONS, True, True, 0.2, (1.25,), True)
    names = [j[0].__name__ for j in jobs]
    assert names[:5] == ["linear_job", "paper_gap_job", "ratchet_job", "drag_job", "dt_study_job"]
    searched = [(j[1], tuple(c[0] for c in j[3]), j[4]) for j in jobs if j[0] is runs.search_job]
    assert len(searched) == len(set(searched)) == 2 * len(HORIZONS)
    assert all(len(cases) == 2 * (len(GAMMAS) + 1) for _, cases, _ in searched)  # each ωc's L1 cases and reference
    assert names.count("floquet_job") == 2 * (len(GAMMAS) + 1)
    assert len({runs.job_key(j) for j in jobs}) == len(jobs)


def _results(with_search: bool) -> dict:
    cases = runs.cases(OMEGAS, GAMMAS)
    lin = {"margin": 0.15, "continuous_margin": 0.149, "rho": 1.14, "wall_time": 1.0, "crossover_frequency": 8.0}
    res = {"linear": {c: {"1ms": dict(lin), "fine": dict(lin)} for c, _ in cases},
           "floquet": {c: {"margin": 0.22, "continuous_margin": None, "rho": 0.76, "wall_time": 30.0,
                           "crossover_frequency": None} for c, _ in cases},
           "ratchet": {"t": [0.0, 1.0, 2.0], "rho": [0.8, 0.9, 2.0], "end": "diverged at 2.0 s", "delay": 0.212},
           "paper_gap": [[0.25, 0.08, 6.0, 8.0], [1.25, 0.096, 7.3, 9.3]],
           "dt_study": [{"controller.gamma": g, "sim.dt": dt, "controller.type": "l1", "linear_margin": 0.15,
                         "continuous_margin": 0.149} for g in GAMMAS for dt in (0.001, 0.00025)]}
    ref = f"reference system, ωc = {OMEGAS[0]:g}"
    res["linear"][ref]["1ms"]["rho"] = math.nan  # the reference system has no ρ
    res["floquet"][ref] = {"error": "not a periodic orbit"}
    if with_search:
        res["search"] = [[name, c, h, 0.16] for name in ("step", "sinusoid") for c, _ in cases for h in HORIZONS[:1]]
    return res


def test_the_section_has_a_row_per_case_and_says_what_did_not_run(tmp_path):
    """Every case has its row in both tables; a search not run says so; an error is shown in its cell; figures written."""
    text = rm.margin_section(tmp_path, json.loads(json.dumps(_results(True))), OMEGAS, GAMMAS, HORIZONS)
    assert text.startswith("## Delay margin: simulated search against linearization")
    for label, _ in runs.cases(OMEGAS, GAMMAS):
        assert text.count(f"| {label} |") == 2
    static = [line for line in text.splitlines() if line.startswith("| l1, ωc = 12, Γ = 1e+04 |")][0]
    assert static.split(" | ")[-2:] == ["160.0", "not run |"]
    assert "| reference system, ωc = 12 | no ρ / " in text and "not a periodic orbit" in text
    assert "| l1, Γ = 1e+04 | 150.0 | 150.0 | 149.0 |" in text
    assert (tmp_path / "margin_vs_gamma.png").stat().st_size > 0 and (tmp_path / "margin_rho_ratchet.png").is_file()


def test_the_paper_gap_reading_is_stated_only_when_the_ratio_holds():
    """The paper's 0.0589 is read as a torque only if rad per N m agrees over the models (within 20 %)."""
    holds = "\n".join(rm.paper_gap_reading([[0.25, 0.08, 6.0, 8.0], [1.25, 0.096, 7.3, 9.3]]))
    assert "implies an arm needing about" in holds
    fails = "\n".join(rm.paper_gap_reading([[0.25, 0.02, 6.0, 8.0], [1.25, 0.096, 7.3, 9.3]]))
    assert "does not scale with that torque alone" in fails and "implies" not in fails
