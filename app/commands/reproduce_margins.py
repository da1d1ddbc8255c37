"""The report section "Delay margin: simulated search against linearization" (issue 19 item 5).

For a static hold (the step's target, α = 1) and the paper's sinusoid, over ωc and Γ and for the
reference system: the horizon-free margin (linear at the hold, Floquet along the orbit at its own ρ;
sampled at the dt stated, and the continuous limit where there is one) beside the simulated critical
delay at several horizons; the ρ ratchet (why short horizons overstate and long ones land below the
Floquet margin) with a figure; the sampling's share from the ``margin-vs-dt`` study's rows.

``collect(out_dir, ...)`` runs the section's jobs (``reproduce_margins_runs``: 2 worker processes,
the results kept in OUT/margins_data.json after each job, so a stopped run goes on where it
stopped); ``margin_section(out_dir, results)`` returns the markdown and writes its figures.
``python -m app.commands.reproduce_margins OUT [--quick] [--only JOBS] [--render]`` writes
OUT/margins.md, which ``l1arm reproduce --out OUT`` appends to its report.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from app.outputs.atomic import check_out_dir, write_text_atomic
from app.outputs.margin_figures import margin_vs_gamma_figure, ratchet_figure
from app.outputs.paper_numbers import PAPER

from .reproduce_margins_runs import SEARCH_HIGH_S, case_label, cases, ms, run_jobs, section_jobs

HORIZONS = (30.0, 60.0, 120.0)
OMEGAS = (8.0, 12.0, 20.0)
GAMMAS = (1e3, 1e4, 1e5, 1e6, 1e7)
PAYLOADS = (0.25, 1.25, 2.5)  # [kg] three models of the paper arm
WORKERS = 2
DATA = "margins_data.json"


def searched(res: dict, name: str) -> dict:
    """{(case, horizon): critical delay [s]} of one scenario's searches."""
    return {(label, h): v for n, label, h, v in res.get("search", []) if n == name}


def _search(res: dict, name: str, label: str, h: float) -> str:
    found = searched(res, name)
    if (label, h) not in found:
        return "not run"
    v = found[(label, h)]
    return f"≥ {SEARCH_HIGH_S * 1e3:.0f}" if v is not None and v >= SEARCH_HIGH_S - 1e-9 else ms(v)


def _rho(x) -> str:
    return "no ρ" if x is None or x != x else f"{x:.3g}"


def _cell(r: dict, key: str) -> str:
    return r["error"] if "error" in r else ms(r[key])


def static_table(res: dict, omegas, gammas, horizons) -> list[str]:
    names = ["case", "ρ, 1 ms / 0.25 ms", "linear, 1 ms [ms]", "linear, 0.25 ms [ms]", "continuous [ms]"]
    lines = ["| " + " | ".join(names + [f"search {h:g} s, 1 ms [ms]" for h in horizons]) + " |",
             "|" + "---|" * (len(names) + len(horizons))]
    for label, _ in cases(omegas, gammas):
        coarse, fine = res["linear"][label]["1ms"], res["linear"][label]["fine"]
        rho = "" if "error" in coarse else _rho(coarse["rho"]) + ("" if "error" in fine else f" / {_rho(fine['rho'])}")
        cont = "" if "error" in coarse else ms(coarse["continuous_margin"])
        cells = [rho, _cell(coarse, "margin"), _cell(fine, "margin"), cont]
        cells += [_search(res, "step", label, h) for h in horizons]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def sinusoid_table(res: dict, omegas, gammas, horizons) -> list[str]:
    lines = ["| case | ρ (orbit) | Floquet, 1 ms [ms] | " + " | ".join(f"search {h:g} s [ms]" for h in horizons) + " |",
             "|" + "---|" * (3 + len(horizons))]
    for label, _ in cases(omegas, gammas):
        r = res["floquet"][label]
        cells = ["" if "error" in r else _rho(r["rho"]), _cell(r, "margin")]
        cells += [_search(res, "sinusoid", label, h) for h in horizons]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def below_linear(res: dict, omegas, gammas, horizons) -> list[str]:
    """The static cases whose longest search run lands below the linear margin at 1 ms (a reading, or nothing)."""
    found, lin = searched(res, "step"), res.get("linear", {})
    below = []
    for label, _ in cases(omegas, gammas):
        done = [h for h in horizons if (label, h) in found]
        r = lin.get(label, {}).get("1ms", {})
        v = found[(label, done[-1])] if done else None
        if v is not None and v < SEARCH_HIGH_S - 1e-9 and r and "error" not in r and v < r["margin"] - 0.0015:
            below.append(f"{label} ({ms(found[(label, done[-1])])} over {done[-1]:g} s against {ms(r['margin'])})")
    if not below:
        return []
    return ["", "Where a search lands below the linear margin — " + "; ".join(below) + " — the delayed run's own "
            "transient from rest lifted ρ above the undelayed run's, and the linear margin is one at a given ρ (it "
            "falls as ρ grows: `l1arm margin step --rho-range`); the ρ ratchet below, and the drag task's reading."]


