"""Recorded runs that a refactor must reproduce bit for bit (``python -m tests.golden record DIR``).

For each case: the ``l1arm run --json`` metrics (without the wall-clock fields) and the SHA-256 of
the ``--out`` CSV restricted to the columns it had when recorded, written as the CSV writer writes
them (``%.9g``). New columns may appear; recorded ones may not change by one digit.
"""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
import sys
from pathlib import Path

GOLDEN_PATH = Path(__file__).with_name("data") / "golden_runs.json"
CASES = {
    "sinusoid": ["sinusoid"],
    "step": ["step"],
    "delay": ["delay"],
    "velocity-noise-seed3": ["velocity-noise", "--set", "seed=3"],
    "switching": ["switching"],
}
CLOCK_KEYS = ("wall_time", "real_time_factor", "files")


def run_case(args: list[str], out_dir: Path) -> tuple[dict, Path]:
    """Run ``l1arm run ARGS --json --out OUT_DIR`` in a fresh interpreter; its metrics and CSV path."""
    proc = subprocess.run([sys.executable, "-m", "app.cli", "run", *args, "--json", "--out", str(out_dir)],
                          capture_output=True, text=True, check=True)
    summary = json.loads(proc.stdout)
    csv_path = next(Path(p) for p in summary["files"] if p.endswith(".csv"))
    return {k: v for k, v in summary.items() if k not in CLOCK_KEYS}, csv_path


def csv_digest(path: Path, columns: list[str] | None = None) -> tuple[list[str], str]:
    """(header, sha256) of the CSV's rows restricted to ``columns`` (all if None), joined as written."""
    h = hashlib.sha256()
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        cols = header if columns is None else columns
        missing = [c for c in cols if c not in header]
        if missing:
            raise KeyError(f"{path}: columns {missing} are gone")
        index = [header.index(c) for c in cols]
        for row in reader:
            h.update((",".join(row[i] for i in index) + "\n").encode())
    return cols, h.hexdigest()


def record(out_root: Path) -> None:
    data = {}
    for name, args in CASES.items():
        metrics, csv_path = run_case(args, out_root / name)
        header, digest = csv_digest(csv_path)
        data[name] = {"args": args, "metrics": metrics, "csv_columns": header, "csv_sha256": digest}
    GOLDEN_PATH.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":  # pragma: no cover
    if len(sys.argv) != 3 or sys.argv[1] != "record":
        sys.exit("usage: python -m tests.golden record OUT_DIR")
    record(Path(sys.argv[2]))
