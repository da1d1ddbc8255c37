"""The report section "Delay margin: simulated search against linearization" (issue 19 item 5).

For a static hold (the step's target, α = 1) and the paper's sinusoid, over ωc and Γ and for the
reference system: the horizon-free margin (linear at the hold, Floquet along the orbit at its own ρ;
sampled at the dt stated, and the continuous limit where there is one) beside the simulated critical
delay at several horizons; the ρ ratchet (why short horizons overstate and long ones land below the
Floquet margin) with a figure; the sampling's share from the ``margin-vs-dt`` study's rows.

``margin_section(out_dir, ...)`` returns the markdown and writes its figure into ``out_dir``.
``python -m app.commands.reproduce_margins OUT [--quick]`` writes OUT/margins.md alone (the whole
report's regeneration is long: see the module's README note).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path


import numpy as np

from app.analysis.critical_search import bracket_search, with_delay
from app.analysis.delay_search_args import DelaySearchArgs
from app.analysis.linear_margin.margin import compute_margin
from app.config import load_scenario
from app.errors import AppError
from app.sim.simulation import Simulation

from app.outputs.atomic import check_out_dir, write_text_atomic

HORIZONS = (30.0, 60.0, 120.0)
OMEGAS = (8.0, 12.0, 20.0)
GAMMAS = (1e3, 1e4, 1e5, 1e6, 1e7)


def _ms(x) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else ("∞" if math.isinf(x) else f"{x * 1e3:.1f}")


def _cases(omegas, gammas):
    for w in omegas:
        for g in gammas:
            yield f"l1, ωc = {w:g}, Γ = {g:.0e}", [f"controller.omega_c={w}", f"controller.gamma={g}"]
        yield f"reference system, ωc = {w:g}", [f"controller.omega_c={w}", "controller.type=reference-system"]


def _margin(name, sets, method):
    try:
        return compute_margin(load_scenario(name, sets), method)
    except AppError as exc:
        return str(exc).splitlines()[0]


def static_table(omegas, gammas, horizons, search: bool) -> list[str]:
    names = ["case", "ρ, 1 ms / 0.25 ms", "linear, 1 ms [ms]", "linear, 0.25 ms [ms]", "continuous, 1 ms run's ρ [ms]"]
    head = "| " + " | ".join(names + [f"search {h:g} s [ms]" for h in horizons]) + " |"
    lines = [head, "|" + "---|" * (5 + len(horizons))]
    for label, sets in _cases(omegas, gammas):
        coarse = _margin("step", ["sim.dt=0.001", "duration=4", *sets], "linear")
        fine = _margin("step", ["duration=4", *sets], "linear")
        if isinstance(coarse, str):
            lines.append(f"| {label} | | {coarse} | | | " + " | ".join("" for _ in horizons) + " |")
            continue
        rho_fine = "" if isinstance(fine, str) else f" / {fine.rho:.3g}"
        cells = [f"{coarse.rho:.3g}{rho_fine}", _ms(coarse.margin), _ms(fine.margin) if not isinstance(fine, str) else fine,
                 _ms(coarse.continuous_margin)]
        sc = load_scenario("step", ["sim.dt=0.001", *sets])
        for h in horizons:
            cells.append(_ms(bracket_search(sc, DelaySearchArgs(h, 0.001, 0.5)).found.bounded_max) if search else "not run")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def sinusoid_table(omegas, gammas, horizons, search: bool) -> list[str]:
    head = "| case | ρ (orbit) | Floquet, 1 ms [ms] | " + " | ".join(f"search {h:g} s [ms]" for h in horizons) + " |"
    lines = [head, "|" + "---|" * (3 + len(horizons))]
    for label, sets in _cases(omegas, gammas):
        r = _margin("sinusoid", sets, "floquet")
        if isinstance(r, str):
            lines.append(f"| {label} | | {r} | " + " | ".join("" for _ in horizons) + " |")
            continue
        cells = [f"{r.rho:.3g}", _ms(r.margin)]
        sc = load_scenario("sinusoid", sets)
        for h in horizons:
            cells.append(_ms(bracket_search(sc, DelaySearchArgs(h, 0.001, 0.5)).found.bounded_max) if search else "not run")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def ratchet_figure(out_dir: Path, delay_s: float, duration: float = 60.0) -> tuple[Path, float, float, str]:
    """ρ(t) of the sinusoid run at ``delay_s`` (from rest, delay on from the start): the running max ratchets."""
    from .figures import _save, plt

    sim = Simulation(with_delay(load_scenario("sinusoid"), delay_s, duration))
    t, rho = [], []
    while sim.t < duration - 1e-9 and sim.step() is not None:
        if sim.k % 50 == 0:
            t.append(sim.t)
            rho.append(float(sim.engine.controller.rho[0]))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, rho)
    ax.set_xlabel("t [s]"), ax.set_ylabel("ρ = running max ‖r‖∞ [rad/s]")
    ax.set_title(f"sinusoid, delay {delay_s * 1e3:.0f} ms from the start: ρ ratchets "
                 f"({'diverged' if sim.status != 'ok' else 'bounded'} by {sim.t:.0f} s)", fontsize=9)
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    path = out_dir / "margin_rho_ratchet.png"
    _save(fig, path)
    end = f"diverged at {sim.t:.1f} s" if sim.status != "ok" else f"bounded to {duration:g} s"
    return path, rho[0] if rho else math.nan, rho[-1] if rho else math.nan, end


PAYLOADS = (0.25, 1.25, 2.5)  # [kg] three models of the paper arm


def paper_gap_reading(payloads=PAYLOADS) -> list[str]:
    """The reference system's max RMS error on the sinusoid against the shoulder's inverse-dynamics torque
    along the reference (RMS and peak), over models that differ in the payload; the paper's 0.0589 read
    through the fitted rad per N m."""
    from app.analysis.summary import summarize
    from app.sim import run_scenario
    from app.sim.build import load_scenario_robot
    from robots import RigidBodyDynamics

    from .paper_numbers import PAPER

    rows, ratios, peaks, torques = [], [], [], {}
    for m in payloads:
        sc = load_scenario("sinusoid", ["controller.type=reference-system", f"robot.payload={m}"])
        res = run_scenario(sc)
        err = summarize(res)["max_rms_error"]
        dt = sc.sim.dt
        v = np.gradient(res.qd, dt, axis=0)
        tau = RigidBodyDynamics(load_scenario_robot(sc, {})).inverse_dynamics(res.qd, v, np.gradient(v, dt, axis=0))
        rms, peak = float(np.sqrt(np.mean(tau[:, 0] ** 2))), float(np.max(np.abs(tau[:, 0])))
        ratios.append(err / rms)
        torques[m] = rms
        peaks.append(peak / rms)
        rows.append(f"| {m:g} | {err:.4f} | {rms:.2f} | {peak:.2f} | {err / rms:.4f} |")
    k = float(np.mean(ratios))
    need = PAPER.sinusoid_rms_rad / k
    return ["", "### The paper gap through the reference system", "",
            "| payload [kg] | reference system max RMS [rad] | shoulder ID torque RMS [N m] | peak [N m] | "
            "rad per N m (RMS) |", "|---|---|---|---|---|", *rows, "",
            f"The reference system's error (the Γ → ∞ floor of L1 with these A_m, Λ, C(s)) scales with the shoulder's "
            f"inverse-dynamics torque along the reference: {min(ratios):.4f}–{max(ratios):.4f} rad per N m of RMS "
            f"torque over these models. Read through it, the paper's {PAPER.sinusoid_rms_rad:g} rad implies an arm "
            f"needing about {need:.1f} N m RMS at the shoulder ({need * float(np.mean(peaks)):.1f} N m peak), against "
            f"{torques.get(1.25, math.nan):.1f} N m RMS for this one (the paper's payload, 1.25 kg): by this reading "
            "the paper's arm needed less shoulder torque on this reference than the model built from its Section "
            "3.8 numbers."]


def margin_section(out_dir: Path, omegas=OMEGAS, gammas=GAMMAS, horizons=HORIZONS, search: bool = True,
                   sinusoid: bool = True, ratchet_delay_s: float = 0.212) -> str:
    out = ["## Delay margin: simulated search against linearization", "",
           "The simulated search (`l1arm critical-delay`) runs each delay from rest for a finite horizon; the "
           "horizon-free margin (`l1arm margin`) linearizes the sampled loop (plant sub-steps, sampled controller, "
           "u ramp, delay line) at a static hold, or takes the Floquet multipliers of its monodromy along the "
           "sinusoid's orbit, with ρ (the running max of ‖r‖∞) held. Every number states its dt. ρ is each "
           "undelayed run's own (its transient sets it, and that differs with dt at small Γ).", "",
           "### Static hold (step target, α = 1; search at dt = 1 ms, resolution 1 ms)", ""]
    out += static_table(omegas, gammas, horizons, search)
    if sinusoid:
        out += ["", "### Sinusoid (dt = 1 ms; Floquet at the undelayed orbit's ρ)", ""]
        out += sinusoid_table(omegas, gammas, horizons, search)
    path, rho0, rho1, end = ratchet_figure(out_dir, ratchet_delay_s)
    out += ["", f"![ρ ratchet]({path.name})", "",
            f"**The ρ ratchet.** A run with the delay on from t = 0 starts with ρ = {rho0:.3g} and ends at "
            f"{rho1:.3g} ({ratchet_delay_s * 1e3:.0f} ms: {end}). Past the margin the oscillation grows until ‖r‖∞ "
            "passes ρ; the running max then rises, which raises the adaptation's effective gain Γp(ρ² + 1) and "
            "lowers the margin (the margin falls with ρ: `l1arm margin sinusoid --rho-range`), so the divergence "
            "is explosive — and a short horizon ends before it, overstating the margin. Near-critical runs ratchet "
            "ρ during their first tens of seconds, so a long search lands *below* the Floquet margin at the "
            "undelayed orbit's ρ: the margin is one at a given ρ, valid while ρ does not grow."]
    out += paper_gap_reading()
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m app.commands.reproduce_margins", description=__doc__.splitlines()[0])
    p.add_argument("out", type=Path)
    p.add_argument("--quick", action="store_true", help="ωc = 12, Γ = 1e5 and the reference system; horizons 10, 30 s")
    args = p.parse_args(argv)
    check_out_dir(args.out)
    kw = dict(omegas=(12.0,), gammas=(1e5,), horizons=(10.0, 30.0)) if args.quick else {}
    write_text_atomic(args.out / "margins.md", margin_section(args.out, **kw))
    print(args.out / "margins.md")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
