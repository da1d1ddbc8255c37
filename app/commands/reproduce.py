"""``l1arm reproduce``: every Section 4–5 experiment, figures like the paper's Figs. 3–9, report.md.

``reproduce`` is the library call (the report's path); its sections are the ``reproduce_*``
modules (each runs its experiments and returns report rows); ``main`` prints progress. Each file
is written whole (temporary name, then ``os.replace``): an interrupted run leaves the previous
report and figures, never a part of one.
"""

from __future__ import annotations

import datetime
import sys
from pathlib import Path
from typing import Callable

from app.config import load_scenario
from app.outputs.atomic import check_out_dir, write_text_atomic
from app.outputs.report_table import Row
from app.outputs.report_text import render

from .reproduce_compare import comparison_section
from .reproduce_studies import margin_rows, paper_gap_rows
from .reproduce_switching import switching_rows
from .reproduce_tracking import critical_delay_rows, delay_rows, disturbance_rows, sinusoid_rows, step_rows

NAME = "reproduce"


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
    margins = out_dir / "margins.md"  # "Delay margin: simulated search against linearization" (reproduce_margins),
    if margins.is_file():  # generated on its own: `python -m app.commands.reproduce_margins OUT` (2 processes, resumable)
        text = text.rstrip("\n") + "\n\n" + margins.read_text(encoding="utf-8")
    return write_text_atomic(out_dir / "report.md", text)


def register(sub) -> None:
    rep = sub.add_parser(NAME, help="run every Section 4–5 experiment; write figures and report.md")
    rep.add_argument("--out", type=Path, default=Path("reproduce"))
    rep.set_defaults(handler=main)


def main(args) -> int:
    check_out_dir(args.out)
    path = reproduce(args.out, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(f"wrote {path}")
    return 0
