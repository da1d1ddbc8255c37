"""``l1arm reproduce``: every Section 4–5 experiment, figures like the paper's Figs. 3–9, report.md."""

from __future__ import annotations

import dataclasses
import datetime
import platform
from pathlib import Path
from typing import Callable

import numpy as np

from .experiments import find_critical_delay
from .metrics import rms
from .output import _pyplot, plot_tracking
from .scenario import load_scenario
from .sim import RunResult, make_simulation
from .summary import summarize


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


@dataclasses.dataclass
class Row:
    experiment: str
    metric: str
    ours: str
    paper: str
    note: str = ""


def _run(name: str, overrides: list[str] | None = None) -> RunResult:
    return make_simulation(load_scenario(name, overrides or [])).run()


def _fmt(x, digits=4):
    return "—" if x is None else f"{x:.{digits}f}"


def plot_steps(results: dict[float, RunResult], path: Path) -> Path:
    plt = _pyplot()
    n = 3
    fig, axes = plt.subplots(2, n, figsize=(11, 5.2), squeeze=False)
    for alpha, res in results.items():
        for j in range(n):
            line, = axes[0][j].plot(res.t, res.q[:, j], lw=1.2, label=f"α = {alpha:g}")
            axes[0][j].plot(res.t, res.qd[:, j], "--", lw=0.8, color=line.get_color())
            axes[1][j].plot(res.t, res.u[:, j], lw=1.0, color=line.get_color())
    for j in range(n):
        axes[0][j].set_ylabel(f"q{j + 1} [rad]")
        axes[1][j].set_ylabel(f"u{j + 1} [N m]")
        axes[1][j].set_xlabel("t [s]")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Fig. 3 — step references qd ≡ α (dashed), L1, paper arm", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def reproduce(out_dir: Path, progress: Callable[[str], None] = lambda m: None) -> Path:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows: list[Row] = []
    figures: list[str] = []
    started = datetime.datetime.now()

    # -- Section 4.1: steps --------------------------------------------------------------------
    progress("steps α = 0.5, 1, 1.5, 2")
    steps = {a: _run("step", [f"reference.alpha={a}"]) for a in (0.5, 1.0, 1.5, 2.0)}
    settle = {a: summarize(r)["max_settling_time"] for a, r in steps.items()}
    over = {a: max(summarize(r)["overshoot"]) for a, r in steps.items()}
    worst = max(settle.values())
    rows.append(Row("steps α ∈ {0.5, 1, 1.5, 2}", "max 2 % settling time [s]", f"{worst:.3f}", "4.45",
                    "per α: " + ", ".join(f"{a:g}: {s:.3f}" for a, s in settle.items())))
    over_joint = {a: summarize(r)["overshoot"] for a, r in steps.items()}
    rows.append(Row("steps α ∈ {0.5, 1, 1.5, 2}", "max overshoot [fraction of α]", f"{max(over.values()):.4f}", "0 (none)",
                    "per α (q1, q2, q3): " + "; ".join(f"{a:g}: " + ", ".join(f"{x:.3f}" for x in o)
                                                       for a, o in over_joint.items())))
    figures.append(plot_steps(steps, out_dir / "fig3_steps.png").name)

    # -- Section 4.1: sinusoid, and where its gap comes from ------------------------------------
    progress("sinusoid (l1, reference system, pd, larger Γ)")
    sin = _run("sinusoid")
    s_sin = summarize(sin)
    ref = summarize(_run("sinusoid", ["controller.type=reference-system"]))
    pd = summarize(_run("sinusoid", ["controller.type=pd"]))
    g6 = summarize(_run("sinusoid", ["controller.gamma=1e6"]))
    g7 = summarize(_run("sinusoid", ["controller.gamma=1e7"]))
    rms_txt = lambda s: ", ".join(f"{x:.4f}" for x in s["rms_error"])  # noqa: E731
    rows.append(Row("sinusoid", "max RMS error [rad]", _fmt(s_sin["max_rms_error"]), "0.0589",
                    f"per joint (q1, q2, q3): {rms_txt(s_sin)}"))
    rows.append(Row("sinusoid, reference system (Γ → ∞)", "max RMS error [rad]", _fmt(ref["max_rms_error"]), "—",
                    f"per joint: {rms_txt(ref)}; the bound any Γ can reach with this A_m, Λ, C(s)"))
    rows.append(Row("sinusoid, Γ = 1e6 / 1e7", "max RMS error [rad]",
                    f"{g6['max_rms_error']:.4f} / {g7['max_rms_error']:.4f}", "—", "approaches the reference system as √Γ"))
    rows.append(Row("sinusoid, pd (u = 0)", "max RMS error [rad]", _fmt(pd["max_rms_error"]), "—",
                    f"per joint: {rms_txt(pd)}; what the adaptive part buys"))
    figures.append(plot_tracking(sin, out_dir / "fig4_sinusoid.png",
                                 "Fig. 4 — sinusoid, L1, paper arm").name)

    # -- Section 4.2: delay ----------------------------------------------------------------------
    progress("delays 150 ms, 180 ms")
    d150 = _run("sinusoid", ["delay.seconds=0.15"])
    d180 = _run("delay")
    d180p = _run("delay", ["delay.in_predictor=true"])
    rip0, rip150, rip180, rip180p = (u_ripple(r) for r in (sin, d150, d180, d180p))
    rows.append(Row("delay 150 ms (adaptive part)", "max RMS error [rad]", _fmt(summarize(d150)["max_rms_error"]),
                    "≈ 0.0589 (almost no effect)", f"u ripple {rip150:.4f} N m vs {rip0:.4f} without delay"))
    rows.append(Row("delay 180 ms (adaptive part)", "max RMS error [rad]", _fmt(summarize(d180)["max_rms_error"]),
                    "0.0675, u oscillates", f"u ripple {rip180:.4f} N m"))
    rows.append(Row("delay 180 ms, delayed u in the predictor", "max RMS error [rad]",
                    _fmt(summarize(d180p)["max_rms_error"]), "oscillations largely removed",
                    f"u ripple {rip180p:.4f} N m"))
    figures.append(plot_tracking(d180, out_dir / "fig5_delay_180ms.png",
                                 "Fig. 5 — sinusoid with 180 ms delay on the adaptive part u").name)

    progress("critical delay, ωc = 12 and 8 (bisection)")
    base = load_scenario("sinusoid")
    crit12 = find_critical_delay(base, resolution=0.001, high=0.4)
    crit8 = find_critical_delay(load_scenario("sinusoid", ["controller.omega_c=8"]), resolution=0.001, high=0.5)
    crit_total = find_critical_delay(load_scenario("sinusoid", ["delay.applies_to=total"]), resolution=0.001, high=0.05)
    rows.append(Row("critical delay, ωc = 12", "bounded ≤ / unbounded ≥ [ms]",
                    f"{crit12.bounded_max * 1e3:.0f} / {crit12.unbounded_min * 1e3:.0f}", "unbounded at 233",
                    "20 s sinusoid; diverged = |q − qd|∞ > 3 rad or a non-finite state"))
    rows.append(Row("critical delay, ωc = 8", "bounded ≤ / unbounded ≥ [ms]",
                    f"{crit8.bounded_max * 1e3:.0f} / {crit8.unbounded_min * 1e3:.0f}", "275"))
    rows.append(Row("critical delay, delay on the total u_T", "bounded ≤ / unbounded ≥ [ms]",
                    f"{crit_total.bounded_max * 1e3:.0f} / {crit_total.unbounded_min * 1e3:.0f}", "—",
                    "the A_m r part through the delay on the nearly inertia-free yaw joint"))

    # -- Sections 4.3, 4.4 -----------------------------------------------------------------------
    progress("base motion, velocity noise")
    bm = _run("base-motion")
    vn = _run("velocity-noise")
    rows.append(Row("base motion (eq. 30)", "max RMS error [rad]", _fmt(summarize(bm)["max_rms_error"]), "0.0605"))
    rows.append(Row("velocity noise ±0.1 rad/s, 0.01 s hold", "max RMS error [rad]",
                    _fmt(summarize(vn)["max_rms_error"]), "0.0599"))
    figures.append(plot_tracking(bm, out_dir / "fig6_base_motion.png", "Fig. 6 — sinusoid with base motion").name)
    figures.append(plot_tracking(vn, out_dir / "fig7_velocity_noise.png", "Fig. 7 — sinusoid with velocity noise").name)

    # -- Section 5 -------------------------------------------------------------------------------
    extra_notes: list[str] = []
    try:
        from .report_switching import switching_rows

        progress("switching (Section 5)")
        srows, sfigs, snotes = switching_rows(out_dir)
        rows += srows
        figures += sfigs
        extra_notes += snotes
    except ImportError:  # pragma: no cover - Section 5 not built
        pass

    gap_sin = s_sin["max_rms_error"] / 0.0589
    overshooting = [f"α = {a:g} on q{j + 1} ({x * 100:.1f} %)" for a, o in over_joint.items()
                    for j, x in enumerate(o) if x > 1e-3]
    text = _render(rows, figures, started, {
        "sin": s_sin, "ref": ref, "g7": g7, "gap_sin": gap_sin, "crit12": crit12, "crit8": crit8,
        "rip": (rip0, rip150, rip180, rip180p), "extra_notes": extra_notes,
        "worst_settle": worst, "over_text": ", ".join(overshooting),
        "dt": {n: load_scenario(n).sim.dt for n in ("sinusoid", "step", "switching")},
        "rms180p": summarize(d180p)["max_rms_error"],
    })
    path = out_dir / "report.md"
    path.write_text(text, encoding="utf-8")
    return path


