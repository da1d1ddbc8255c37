"""A small sweep from Python: the tracking error over Γ × ωc, L1 against MRAC, in two processes.

    python examples/small_sweep.py

The spec is the one ``l1arm sweep SPEC`` reads (here a file in a temporary folder); ``plan_sweep``
says what it would run, ``run_sweep`` runs it and returns a ``SweepResult`` whose ``results`` are
the rows of results.csv (one per cell: the axis values and the metrics).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from app.commands.sweep import plan_sweep, run_sweep

SPEC = """name: example
scenario: sinusoid
set: {duration: 1}
grid:
  controller.gamma: {logspace: [3, 5, 3]}
  controller.omega_c: [8, 12]
  controller.type: [l1, mrac]
metrics: [status, max_rms_error]
"""


def main() -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "example.yaml"
        spec.write_text(SPEC, encoding="utf-8")
        plan = plan_sweep(str(spec), workers=2)
        print(f"{plan.cells} cells in {plan.batches} batches, about {plan.estimated_wall_time:.1f} s")
        result = run_sweep(str(spec), workers=2, out=Path(tmp) / "out")  # results.csv, figures, ...
        print(f"{result.runs} runs, {result.simulated_seconds:.0f} simulated s in {result.wall_time:.1f} s")
    for row in result.results:
        error = "diverged" if row["max_rms_error"] is None else f"{row['max_rms_error']:.4f} rad"
        print(f"  Γ = {row['controller.gamma']:8.0f}  ωc = {row['controller.omega_c']:4g}  "
              f"{row['controller.type']:4s}  {row['status']:8s}  max RMS {error}")
    return result.results


if __name__ == "__main__":
    main()
