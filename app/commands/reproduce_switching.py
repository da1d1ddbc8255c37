"""The Section 5 rows of the reproduction report (switching run, Figs. 8–9)."""

from __future__ import annotations

from pathlib import Path

from app.analysis.experiments import run_named
from app.analysis.summary import summarize

from app.outputs.atomic import output_path
from app.outputs.figures import plot_switching
from app.outputs.paper_numbers import PAPER
from app.outputs.report_table import Row, switch_text


def switching_rows(out_dir: Path) -> tuple[list[Row], list[str], list[str]]:
    """Rows, figure names and notes of the switching run and its hysteresis / dwell variants."""
    res = run_named("switching")
    s = summarize(res)
    hyst = summarize(run_named("switching", ["switching.hysteresis=0.2"]))
    dwell = summarize(run_named("switching", ["switching.min_dwell=0.5"]))
    sw = s["switches"]
    starts, stops = PAPER.wrist_starts_s, PAPER.wrist_stops_s
    first_follow = next((x["t"] for x in sw if x["to"] == "follow" and x["t"] >= starts), None)
    back_static = next((x["t"] for x in sw if x["to"] == "static" and x["t"] >= stops), None)
    rows = [
        Row("switching (Figs. 8–9)", f"switch to command following after the wrist starts ({starts:g} s) [s]",
            "—" if first_follow is None else f"{first_follow:.3f}", f"shortly after {starts:g}",
            f"all switches: {switch_text(sw)}"),
        Row("switching (Figs. 8–9)", f"back to static positioning after the wrist stops ({stops:g} s) [s]",
            "—" if back_static is None else f"{back_static:.3f}", f"after {stops:g} (in the last four seconds)"),
        Row("switching (Figs. 8–9)", f"end effector vs wrist over {starts:g}–{stops:g} s, RMS / max [m]",
            f"{s['ee_error_rms']:.4f} / {s['ee_error_max']:.4f}", "closely follows (Fig. 9)",
            f"max |F| = {s['max_force']:.4f} N"),
        Row("switching, hysteresis 20 %", "number of switches", str(len(hyst["switches"])), "—",
            switch_text(hyst["switches"])),
        Row("switching, minimum dwell 0.5 s", "number of switches", str(len(dwell["switches"])), "—",
            switch_text(dwell["switches"])),
    ]
    figs = [p.name for p in plot_switching(res, output_path(out_dir, res.scenario.name, "_fig8.png"),
                                                 output_path(out_dir, res.scenario.name, "_fig9.png"))]
    chatter = [(a, b) for a, b in zip(sw, sw[1:]) if b["t"] - a["t"] < 0.1]
    stiffness = res.scenario.interaction.stiffness
    notes = [
        "- **Switching**: with the paper's rule (no hysteresis, no dwell) the supervisor switches to",
        f"  following when the force passes F_cr = {res.scenario.switching.f_cr:g} N and back when force and speed"
        " are both below",
        f"  their thresholds. We observe {len(sw)} switches; "
        + (f"{len(chatter)} pair(s) of them less than 0.1 s apart (chatter: the force hovers at F_cr "
           "while the wrist turns and the end effector slows)." if chatter else "no chatter.")
        + f" A 20 % hysteresis gives {len(hyst['switches'])} switches, a 0.5 s minimum dwell"
        f" {len(dwell['switches'])}. The end effector follows the wrist a spring stretch behind:",
        f"  |F|/k_s ≈ {s['max_force'] / stiffness:.3f} m at most, the force needed to drag it along.",
    ]
    return rows, figs, notes