def above_linear(res: dict, omegas, gammas, horizons) -> list[str]:
    """The cases whose shortest search lands far above the horizon-free margin (> 1.3 ×): the search's level."""
    far = []
    for name, key in (("step", "linear"), ("sinusoid", "floquet")):
        found = searched(res, name)
        for label, _ in cases(omegas, gammas):
            done = [h for h in horizons if (label, h) in found]
            r = res.get(key, {}).get(label, {})
            r = r.get("1ms", {}) if key == "linear" else r
            v = found[(label, done[0])] if done else None
            if v is None or not r or "error" in r or not 0 < r["margin"] < math.inf or v >= SEARCH_HIGH_S - 1e-9:
                continue
            if v > 1.3 * r["margin"]:
                far.append(f"{name} {label}: {ms(v)} over {done[0]:g} s against {ms(r['margin'])}")
    if not far:
        return []
    return ["", "**Where the search stays far above the horizon-free margin** (" + "; ".join(far) + "): runs past the "
            "margin at the undelayed run's ρ ratchet ρ up in their transient, and at large Γ the margin is not "
            "monotone in ρ, so a run can settle at a ρ where it is stable and stay bounded over the horizon (README, "
            "Margins: a 110 ms sinusoid run at Γ = 1e6 settles at ρ = 7.0, where the Floquet margin is 116 ms). The "
            "search's level there is set by where the ratchet stops; it is boundedness over a horizon, not the "
            "stability of the undelayed loop."]


def dt_table(rows: list[dict]) -> list[str]:
    """The margin-vs-dt study: the sampled linear margin per dt beside the continuous one, over Γ, L1 and MRAC."""
    dts = sorted({r["sim.dt"] for r in rows}, reverse=True)
    lines = ["| law, Γ | " + " | ".join(f"dt = {d * 1e3:g} ms [ms]" for d in dts) + " | continuous [ms] |",
             "|" + "---|" * (2 + len(dts))]
    for kind in ("l1", "mrac"):
        for g in sorted({r["controller.gamma"] for r in rows}):
            mine = {r["sim.dt"]: r for r in rows if r["controller.type"] == kind and r["controller.gamma"] == g}
            if not mine:
                continue
            cells = [ms(mine[d].get("linear_margin")) if d in mine else "" for d in dts]
            cont = [r.get("continuous_margin") for r in mine.values() if r.get("continuous_margin") is not None]
            lines.append(f"| {kind}, Γ = {g:.0e} | " + " | ".join(cells) + f" | {ms(cont[-1]) if cont else '—'} |")
    return lines


def paper_gap_reading(rows: list) -> list[str]:
    """The reference system's max RMS error against the shoulder's inverse-dynamics torque along the
    reference, over models that differ in the payload; the paper's 0.0589 read through the fitted rad per N m."""
    rows = {m: (err, rms, peak) for m, err, rms, peak in rows}
    ratios = {m: err / rms for m, (err, rms, _) in rows.items()}
    k = float(np.mean(list(ratios.values())))
    peak_ratio = float(np.mean([peak / rms for _, rms, peak in rows.values()]))
    need = PAPER.sinusoid_rms_rad / k
    table = [f"| {m:g} | {err:.4f} | {rms:.2f} | {peak:.2f} | {ratios[m]:.4f} |" for m, (err, rms, peak) in rows.items()]
    own = rows.get(1.25, (math.nan, math.nan, math.nan))[1]
    spread = (max(ratios.values()) - min(ratios.values())) / k
    holds = spread < 0.2
    return ["", "### The paper gap through the reference system", "",
            "| payload [kg] | reference system max RMS [rad] | shoulder ID torque RMS [N m] | peak [N m] | "
            "rad per N m (RMS) |", "|---|---|---|---|---|", *table, "",
            f"The reference system's error (the Γ → ∞ floor of L1 with these A_m, Λ, C(s); dt = 1 ms) against the "
            f"shoulder's inverse-dynamics torque along the reference: {min(ratios.values()):.4f}–"
            f"{max(ratios.values()):.4f} rad per N m of RMS torque over these models (spread {spread:.0%} of the mean)"
            + (f": it scales with that torque. Read through it, the paper's {PAPER.sinusoid_rms_rad:g} rad implies an "
               f"arm needing about {need:.1f} N m RMS at the shoulder ({need * peak_ratio:.1f} N m peak), against "
               f"{own:.1f} N m RMS for this one (the paper's payload, 1.25 kg): by this reading the paper's arm needed "
               "less shoulder torque on this reference than the model built from its Section 3.8 numbers."
               if holds else ": it does not scale with that torque alone, so the paper's 0.0589 cannot be read as a "
               "torque through it.")]


