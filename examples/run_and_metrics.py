"""A run and its metrics from Python: the paper's sinusoid with another adaptation gain.

    python examples/run_and_metrics.py

Loads a built-in scenario with ``--set``-style overrides (validated as strictly as the CLI does),
runs it, and reads the metrics two ways: the summary that ``l1arm run --json`` prints, and the
recorded trajectory itself (q − qd per joint, the torque u).
"""

from __future__ import annotations

import numpy as np

from app.analysis.summary import summarize
from app.commands.run import run_command
from app.config import load_scenario
from app.sim import run_scenario


def main() -> dict:
    scenario = load_scenario("sinusoid", ["duration=2", "controller.gamma=1e5"])
    result = run_scenario(scenario)
    summary = summarize(result)  # the dict `l1arm run --json` prints
    print(f"{scenario.name} on {scenario.robot}: {result.status}, RMS error per joint "
          + ", ".join(f"{x:.4f}" for x in summary["rms_error"]) + " rad")
    error = result.q - result.qd  # [rad] (steps, joints), as recorded every control period
    print(f"largest |q - qd| {np.abs(error).max():.4f} rad, largest |u| {np.abs(result.u).max():.2f} N m")
    # the same through the command's library call (what `l1arm run sinusoid --set ...` does)
    report = run_command("sinusoid", ["duration=2", "controller.gamma=1e5"])
    assert report.summary["rms_error"] == summary["rms_error"]
    return summary


if __name__ == "__main__":
    main()
