"""``l1arm reproduce``: every Section 4–5 experiment, figures like the paper's Figs. 3–9, report.md.

Each file is written whole (temporary name, then ``os.replace``): an interrupted run leaves the
previous report and figures, never a part of one.
"""

from __future__ import annotations

import datetime
from pathlib import Path
from typing import Callable

from app.config import load_scenario

from .atomic import check_out_dir, write_text_atomic
from .report_compare import comparison_section
from .report_studies import margin_rows, paper_gap_rows
from .report_switching import switching_rows
from .report_table import Row
from .report_text import render
from .report_tracking import critical_delay_rows, delay_rows, disturbance_rows, sinusoid_rows, step_rows


def reproduce(out_dir: Path, progress: Callable[[str], None] = lambda m: None) -> Path:
    """Run every experiment, write the figures and ``report.md`` into ``out_dir``; the report's path."""
    out_dir = check_out_dir(Path(out_dir))
    rows: list[Row] = []
    figures: list[str] = []
    ctx: dict = {}
    started = datetime.datetime.now()
    progress("steps α = 0.5, 1, 1.5, 2")
    step_rows(out_dir, rows, figures, ctx)
    progress("sinusoid (l1, reference system, pd, larger Γ)")
    sinusoid_rows(out_dir, rows, figures, ctx)
    progress("delays 150 ms, 180 ms")
    delay_rows(out_dir, rows, figures, ctx)
    critical_delay_rows(rows, ctx, progress)
    progress("base motion, velocity noise")
    disturbance_rows(out_dir, rows, figures, ctx)
    progress("switching (Section 5)")
    srows, sfigs, snotes = switching_rows(out_dir)
    rows += srows
    figures += sfigs
    progress("studies: delay margin over Γ, the gap to the paper (sweeps)")
    margin_rows(out_dir, rows, figures, snotes)
    paper_gap_rows(out_dir, rows, snotes)
    ctx["extra_notes"] = snotes
    ctx["comparison"] = comparison_section(progress)
    ctx["dt"] = {n: load_scenario(n).sim.dt for n in ("sinusoid", "step", "switching")}
    text = render(rows, figures, started, ctx)
    margins = out_dir / "margins.md"  # "Delay margin: simulated search against linearization" (report_margins),
    if margins.is_file():  # generated on its own: `python -m app.outputs.report_margins OUT` (hours on 2 cores)
        text = text.rstrip("\n") + "\n\n" + margins.read_text(encoding="utf-8")
    return write_text_atomic(out_dir / "report.md", text)
