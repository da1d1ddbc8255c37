"""The example scripts in examples/ run as a user runs them (a subprocess) and print what they say."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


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