def figure_panels(res: dict, omegas, gammas, horizons) -> dict:
    """The margin-vs-Γ figure's series: per reference and ωc, margins [s] over ``gammas``."""
    def value(r, key):
        return None if "error" in r or r.get(key) is None else r[key]

    panels = {"static hold (step target)": {}, "sinusoid": {}}
    step, sinus = searched(res, "step"), searched(res, "sinusoid")
    for w in omegas:
        labels = [case_label(w, g) for g in gammas]
        ref = case_label(w)
        lin = res.get("linear", {})
        s = {"linear, 1 ms": [value(lin[lb]["1ms"], "margin") for lb in labels],
             "linear, 0.25 ms": [value(lin[lb]["fine"], "margin") for lb in labels],
             "continuous": [value(lin[lb]["1ms"], "continuous_margin") for lb in labels]} if lin else {}
        s.update({f"search {h:g} s": [step.get((lb, h)) for lb in labels] for h in horizons if step})
        s["reference system"] = value(lin[ref]["1ms"], "margin") if lin else None
        panels["static hold (step target)"][w] = s
        if "floquet" in res:
            f = {"Floquet, 1 ms": [value(res["floquet"][lb], "margin") for lb in labels]}
            f.update({f"search {h:g} s": [sinus.get((lb, h)) for lb in labels] for h in horizons if sinus})
            f["reference system"] = value(res["floquet"][ref], "margin")
            panels["sinusoid"][w] = f
    return {k: v for k, v in panels.items() if v}


def ratchet_text(r: dict, figure: str) -> list[str]:
    rho = r["rho"]
    return ["", f"![ρ ratchet]({figure})", "",
            f"**The ρ ratchet.** The sinusoid (dt = 1 ms) with {r['delay'] * 1e3:.0f} ms of delay on from t = 0 starts "
            f"with ρ = {rho[0]:.3g} and ends at {rho[-1]:.3g} ({r['end']}). Past the margin the oscillation grows until "
            "‖r‖∞ passes ρ; the running max then rises, which raises the adaptation's effective gain Γp(ρ² + 1) and "
            "lowers the margin (the margin falls with ρ: `l1arm margin sinusoid --rho-range`), so the divergence "
            "is explosive — and a short horizon ends before it, overstating the margin. Near-critical runs ratchet "
            "ρ during their first tens of seconds, so a long search lands *below* the Floquet margin at the "
            "undelayed orbit's ρ: the margin is one at a given ρ, valid while ρ does not grow."]


def drag_text(r: dict) -> list[str]:
    rows = "; ".join(f"{d * 1e3:.0f} ms: ρ = {rho:.4g}, margin {ms(m)} ms" for d, rho, m in r["rows"])
    return ["", "**The drag task: a search below the linear margin.** The dashboard's drag task (dt = 1 ms) holds "
            f"its home pose first; linearized there at the undelayed run's ρ = {r['rho']:.4g} its margin is "
            f"{ms(r['margin'])} ms, while its 20 s simulated search says 154 ms (README, Margins). With the delay on "
            f"from rest the run's first second lifts ρ, and the linear margin at the ρ each run reaches falls to "
            f"just below the search's answer ({rows}): the ρ ratchet again, not the hold or the switching (the same "
            "search with the wrist never attached and no switching gives the same 154 / 155 ms bracket)."]


