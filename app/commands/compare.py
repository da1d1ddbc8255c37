"""``l1arm compare SCENARIO``: the scenario once per controller type, its metrics side by side.

``compare_command`` is the library call (a ``CompareReport``: one row per controller, the runs,
the files written); ``main`` prints the table, or one JSON object {scenario, controllers} with ``--json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from app.analysis.compare import compare, parse_controllers
from app.outputs.atomic import check_out_dir
from app.outputs.compare_files import format_table, write_compare
from controllers import CONTROLLER_TYPES

from .options import add_overrides

NAME = "compare"


@dataclass(frozen=True)
class CompareReport:
    scenario: str
    rows: list  # one dict of metrics per controller, in the order asked
    results: list  # the RunResult of each row
    files: tuple[Path, ...] = ()


def compare_command(scenario: str, overrides=(), controllers: str | None = None,
                    out: Path | None = None) -> CompareReport:
    """Run ``scenario`` once per controller type (``controllers``: comma-separated, default all)."""
    kinds = parse_controllers(controllers)
    if out is not None:
        check_out_dir(out)  # before the runs, not after them
    rows, results = compare(scenario, list(overrides), kinds)
    files = tuple(write_compare(rows, results, out)) if out is not None else ()
    return CompareReport(rows[0]["scenario"], rows, results, files)


def register(sub) -> None:
    cmp = sub.add_parser(NAME, help="run a scenario once per controller type and tabulate the metrics")
    cmp.add_argument("scenario")
    cmp.add_argument("--controllers", metavar="NAMES",
                     help=f"comma-separated controller types (default: all of {','.join(CONTROLLER_TYPES)})")
    add_overrides(cmp)
    cmp.add_argument("--json", action="store_true", help="print one JSON object {scenario, controllers: [...]}")
    cmp.add_argument("--out", type=Path, help="write compare.csv and compare.png here")
    cmp.set_defaults(handler=main)


def main(args) -> int:
    report = compare_command(args.scenario, args.overrides, args.controllers, args.out)
    if args.json:
        print(json.dumps({"scenario": report.scenario, "controllers": report.rows}))
        return 0
    print(format_table(report.rows))
    for f in report.files:
        print(f"wrote {f}")
    return 0