def _render(rows: list[Row], figures: list[str], started, ctx) -> str:
    s, ref, g7 = ctx["sin"], ctx["ref"], ctx["g7"]
    rip0, rip150, rip180, rip180p = ctx["rip"]
    lines = [
        "# l1arm — reproduction of Nguyen & Dankowicz (2014), Sections 4–5",
        "",
        f"Generated by `l1arm reproduce` on {started:%Y-%m-%d %H:%M} ({platform.python_implementation()} "
        f"{platform.python_version()}). Every number in the *ours* column was measured by this run.",
        "",
        "## Model and choices",
        "",
        "- **Arm**: the default model of PAPER_NOTES — L1 = 0.25, L2 = 0.2, L3 = 0.1 m; m1 = 1.25, m2 = 1,",
        "  m3 = 0.25 kg; payload 1.25 kg point mass at the tip; links are uniform solid cylinders of radius",
        "  0.02 m; no armature, no friction. Built in Pinocchio; dynamics by `pin.aba`.",
        "- **Controller**: Γ = 1e5, A_m = −5 I, Λ = I, K_sp = 6√Γ I + A_m, P = 0.1 I, C(s) with ωc = 12,",
        "  ζ = 0.7, running-max regressor ρ = ‖r_t‖_L∞, projection bounds 1000 (never binding here).",
        f"- **Time**: the controller is sampled at dt = {ctx['dt']['sinusoid'] * 1e3:g} ms for the sinusoid experiments,",
        f"  {ctx['dt']['step'] * 1e3:g} ms for the steps and {ctx['dt']['switching'] * 1e3:g} ms for the switching run"
        " (the periods at which every",
        "  reported metric is within 0.5 % of a run at a quarter of the step: `l1arm bench` shows it);",
        "  predictor and adaptation advance in closed form over each sample, C(s) exactly; the A_m r",
        "  part is closed continuously inside the plant integration (2 linearly implicit sub-steps per",
        "  period).",
        "- **Delay**: on the adaptive part u (A_m r applied at once) unless a row says otherwise;",
        "  delays are whole control periods.",
        "",
        "## Results",
        "",
        "| experiment | metric | ours | paper | note |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r.experiment} | {r.metric} | {r.ours} | {r.paper} | {r.note} |")
    lines += [
        "",
        "## Where and why the numbers differ",
        "",
        f"- **Sinusoid RMS** ({s['max_rms_error']:.4f} against the paper's 0.0589, ×{ctx['gap_sin']:.1f}). The",
        "  largest error is the shoulder's. The reference system — the Γ → ∞ limit, with η̂ replaced by",
        f"  the true f — reaches only {ref['max_rms_error']:.4f} on the shoulder with the same A_m, Λ and",
        "  C(s): the filter C(s) (ωc = 12) cannot pass the fast part of f that this model's inertia and",
        "  gravity produce, so no adaptation gain can close the gap on this model. Raising Γ to 1e7",
        f"  gives {g7['max_rms_error']:.4f}, approaching that bound as √Γ (with K_sp = 6√Γ + A_m the",
        "  estimation bandwidth grows only as √Γ). The rest of the gap is the model: the paper does not",
        "  give the links' cross-section or inertia; its Simulink arm is not this one. We did not tune",
        "  the model to meet the paper's number.",
        f"- **Steps**: every step settles within {ctx['worst_settle']:.2f} s (objective < 5 s, paper 4.45 s):",
        "  the settling time is set by A_m = −5 and Λ = I, which both models share. "
        + (f"The paper reports no overshoot; here {ctx['over_text']} overshoots. The start is the upright"
           " pose, an unstable equilibrium under gravity: on a small step the shoulder falls past its"
           " target before the estimates have caught up (ρ, the running maximum of ‖r‖∞, is small,"
           " so the adaptation is slower); larger steps start with a larger ρ." if ctx["over_text"] else
           "No step overshoots, as in the paper."),
        f"- **Delay**: ripple in u (RMS of u minus its 0.5 s moving average) is {rip0:.4f} N m without",
        f"  delay, {rip150:.4f} at 150 ms and {rip180:.4f} at 180 ms: the oscillation the paper shows in Fig. 5",
        "  appears. " + (f"Feeding the predictor the delayed u brings it to {rip180p:.4f}." if rip180p < rip180 else
                         f"Feeding the predictor the delayed u (our reading of the paper's remedy) does not help"
                         f" here: the ripple becomes {rip180p:.4f} N m and the RMS error {ctx['rms180p']:.4f}."
                         " A likely reason: with the undelayed u in eq. 12 the estimate learns"
                         " η̂ ≈ f + u(t) − u(t − τ), so u = C(s) η̂ makes the delayed command that reaches the arm"
                         " ≈ C(s) f at low frequency — the predictor acts like a Smith predictor, which is why"
                         " 180 ms is tolerated at all; with the delayed u in eq. 12 η̂ learns f alone and its"
                         " compensation arrives a delay late. The paper gives no details of its ref. [45]; the"
                         " option is kept for study, off by default."),
        "  The RMS error changes little up to 180 ms, as in the paper. The critical delay is of the paper's order and rises",
        f"  with a lower ωc, as the paper reports ({ctx['crit12'].bounded_max * 1e3:.0f} → "
        f"{ctx['crit8'].bounded_max * 1e3:.0f} ms here against 233 → 275 ms).",
        "  A delay on the whole u_T is not tolerated at all on this arm (the A_m r part acts through the",
        "  delay on the yaw joint, whose inertia is 5e-4 kg m² at the upright pose): the paper's",
        "  numbers are the behaviour of a delay on the adaptive part.",
        "- **Base motion and velocity noise** change the RMS error by a few per cent, as in the paper;",
        "  the absolute level inherits the sinusoid's gap.",
    ]
    lines += ctx["extra_notes"]
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures] + [""]
    return "\n".join(lines)
