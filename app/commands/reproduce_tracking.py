"""The Section 4 rows of the reproduction report: steps, sinusoid, delay, critical delay, base motion, noise."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from app.analysis.experiments import DelaySearchArgs, find_critical_delay, run_named
from app.analysis.metrics import rms
from app.analysis.summary import summarize
from app.config import load_scenario
from app.sim import RunResult

from app.outputs.figures import plot_steps, plot_tracking
from app.outputs.paper_numbers import PAPER
from app.outputs.report_table import CRITICAL_DELAY_HORIZONS_S, Row, fmt, ms



def u_ripple(result: RunResult, window: float = 0.5, after: float = 2.0) -> float:
    """Largest per-joint RMS of u minus its moving average over ``window`` s (after ``after`` s): oscillation in u."""
    dt = result.scenario.sim.dt
    w = max(1, int(round(window / dt)))
    m = result.t >= after
    out = 0.0
    for j in range(result.u.shape[1]):
        u = result.u[:, j]
        avg = np.convolve(u, np.ones(w) / w, mode="same")
        out = max(out, float(rms((u - avg)[m][w:-w])) if m.sum() > 2 * w else 0.0)
    return out


def _rms_text(s: dict) -> str:
    return ", ".join(f"{x:.4f}" for x in s["rms_error"])


def step_rows(out_dir: Path, rows: list[Row], figures: list[str], ctx: dict) -> None:
    steps = {a: run_named("step", [f"reference.alpha={a}"]) for a in (0.5, 1.0, 1.5, 2.0)}
    summaries = {a: summarize(r) for a, r in steps.items()}
    settle = {a: s["max_settling_time"] for a, s in summaries.items()}
    over_joint = {a: s["overshoot"] for a, s in summaries.items()}
    worst = max(settle.values())
    rows.append(Row("steps α ∈ {0.5, 1, 1.5, 2}", "max 2 % settling time [s]", f"{worst:.3f}",
                    f"{PAPER.step_settling_time_s:g}",
                    "per α: " + ", ".join(f"{a:g}: {s:.3f}" for a, s in settle.items())))
    rows.append(Row("steps α ∈ {0.5, 1, 1.5, 2}", "max overshoot [fraction of α]",
                    f"{max(max(o) for o in over_joint.values()):.4f}", "0 (none)",
                    "per α (q1, q2, q3): " + "; ".join(f"{a:g}: " + ", ".join(f"{x:.3f}" for x in o)
                                                       for a, o in over_joint.items())))
    figures.append(plot_steps(steps, out_dir / "fig3_steps.png").name)
    ctx["worst_settle"] = worst
    ctx["over_text"] = ", ".join(f"α = {a:g} on q{j + 1} ({x * 100:.1f} %)" for a, o in over_joint.items()
                                 for j, x in enumerate(o) if x > 1e-3)


def sinusoid_rows(out_dir: Path, rows: list[Row], figures: list[str], ctx: dict) -> None:
    sin = run_named("sinusoid")
    s_sin = summarize(sin)
    ref = summarize(run_named("sinusoid", ["controller.type=reference-system"]))
    pd = summarize(run_named("sinusoid", ["controller.type=pd"]))
    by_gamma = {1e5: s_sin, 1e6: summarize(run_named("sinusoid", ["controller.gamma=1e6"])),
                1e7: summarize(run_named("sinusoid", ["controller.gamma=1e7"]))}
    excess = {g: s["max_rms_error"] - ref["max_rms_error"] for g, s in by_gamma.items()}
    ratios = [excess[a] / excess[b] for a, b in ((1e5, 1e6), (1e6, 1e7))]
    ratio_text = " and ".join(f"×{x:.2f}" for x in ratios)
    rows.append(Row("sinusoid", "max RMS error [rad]", fmt(s_sin["max_rms_error"]), f"{PAPER.sinusoid_rms_rad:g}",
                    f"per joint (q1, q2, q3): {_rms_text(s_sin)}"))
    rows.append(Row("sinusoid, reference system (Γ → ∞)", "max RMS error [rad]", fmt(ref["max_rms_error"]), "—",
                    f"per joint: {_rms_text(ref)}; the bound any Γ can reach with this A_m, Λ, C(s)"))
    rows.append(Row("sinusoid, Γ = 1e6 / 1e7", "max RMS error [rad]",
                    f"{by_gamma[1e6]['max_rms_error']:.4f} / {by_gamma[1e7]['max_rms_error']:.4f}", "—",
                    f"the excess over the reference system shrinks {ratio_text} per decade of Γ (√10 = 3.16)"))
    rows.append(Row("sinusoid, pd (u = 0)", "max RMS error [rad]", fmt(pd["max_rms_error"]), "—",
                    f"per joint: {_rms_text(pd)}; what the adaptive part buys"))
    figures.append(plot_tracking(sin, out_dir / "fig4_sinusoid.png", "Fig. 4 — sinusoid, L1, paper arm").name)
    ctx.update(sin=s_sin, ref=ref, g7=by_gamma[1e7], gamma_ratios=ratios, sin_result=sin,
               gap_sin=s_sin["max_rms_error"] / PAPER.sinusoid_rms_rad)


def delay_rows(out_dir: Path, rows: list[Row], figures: list[str], ctx: dict) -> None:
    d150 = run_named("sinusoid", ["delay.seconds=0.15"])
    d180 = run_named("delay")
    d180p = run_named("delay", ["delay.in_predictor=true"])
    rip0, rip150, rip180, rip180p = (u_ripple(r) for r in (ctx["sin_result"], d150, d180, d180p))
    rows.append(Row("delay 150 ms (adaptive part)", "max RMS error [rad]", fmt(summarize(d150)["max_rms_error"]),
                    f"≈ {PAPER.sinusoid_rms_rad:g} (almost no effect)",
                    f"u ripple {rip150:.4f} N m vs {rip0:.4f} without delay"))
    rows.append(Row("delay 180 ms (adaptive part)", "max RMS error [rad]", fmt(summarize(d180)["max_rms_error"]),
                    f"{PAPER.delay_180ms_rms_rad:g}, u oscillates", f"u ripple {rip180:.4f} N m"))
    rows.append(Row("delay 180 ms, delayed u in the predictor", "max RMS error [rad]",
                    fmt(summarize(d180p)["max_rms_error"]), "oscillations largely removed",
                    f"u ripple {rip180p:.4f} N m"))
    figures.append(plot_tracking(d180, out_dir / "fig5_delay_180ms.png",
                                 "Fig. 5 — sinusoid with 180 ms delay on the adaptive part u").name)
    ctx.update(rip=(rip0, rip150, rip180, rip180p), rms180p=summarize(d180p)["max_rms_error"])


def critical_delay_rows(rows: list[Row], ctx: dict, progress: Callable[[str], None]) -> None:
    """The critical delay at each horizon of ``CRITICAL_DELAY_HORIZONS_S``; the last one is reported."""
    cases = {12: (load_scenario("sinusoid"), 0.4, PAPER.critical_delay_omega12_ms),
             8: (load_scenario("sinusoid", ["controller.omega_c=8"]), 0.5, PAPER.critical_delay_omega8_ms)}
    settled = {}
    for omega, (sc, high, paper_ms) in cases.items():
        by_horizon = {}
        for h in CRITICAL_DELAY_HORIZONS_S:
            progress(f"critical delay, ωc = {omega}, {h:g} s horizon (batched bracket search)")
            by_horizon[h] = find_critical_delay(sc, DelaySearchArgs(h, 0.001, high))
        last = by_horizon[CRITICAL_DELAY_HORIZONS_S[-1]]
        settled[omega] = last
        trend = ", ".join(f"{h:g} s: {ms(c.bounded_max)}" for h, c in by_horizon.items())
        rows.append(Row(f"critical delay, ωc = {omega}", "bounded ≤ / unbounded ≥ [ms]",
                        f"{ms(last.bounded_max)} / {ms(last.unbounded_min)}", f"unbounded at {paper_ms:g}",
                        f"sinusoid over {CRITICAL_DELAY_HORIZONS_S[-1]:g} s; bounded ≤ by horizon: {trend}"))
    crit_total = find_critical_delay(load_scenario("sinusoid", ["delay.applies_to=total"]),
                                     DelaySearchArgs(None, 0.001, 0.05))
    rows.append(Row("critical delay, delay on the total u_T", "bounded ≤ / unbounded ≥ [ms]",
                    f"{ms(crit_total.bounded_max)} / {ms(crit_total.unbounded_min)}", "—",
                    "the A_m r part through the delay on the nearly inertia-free yaw joint"))
    ctx.update(crit12=settled[12], crit8=settled[8])


def disturbance_rows(out_dir: Path, rows: list[Row], figures: list[str], ctx: dict) -> None:
    bm = run_named("base-motion")
    vn = run_named("velocity-noise")
    s_bm, s_vn = summarize(bm), summarize(vn)
    rms_bm, rms_vn = s_bm["max_rms_error"], s_vn["max_rms_error"]
    rows.append(Row("base motion (eq. 30)", "max RMS error [rad]", fmt(rms_bm), f"{PAPER.base_motion_rms_rad:g}"))
    rows.append(Row("velocity noise ±0.1 rad/s, 0.01 s hold", "max RMS error [rad]", fmt(rms_vn),
                    f"{PAPER.velocity_noise_rms_rad:g}"))
    figures.append(plot_tracking(bm, out_dir / "fig6_base_motion.png", "Fig. 6 — sinusoid with base motion").name)
    figures.append(plot_tracking(vn, out_dir / "fig7_velocity_noise.png", "Fig. 7 — sinusoid with velocity noise").name)
    ctx.update(rms_bm=rms_bm, rms_vn=rms_vn, rms_joints={"base motion": s_bm["rms_error"],
                                                        "velocity noise": s_vn["rms_error"]})
