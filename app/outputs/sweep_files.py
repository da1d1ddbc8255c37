"""A sweep's folder: results.csv, results.jsonl, spec.yaml (the spec as run) and figures.

Every file is written whole (``write_atomic``) and only inside the folder. As each unit ends its
rows join the others and both result files are written again, so an interrupted sweep leaves
every finished unit's rows; ``resume`` reads them back (the spec as run must be the same).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import yaml

from app.analysis.sweep_spec import SweepSpec
from app.errors import UsageError, quoted

from .atomic import check_out_dir, output_path, write_text_atomic

RESULTS_CSV, RESULTS_JSONL, SPEC = "results.csv", "results.jsonl", "spec.yaml"


def flatten(row: dict) -> dict:
    """A row's columns: a per-joint list as name.q1, name.q2, ...; a mapping as name.key."""
    out = {}
    for key, value in row.items():
        if isinstance(value, list) and all(not isinstance(v, (list, dict)) for v in value) and key != "cell":
            out.update((f"{key}.q{j + 1}", v) for j, v in enumerate(value))
        elif isinstance(value, dict):
            out.update((f"{key}.{k}", v) for k, v in value.items())
        else:
            out[key] = value
    return out


def to_csv(rows: list[dict]) -> str:
    flat = [flatten(r) for r in rows]
    columns = list(dict.fromkeys(k for r in flat for k in r))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for r in flat:
        writer.writerow({k: "" if r.get(k) is None else (json.dumps(r[k]) if isinstance(r[k], list) else r[k])
                         for k in columns})
    return buf.getvalue()


class SweepFolder:
    """The ``--out`` folder of one sweep; ``rows`` by cell index (read back on ``resume``)."""

    def __init__(self, out_dir: Path, spec: SweepSpec, resume: bool, cells: list | None = None):
        self.dir = check_out_dir(out_dir)
        self.spec_text = yaml.safe_dump(spec.raw, sort_keys=False, allow_unicode=True)
        self.rows: dict[int, dict] = {}
        jsonl = output_path(self.dir, "results", ".jsonl")
        if resume:
            self._read_back(jsonl)
            self._keep_grid(cells)
        elif jsonl.exists():
            raise UsageError(f"--out {quoted(str(out_dir))} holds a sweep's results already: give --resume to "
                             "continue it, or another folder")
        write_text_atomic(output_path(self.dir, "spec", ".yaml"), self.spec_text)

    def _read_back(self, jsonl: Path) -> None:
        spec_path = output_path(self.dir, "spec", ".yaml")
        if not spec_path.exists():
            return  # nothing ran yet: a fresh start
        if spec_path.read_text(encoding="utf-8") != self.spec_text:
            raise UsageError(f"--resume: {quoted(str(spec_path))} is another sweep's spec (or other --set values); "
                             "give the same spec and --set, or another folder")
        if jsonl.exists():
            for n, line in enumerate(jsonl.read_text(encoding="utf-8").splitlines(), 1):
                try:
                    row = json.loads(line)
                    self.rows[int(row["cell"])] = row
                except (ValueError, KeyError, TypeError):
                    raise UsageError(f"--resume: {quoted(str(jsonl))} line {n} is not a result row") from None

    def _keep_grid(self, cells: list | None) -> None:
        """Drop rows read back that are not one of the grid's cells (index and axis values)."""
        if cells is None:
            return
        self.rows = {k: row for k, row in self.rows.items()
                     if 0 <= k < len(cells) and all(row.get(a) == v for a, v in cells[k].values.items())}

    def add(self, rows: list[dict]) -> None:
        """Join a finished unit's rows and write both result files whole."""
        for row in rows:
            self.rows[row["cell"]] = row
        ordered = [self.rows[k] for k in sorted(self.rows)]
        write_text_atomic(output_path(self.dir, "results", ".jsonl"),
                          "".join(json.dumps(r, allow_nan=False) + "\n" for r in ordered))
        write_text_atomic(output_path(self.dir, "results", ".csv"), to_csv(ordered))

    def files(self) -> list[Path]:
        return sorted(p for p in self.dir.iterdir() if p.is_file() and not p.name.startswith("."))
