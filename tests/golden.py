"""Recorded runs that a change must reproduce (``python -m tests.golden record DIR``).

For each case: the ``l1arm run --json`` metrics (without the wall-clock fields), in
``data/golden_runs.json``, and every ``DECIMATION``-th sample (and the last) of each trajectory array
of its ``--out`` NPZ, in ``data/golden_trajectories.npz`` (keys ``case/array``). Both are compared to a
stated relative tolerance (tests/test_golden.py says why that one); new metrics and arrays may appear,
recorded ones may not go or move.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

GOLDEN_PATH = Path(__file__).with_name("data") / "golden_runs.json"
TRAJECTORY_PATH = Path(__file__).with_name("data") / "golden_trajectories.npz"
DECIMATION = 200  # every 200th control period of the recorded trajectories (and the last)
CASES = {
    "sinusoid": ["sinusoid"],
    "step": ["step"],
    "delay": ["delay"],
    "velocity-noise-seed3": ["velocity-noise", "--set", "seed=3"],
    "switching": ["switching"],
}
CLOCK_KEYS = ("wall_time", "real_time_factor", "files")


def _command(args: list[str], out_dir: Path) -> list[str]:
    return [sys.executable, "-m", "app.cli", "run", *args, "--json", "--out", str(out_dir)]


def _summary(stdout: str) -> tuple[dict, Path]:
    summary = json.loads(stdout)
    npz_path = next(Path(p) for p in summary["files"] if p.endswith(".npz"))
    return {k: v for k, v in summary.items() if k not in CLOCK_KEYS}, npz_path


def run_case_in(args: list[str], out_dirs: list[Path]) -> list[tuple[dict, Path]]:
    """``l1arm run ARGS --json --out DIR`` into each of ``out_dirs`` (metrics and NPZ path each), the
    interpreters started together (a free core shortens the wait; the runs share nothing but the machine)."""
    procs = [subprocess.Popen(_command(args, d), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for d in out_dirs]
    try:
        outs = [p.communicate() for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    for p, (_, err) in zip(procs, outs):
        if p.returncode != 0:
            raise subprocess.CalledProcessError(p.returncode, p.args, stderr=err)
    return [_summary(out) for out, _ in outs]


def run_case(args: list[str], out_dir: Path) -> tuple[dict, Path]:
    """Run ``l1arm run ARGS --json --out OUT_DIR`` in a fresh interpreter; its metrics and NPZ path."""
    return run_case_in(args, [out_dir])[0]


def decimated(arrays) -> dict[str, np.ndarray]:
    """Every DECIMATION-th row and the last of each array (rows are control periods)."""
    out = {}
    for name in arrays:
        a = np.asarray(arrays[name])
        index = np.unique(np.r_[np.arange(0, len(a), DECIMATION), len(a) - 1])
        out[name] = a[index]
    return out


def metric_mismatches(recorded, got, rel_tol: float, path: str = "") -> list[str]:
    """Where ``got`` differs from ``recorded``: floats beyond ``rel_tol`` (relative to the recorded value),
    anything else not equal; keys of ``recorded`` missing from ``got``. Empty: they agree."""
    if isinstance(recorded, dict):
        if not isinstance(got, dict):
            return [f"{path}: expected a mapping, got {got!r}"]
        out = []
        for key, value in recorded.items():
            if key not in got:
                out.append(f"{path}{key}: missing")
            else:
                out += metric_mismatches(value, got[key], rel_tol, f"{path}{key}.")
        return out
    if isinstance(recorded, list):
        if not isinstance(got, list) or len(got) != len(recorded):
            return [f"{path}: expected {len(recorded)} values, got {got!r}"]
        return [m for i, (a, b) in enumerate(zip(recorded, got))
                for m in metric_mismatches(a, b, rel_tol, f"{path}[{i}].")]
    if isinstance(recorded, float) and isinstance(got, (int, float)) and not isinstance(got, bool):
        ok = math.isclose(got, recorded, rel_tol=rel_tol, abs_tol=0.0) or got == recorded
        return [] if ok else [f"{path.rstrip('.')}: recorded {recorded!r}, got {got!r}"]
    return [] if got == recorded else [f"{path.rstrip('.')}: recorded {recorded!r}, got {got!r}"]


def trajectory_mismatches(recorded: dict, got: dict, rel_tol: float) -> list[str]:
    """The arrays of ``recorded`` that ``got`` lacks or that differ by more than ``rel_tol`` times their
    column's largest magnitude (a column near zero is judged on its own scale, not on 0)."""
    out = []
    for name, a in recorded.items():
        if name not in got:
            out.append(f"{name}: missing")
            continue
        b = np.asarray(got[name])
        if b.shape != a.shape:
            out.append(f"{name}: shape {a.shape} recorded, {b.shape} now")
            continue
        scale = np.max(np.abs(a), axis=0) if a.size else np.zeros(0)
        scale = np.where(scale > 0.0, scale, 1.0)
        worst = float(np.max(np.abs(b - a) / scale)) if a.size else 0.0
        if not worst <= rel_tol:
            out.append(f"{name}: differs by {worst:.3g} of its scale (tolerance {rel_tol:g})")
    return out


def record(out_root: Path) -> None:
    metrics_data, arrays = {}, {}
    for name, args in CASES.items():
        metrics, npz_path = run_case(args, out_root / name)
        metrics_data[name] = {"args": args, "metrics": metrics}
        with np.load(npz_path) as z:
            arrays.update({f"{name}/{k}": v for k, v in decimated(z).items()})
    GOLDEN_PATH.write_text(json.dumps(metrics_data, indent=1) + "\n", encoding="utf-8")
    np.savez_compressed(TRAJECTORY_PATH, **arrays)


def recorded_trajectories(case: str) -> dict[str, np.ndarray]:
    with np.load(TRAJECTORY_PATH) as z:
        return {k.split("/", 1)[1]: z[k] for k in z.files if k.startswith(case + "/")}


if __name__ == "__main__":  # pragma: no cover
    if len(sys.argv) != 3 or sys.argv[1] != "record":
        sys.exit("usage: python -m tests.golden record OUT_DIR")
    record(Path(sys.argv[2]))
