"""Every script in examples/ runs as a user would run it (exit 0, no traceback), and the two of
the commands wing return what the library says."""

from __future__ import annotations

import re
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
ROOT = EXAMPLES.parent


@pytest.mark.parametrize("script", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_example_runs(script):
    """`python examples/NAME.py` ends with 0 and prints no traceback."""
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=EXAMPLES.parent)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr[-2000:]


def test_the_sweep_example_gives_a_row_per_cell():
    """examples/small_sweep.py returns the 12 cells of its 3 × 2 × 2 grid, each with its axis values."""
    rows = runpy.run_path(str(EXAMPLES / "small_sweep.py"))["main"]()
    assert [r["cell"] for r in rows] == list(range(12))
    assert {r["controller.type"] for r in rows} == {"l1", "mrac"}


def test_the_run_example_reports_the_summary_metrics():
    """examples/run_and_metrics.py returns the summary of a 2 s run: one RMS error per joint of the paper arm."""
    summary = runpy.run_path(str(EXAMPLES / "run_and_metrics.py"))["main"]()
    assert summary["sim_time"] == pytest.approx(2.0) and len(summary["rms_error"]) == 3


def _run_example(name: str, *args: str) -> str:
    """The stdout of ``python examples/<name> args`` run from the repository root (it must exit 0)."""
    done = subprocess.run([sys.executable, str(ROOT / "examples" / name), *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_custom_controller_example_runs_and_gravity_compensation_pays():
    """The custom PD with gravity compensation, plugged into the engine, runs the sinusoid to the end
    and tracks better than the built-in pd with the same servo (u = 0): its ĝ(q) reached the plant."""
    out = _run_example("custom_controller.py", "--duration", "1")
    rows = dict((m[1], (m[2], float(m[3]))) for m in re.finditer(r"^(\S+)\s+(ok|diverged)\s+(\S+)$", out, re.M))
    assert set(rows) == {"pd-gravity", "pd", "l1"}, out
    assert rows["pd-gravity"][0] == "ok" and rows["pd"][0] == "ok"
    assert 0.0 < rows["pd-gravity"][1] < 0.5 * rows["pd"][1]
