"""The Section 5 rows of the reproduction report (switching run, Figs. 8–9)."""

from __future__ import annotations

from pathlib import Path

from .output_switching import plot_switching
from .summary import summarize


def _switch_text(switches) -> str:
    return "; ".join(f"{s['t']:.3f} s {s['from']}→{s['to']}" for s in switches)


def switching_rows(out_dir: Path):
    from .report import Row, _run

    res = _run("switching")
    s = summarize(res)
    hyst = summarize(_run("switching", ["switching.hysteresis=0.2"]))
    dwell = summarize(_run("switching", ["switching.min_dwell=0.5"]))
    sw = s["switches"]
    first_follow = next((x["t"] for x in sw if x["to"] == "follow" and x["t"] >= 6.5), None)
    back_static = next((x["t"] for x in sw if x["to"] == "static" and x["t"] >= 22.0), None)
    rows = [
        Row("switching (Figs. 8–9)", "switch to command following after the wrist starts (6.5 s) [s]",
            "—" if first_follow is None else f"{first_follow:.3f}", "shortly after 6.5",
            f"all switches: {_switch_text(sw)}"),
        Row("switching (Figs. 8–9)", "back to static positioning after the wrist stops (22 s) [s]",
            "—" if back_static is None else f"{back_static:.3f}", "after 22 (in the last four seconds)"),
        Row("switching (Figs. 8–9)", "end effector vs wrist over 6.5–22 s, RMS / max [m]",
            f"{s['ee_error_rms']:.4f} / {s['ee_error_max']:.4f}", "closely follows (Fig. 9)",
            f"max |F| = {s['max_force']:.4f} N"),
        Row("switching, hysteresis 20 %", "number of switches", str(len(hyst["switches"])), "—",
            _switch_text(hyst["switches"])),
        Row("switching, minimum dwell 0.5 s", "number of switches", str(len(dwell["switches"])), "—",
            _switch_text(dwell["switches"])),
    ]
    figs = [p.name for p in plot_switching(res, out_dir)]
    chatter = [(a, b) for a, b in zip(sw, sw[1:]) if b["t"] - a["t"] < 0.1]
    notes = [
        "- **Switching**: with the paper's rule (no hysteresis, no dwell) the supervisor switches to",
        "  following when the force passes F_cr = 0.05 N and back when force and speed are both below",
        f"  their thresholds. We observe {len(sw)} switches; "
        + (f"{len(chatter)} pair(s) of them less than 0.1 s apart (chatter: the force hovers at F_cr "
           "while the wrist turns and the end effector slows)." if chatter else "no chatter.")
        + f" A 20 % hysteresis gives {len(hyst['switches'])} switches, a 0.5 s minimum dwell"
        f" {len(dwell['switches'])}. The end effector follows the wrist a spring stretch behind:",
        f"  |F|/k_s ≈ {s['max_force'] / 5.0:.3f} m at most, the force needed to drag it along.",
    ]
    return rows, figs, notes