def margin_section(out_dir: Path, res: dict, omegas=OMEGAS, gammas=GAMMAS, horizons=HORIZONS) -> str:
    """The section's markdown from the jobs' results (``collect``); its figures written into ``out_dir``."""
    out = ["## Delay margin: simulated search against linearization", "",
           "The simulated search (`l1arm critical-delay`) runs each delay from rest for a finite horizon; the "
           "horizon-free margin (`l1arm margin`) linearizes the sampled loop (plant sub-steps, sampled controller, "
           "u ramp, delay line) at a static hold, or takes the Floquet multipliers of its monodromy along the "
           "sinusoid's orbit, with ρ (the running max of ‖r‖∞) held. Every number states its dt. ρ is each "
           "undelayed run's own (its transient sets it, and that differs with dt at small Γ).", "",
           "The search: delays on a 1 ms grid up to 500 ms, a run bounded when it ends without leaving the "
           "divergence bound; ≥ 500 means bounded at every delay tried.", "",
           ]
    if "linear" in res:
        out += ["### Static hold (step target, α = 1)", "", *static_table(res, omegas, gammas, horizons)]
        out += below_linear(res, omegas, gammas, horizons)
    if "floquet" in res:
        out += ["", "### Sinusoid (dt = 1 ms; Floquet at the undelayed orbit's ρ)", ""]
        out += sinusoid_table(res, omegas, gammas, horizons)
    out += above_linear(res, omegas, gammas, horizons)
    fig = margin_vs_gamma_figure(figure_panels(res, omegas, gammas, horizons), gammas, out_dir / "margin_vs_gamma.png")
    out += ["", f"![margins over Γ]({fig.name})", "",
            "Lines: the horizon-free margins (solid: the sampled loop at 1 ms; dash-dot: at 0.25 ms; dashed: the "
            "continuous limit); markers: the simulated search at each horizon; dotted: the reference system."]
    if "dt_study" in res:
        out += ["", "### The sampling's share (`l1arm sweep margin-vs-dt`: the step hold's linear margin)", ""]
        out += dt_table(res["dt_study"])
    if "ratchet" in res:
        r = res["ratchet"]
        out += ratchet_text(r, ratchet_figure(r["t"], r["rho"], r["delay"], r["end"], out_dir / "margin_rho_ratchet.png").name)
    if "drag" in res:
        out += drag_text(res["drag"])
    missing = sorted({h for name in ("step", "sinusoid") for label, _ in cases(omegas, gammas) for h in horizons
                      if (label, h) not in searched(res, name)})
    if missing:
        out += ["", f"Searches marked *not run* ({', '.join(f'{h:g} s' for h in missing)}) had not finished when this "
                "section was written (the machine was shared and loaded); `python -m app.commands.reproduce_margins "
                f"OUT` goes on from OUT/{DATA} where it stopped."]
    if "paper_gap" in res:
        out += paper_gap_reading(res["paper_gap"])
    return "\n".join(out) + "\n"


def collect(out_dir: Path, omegas=OMEGAS, gammas=GAMMAS, horizons=HORIZONS, search: bool = True,
            sinusoid: bool = True, ratchet_delay_s: float = 0.212, payloads=PAYLOADS, dt_study: bool = True,
            workers: int = WORKERS, progress=lambda m: None, only: tuple = ()) -> dict:
    """Every job of the section run (``reproduce_margins_runs``); the merged results, kept in
    OUT/margins_data.json after each job (the text can be rendered again without the runs, and a run
    stopped part-way goes on from the jobs it finished)."""
    jobs = section_jobs(out_dir, omegas, gammas, horizons, search, sinusoid, ratchet_delay_s, payloads, dt_study)
    jobs = [j for j in jobs if not only or j[0].__name__.removesuffix("_job") in only]
    data = out_dir / DATA
    res = json.loads(data.read_text(encoding="utf-8")) if data.is_file() else {}
    return run_jobs(jobs, workers, progress, res, lambda r: write_text_atomic(data, json.dumps(r)))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m app.commands.reproduce_margins", description=__doc__.splitlines()[0])
    p.add_argument("out", type=Path)
    p.add_argument("--quick", action="store_true", help="ωc = 12, Γ = 1e5 and the reference system; horizons 10, 30 s")
    p.add_argument("--workers", type=int, default=WORKERS)
    p.add_argument("--render", action="store_true", help=f"render OUT/{DATA} again (no runs)")
    p.add_argument("--only", default="", help="run only these jobs (comma-separated: linear, floquet, search, "
                                              "ratchet, paper_gap, dt_study); the others' results kept")
    args = p.parse_args(argv)
    check_out_dir(args.out)
    kw = dict(omegas=(12.0,), gammas=(1e5,), horizons=(10.0, 30.0)) if args.quick else {}
    t0 = time.perf_counter()
    log = lambda m: print(f"{time.strftime('%H:%M:%S')} {m}", file=sys.stderr, flush=True)  # noqa: E731
    if args.render:
        res = json.loads((args.out / DATA).read_text(encoding="utf-8"))
    else:
        res = collect(args.out, **kw, workers=args.workers, progress=log, only=tuple(filter(None, args.only.split(","))),
                      **(dict(payloads=(1.25,), dt_study=False) if args.quick else {}))
    write_text_atomic(args.out / "margins.md", margin_section(args.out, res, **kw))
    log(f"wrote {args.out / 'margins.md'} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
