"""Recorded runs reproduced across machines to a stated tolerance, and bit for bit on one machine.

Two different properties, two comparisons:

- **Across machines** (the recording was made on another CPU): the metrics and the decimated
  trajectories agree with the recording to a relative ``CROSS_MACHINE_REL_TOL`` = 1e-9. Chosen from
  measurement (docs/measurements.md#golden-runs): perturbing Γ by 1–3 ulps — the size of a different
  CPU's or BLAS build's rounding — moves every case by at most 2.2e-13 (metrics) and 3.1e-13
  (trajectories, of each column's scale), the switching run most; the CPU difference seen in issue 18
  was 2.3e-14. 1e-9 leaves three orders of magnitude for rounding while any change of the model or
  the law (the smallest real one seen here moved a metric by 2e-6) fails.
- **On this machine**: the same run twice (the CLI, each time in a fresh interpreter) gives bit-for-bit
  equal trajectories: the engine is deterministic given its inputs (seeded noise, no threads in the
  sums), which the dashboard's fork and history rely on. Two fresh interpreters, not this process:
  a run inside a test process can differ in the last bit from the CLI's (seen for the switching run:
  what else the process has imported can change the floating-point environment), which is the
  cross-machine kind of difference, not a loss of determinism.
"""

from __future__ import annotations

import json
import shlex

import numpy as np
import pytest

from tests.golden import (CASES, GOLDEN_PATH, decimated, metric_mismatches, recorded_trajectories, run_case_in,
                          trajectory_mismatches)

GOLDEN = json.loads(GOLDEN_PATH.read_text(encoding="utf-8"))
CROSS_MACHINE_REL_TOL = 1e-9


@pytest.mark.parametrize("case", sorted(CASES))
def test_run_matches_the_recording_within_the_cross_machine_tolerance(case, tmp_path):
    """`l1arm run --json --out` gives the recorded metrics and trajectories to a relative 1e-9, every status,
    reason and count exactly; the same command run again (a second interpreter, started with the first) gives the
    first one's NPZ bit for bit."""
    golden = GOLDEN[case]
    (metrics, npz_path), (_, npz_again) = run_case_in(golden["args"], [tmp_path, tmp_path / "again"])
    assert metric_mismatches(golden["metrics"], metrics, CROSS_MACHINE_REL_TOL) == []
    with np.load(npz_path) as z:
        from_cli = {k: z[k] for k in z.files}
    assert trajectory_mismatches(recorded_trajectories(case), decimated(from_cli), CROSS_MACHINE_REL_TOL) == []
    with np.load(npz_again) as z:
        again = {k: z[k] for k in z.files}
    assert sorted(again) == sorted(from_cli)
    different = [k for k in from_cli if not np.array_equal(from_cli[k], again[k])]
    assert different == [], f"not bit for bit on one machine: {different} ({shlex.join(golden['args'])})"


def test_the_comparisons_catch_a_change_the_size_of_a_real_one():
    """The tolerance comparisons are not vacuous: a metric moved by 2e-6 relative, a trajectory column moved
    by 1e-8 of its scale, a missing key and a changed status are each reported."""
    rec = {"status": "ok", "rms": [0.2, 0.07], "nested": {"x": 1.5}}
    assert metric_mismatches(rec, {"status": "ok", "rms": [0.2, 0.07], "nested": {"x": 1.5 + 1e-14}}, 1e-9) == []
    assert len(metric_mismatches(rec, {"status": "ok", "rms": [0.2 * (1 + 2e-6), 0.07], "nested": {"x": 1.5}},
                                 1e-9)) == 1
    assert len(metric_mismatches(rec, {"status": "diverged", "rms": [0.2, 0.07]}, 1e-9)) == 2
    a = {"q": np.linspace(-1.0, 1.0, 12).reshape(4, 3)}
    assert trajectory_mismatches(a, {"q": a["q"] + 1e-12}, 1e-9) == []
    assert len(trajectory_mismatches(a, {"q": a["q"] + 1e-8}, 1e-9)) == 1
    assert len(trajectory_mismatches(a, {}, 1e-9)) == 1
