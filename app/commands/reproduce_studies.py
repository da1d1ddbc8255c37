"""The studies section of the reproduction report: the delay margin over Γ (L1 against MRAC) and
the gap to the paper over the model choices it left unstated (built-in sweeps ``margin-vs-gamma``
and ``paper-gap``, run by the sweep library, ``commands.sweep.run_sweep``, into ``OUT/studies/NAME/``)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from app.outputs.paper_numbers import PAPER
from app.outputs.report_table import Row, fmt

from .sweep import run_sweep


def _ms(x) -> str:
    return "none (diverges undelayed at dt = 1 ms)" if x is None else f"{x * 1e3:.0f}"


def _run(name: str, out_dir: Path, workers: int | None = None) -> list[dict]:
    """The study's rows, run afresh into OUT/studies/NAME (a previous reproduction's copy is replaced)."""
    folder = out_dir / "studies" / name
    if folder.is_dir():
        shutil.rmtree(folder)  # this report's own earlier output, inside the folder the user named
    return run_sweep(name, out=folder, workers=workers).results


def margin_rows(out_dir: Path, rows: list[Row], figures: list[str], notes: list[str]) -> None:
    results = _run("margin-vs-gamma", out_dir)
    by = {(r["controller.gamma"], r["controller.type"]): r for r in results}
    gammas = sorted({g for g, _ in by})
    for g in gammas[::2]:  # every decade
        l1, mrac = by[(g, "l1")], by[(g, "mrac")]
        rows.append(Row(f"delay margin, Γ = {g:.0e}", "critical delay over 30 s at dt = 1 ms, L1 / MRAC [ms]",
                        f"{_ms(l1['critical_delay'])} / {_ms(mrac['critical_delay'])}", "—",
                        f"max RMS error L1 {fmt(l1['max_rms_error'])}, MRAC {fmt(mrac['max_rms_error'])} rad; "
                        f"Floquet margin (1 ms, the orbit's ρ) L1 {_ms(l1.get('floquet_margin'))}, "
                        f"MRAC {_ms(mrac.get('floquet_margin'))} ms"))
    l1_margin = [by[(g, "l1")]["critical_delay"] for g in gammas]
    gone = next((g for g in gammas if by[(g, "mrac")]["critical_delay"] is None), None)
    larger = [g for g in gammas if (by[(g, "mrac")]["critical_delay"] or 0.0) > (by[(g, "l1")]["critical_delay"] or 0.0)]
    tail = [m for g, m in zip(gammas, l1_margin) if g >= 1e6 and m is not None]
    figures.append("studies/margin-vs-gamma/critical_delay.png")
    notes.append(
        f"- **Delay margin over Γ** (`l1arm sweep margin-vs-gamma`): L1's critical delay falls from "
        f"{_ms(l1_margin[0])} ms at Γ = {gammas[0]:.0e} and levels off at {_ms(min(tail)) if tail else '—'}–"
        f"{_ms(max(tail)) if tail else '—'} ms for Γ ≥ 1e6 over 30 s at dt = 1 ms: fast adaptation does not take the"
        " margin to zero, the architecture's claim. That level is the search's, not the loop's margin: runs past the"
        " linearized margin stay bounded over the horizon (ρ ratchets up and the oscillation settles), while the"
        " linearized 1 ms loop's margin goes on falling towards the reference system's, and the sampling moves it"
        " little there (section \"Delay margin: simulated search against linearization\"). MRAC (u = η̂, no C(s))"
        " has the larger margin at small Γ"
        + (f" (up to Γ = {max(larger):.0e})" if larger else "")
        + (f" and none from Γ = {gone:.0e} on: at dt = 1 ms it diverges without any delay (at Γ = 1e5 the sampling's:"
           " linearized at the step's hold its continuous law is stable there, with a margin of a few ms that the 1"
           " and 0.5 ms loops lose — the margin-vs-dt rows of the section \"Delay margin\"; from Γ = 1e6 on it has no"
           " bounded hold at any dt tried, 0.1 ms included)." if gone else "."))


def paper_gap_rows(out_dir: Path, rows: list[Row], notes: list[str]) -> None:
    results = _run("paper-gap", out_dir)
    for r in results:
        rows.append(Row("paper gap: payload {:g} kg, link radius {:g} m, armature {:g} kg m²".format(
            r["robot.payload"], r["robot.link_radius"], r["robot.armature"]),
            "sinusoid max RMS [rad] / critical delay over 30 s [ms]",
            f"{fmt(r['max_rms_error'])} / {_ms(r['critical_delay'])}",
            f"{PAPER.sinusoid_rms_rad:g} / unbounded at {PAPER.critical_delay_omega12_ms:g}", r["status"]))
    ok = [r for r in results if r["max_rms_error"] is not None and math.isfinite(r["max_rms_error"])]
    best = min(ok, key=lambda r: r["max_rms_error"])
    effects, spread = [], {}
    for axis in ("robot.payload", "robot.link_radius", "robot.armature"):
        values = sorted({r[axis] for r in ok})
        means = [sum(r["max_rms_error"] for r in ok if r[axis] == v) / sum(1 for r in ok if r[axis] == v)
                 for v in values]
        label = axis.split('.')[1].replace('_', ' ')
        spread[label] = means[-1] - means[0]
        effects.append(f"{label} {values[0]:g} → {values[-1]:g}: mean max RMS {means[0]:.4f} → {means[-1]:.4f}")
    reach = best["max_rms_error"] <= PAPER.sinusoid_rms_rad
    mover = max(spread, key=lambda a: abs(spread[a]))  # the choice whose range moves the error most
    crit = best["critical_delay"]
    notes.append(
        "- **The gap to the paper over unstated model choices** (`l1arm sweep paper-gap`, the paper arm with"
        " another payload, link radius or rotor armature): " + "; ".join(effects) + f". The {mover} is what"
        " moves the numbers. The closest cell"
        f" (payload {best['robot.payload']:g} kg, radius {best['robot.link_radius']:g} m, armature"
        f" {best['robot.armature']:g} kg m²) gives {best['max_rms_error']:.4f} rad"
        + (f" with a critical delay of {_ms(crit)} ms over 30 s (the paper: unbounded at"
           f" {PAPER.critical_delay_omega12_ms:g} ms)" if crit is not None else "")
        + (", at or below the paper's 0.0589." if reach else f": the RMS error is still ×{best['max_rms_error'] / PAPER.sinusoid_rms_rad:.1f}"
           " the paper's 0.0589, so no plausible payload, link inertia or armature alone reaches the paper's"
           " tracking; a lighter payload than the 1.25 kg we read from the paper brings both numbers closer."))
