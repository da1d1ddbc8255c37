"""The comparison section of the reproduction report: every controller type on the sinusoid, the
180 ms delay, velocity noise and base motion (``l1arm compare``), and each one's critical delay at
the paper's settings, with a reading computed from the numbers (where L1 wins, where it does not)."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from app.analysis.compare import compare
from app.analysis.experiments import DelaySearchArgs, find_critical_delay
from app.config import load_scenario
from controllers import CONTROLLER_TYPES

from app.outputs.report_table import CRITICAL_DELAY_HORIZONS_S

COMPARED = (("sinusoid", "sinusoid"), ("delay", "180 ms delay"), ("velocity-noise", "velocity noise"),
            ("base-motion", "base motion"))
MAX_DELAY_S = 0.5  # [s] the critical-delay search's upper end
SETTLED_S = 2.0  # [s] torque figures "after the start" are taken from here on


def _late(result) -> dict | None:
    """max |u_T| and the RMS of du_T/dt (max over joints) from ``SETTLED_S`` on; None if it diverged."""
    if result.status != "ok":
        return None
    keep = result.t >= SETTLED_S
    u = result.u_total[keep]
    rate = np.sqrt(np.mean((np.diff(u, axis=0) / result.scenario.sim.dt) ** 2, axis=0))
    return {"peak": float(np.abs(u).max()), "rate": float(rate.max())}


def _rms(row: dict) -> str:
    if row["status"] != "ok":
        return f"diverged at {row['diverged_at']:.3g} s"
    return f"{row['max_rms_error']:.4f}"


def _ms(found, unit: str = "") -> str:
    if math.isnan(found.bounded_max):
        return "none (diverges undelayed at dt = 1 ms)"
    if math.isinf(found.unbounded_min):
        return f"> {MAX_DELAY_S * 1e3:.0f}{unit} (none found)"
    return f"{found.bounded_max * 1e3:.0f}{unit}"


def _reading(table: dict, crit: dict) -> list[str]:
    """The reading, computed from the numbers: ranks, margins, and what the comparison does not say."""
    sin = {k: table[("sinusoid", k)] for k in CONTROLLER_TYPES}
    ok = {k: r["max_rms_error"] for k, r in sin.items() if r["status"] == "ok"}
    rate = {k: max(x for x in r["u_total_rate_rms"] if x is not None) for k, r in sin.items() if r["status"] == "ok"}
    order = sorted(ok, key=ok.get)
    l1 = ok.get("l1", math.nan)
    better = [k for k in order if ok[k] < l1]
    model = [k for k in ("computed-torque", "slotine-li") if k in ok]
    best_model = min(model, key=ok.get) if model else None
    diverged = {k: r["diverged_at"] for k, r in sin.items() if r["status"] != "ok"}
    margins = {k: c.bounded_max for k, c in crit.items() if not math.isnan(c.bounded_max)}
    late, late_l1 = table.get(("late", "slotine-li")), table.get(("late", "l1"))
    acting = [k for k in CONTROLLER_TYPES if k != "pd"]
    survivors = [k for k in acting if table[("delay", k)]["status"] == "ok"]
    others = {k: margins[k] for k in acting if k != "l1" and k in margins}
    lines = [
        f"- **Tracking** (sinusoid, max RMS over joints): {', '.join(f'{k} {ok[k]:.4f}' for k in order)}"
        + (f"; {', '.join(f'{k} diverged at {t:.3g} s' for k, t in diverged.items())}." if diverged else "."),
        "  " + (f"L1 is beaten on tracking by {', '.join(better)}." if better else "L1 tracks best.")
        + (f" The best model-based law ({best_model}) tracks ×{l1 / ok[best_model]:.0f} better than L1: it knows"
           " the arm's structure (computed torque its inverse dynamics, Slotine–Li its regressor), L1 assumes"
           " none." if best_model else "")
        + (f" L1 is bounded by its reference system (the Γ → ∞ limit through C(s)), {ok['reference-system']:.4f}"
           " here" if "reference-system" in ok else "")
        + (f", which l1-pc comes within {abs(ok['l1-pc'] / ok['reference-system'] - 1) * 100:.1f} % of."
           if "l1-pc" in ok and "reference-system" in ok else "."),
        f"- **Model error**: computed torque with a 20 % heavier model payload: {table[('sinusoid', 'computed-torque-20')]['text']}."
        " Its A_m acts on accelerations (a torque M̂ A_m r), a soft servo on this light arm, so a wrong"
        " model shows at once; L1, Slotine–Li and the model-free laws have no model to be wrong.",
        "- **Torque smoothness** (RMS du_T/dt on the sinusoid): "
        + ", ".join(f"{k} {rate[k]:.2f}" for k in sorted(rate, key=rate.get)) + " N m/s."
        + (f" Slotine–Li's peak and rate are its first seconds of learning from â = 0: after {SETTLED_S:g} s"
           f" its max |u_T| is {late['peak']:.2f} N m and its RMS du_T/dt {late['rate']:.2f} N m/s"
           f" (L1: {late_l1['peak']:.2f} and {late_l1['rate']:.2f})." if late and late_l1 else ""),
        "- **Delay margin** (each law's own computed part u delayed and the g r servo applied at once, as for"
        f" L1 in the paper; {CRITICAL_DELAY_HORIZONS_S[-1]:g} s horizon, dt = 1 ms): "
        + ", ".join(f"{k} {_ms(c, ' ms')}" for k, c in crit.items()) + ". "
        + (f"Of the laws that act (pd's u = 0 delays nothing), {' and '.join(survivors)}"
           f" {'survives' if len(survivors) == 1 else 'survive'} the 180 ms delay"
           if survivors else "No law that acts survives the 180 ms delay")
        + (f"; L1's margin is ×{margins['l1'] / max(others.values()):.1f} the next widest ({max(others, key=others.get)})."
           if "l1" in margins and others else ".")
        + " The delayed part is not the same for every law — Slotine–Li delays only its Y â (K_D s is the"
        " undelayed servo), computed torque its whole torque — so read a margin with that in mind.",
        "- **Where L1 wins, where it does not**: it needs no model and no regressor, and it keeps the widest"
        " delay margin of the laws that act"
        + (f"; MRAC (u = η̂ without C(s)) at the same Γ diverges at {diverged['mrac']:.3g} s undelayed at dt = 1 ms"
           " (the sampling's: its continuous law is stable there, section \"Delay margin: simulated search against"
           " linearization\")" if "mrac" in diverged else "")
        + ". It does not track best: with a known structure the model-based laws track far better, and l1-pc"
        + (f" and the reference system track ×{l1 / ok['l1-pc']:.1f} better than the gradient law at the price of"
           f" the margin ({_ms(crit['l1-pc'], ' ms')} and {_ms(crit['reference-system'], ' ms')})"
           if "l1-pc" in ok and "reference-system" in ok else "")
        + ": both act like a much larger Γ, and L1's margin shrinks as Γ grows (the delay margin over Γ study).",
    ]
    return lines


def comparison_section(progress: Callable[[str], None] = lambda m: None) -> list[str]:
    """The lines of the report's "Controllers compared" section (runs every experiment it shows)."""
    table: dict = {}
    for name, label in COMPARED:
        progress(f"compare: {label}, {len(CONTROLLER_TYPES)} controllers")
        compared, results = compare(name, [], CONTROLLER_TYPES)
        for row, result in zip(compared, results):
            table[(name, row["controller"])] = row
            if name == "sinusoid":
                table[("late", row["controller"])] = _late(result)
    wrong = compare("sinusoid", ["controller.computed_torque.payload_scale=1.2"], ("computed-torque",))[0][0]
    exact = table[("sinusoid", "computed-torque")]
    table[("sinusoid", "computed-torque-20")] = {
        "text": f"max RMS {_rms(wrong)} rad against {_rms(exact)} with the exact model"}
    horizon = CRITICAL_DELAY_HORIZONS_S[-1]
    crit = {}
    for kind in CONTROLLER_TYPES:
        progress(f"critical delay of {kind} ({horizon:g} s horizon)")
        crit[kind] = find_critical_delay(load_scenario("sinusoid", [f"controller.type={kind}"]),
                                         DelaySearchArgs(horizon, high=MAX_DELAY_S))
    lines = ["", "## Controllers compared", "",
             "Every controller type on the same arm, scenarios and disturbances (`l1arm compare SCENARIO`), the",
             "paper's settings for L1 and each baseline's documented defaults (docs/model.md#baselines). RMS",
             "columns: max over joints of the RMS of q − qd [rad]; torque columns on the sinusoid.", "",
             "| controller | " + " | ".join(label for _, label in COMPARED)
             + " | max abs u_T [N m] | RMS du_T/dt [N m/s] | critical delay [ms] |",
             "|---" * (len(COMPARED) + 4) + "|"]
    for kind in CONTROLLER_TYPES:
        sin = table[("sinusoid", kind)]
        torque = max(sin["max_abs_u_total"]) if sin["status"] == "ok" else math.nan
        rate = max(x for x in sin["u_total_rate_rms"] if x is not None) if sin["status"] == "ok" else math.nan
        lines.append(f"| {kind} | " + " | ".join(_rms(table[(name, kind)]) for name, _ in COMPARED)
                     + (f" | {torque:.2f} | {rate:.2f}" if sin["status"] == "ok" else " | — | —")
                     + f" | {_ms(crit[kind])} |")
    return lines + [""] + _reading(table, crit)
