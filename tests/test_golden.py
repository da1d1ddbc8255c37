"""The restructured app reproduces the runs recorded before it, bit for bit (tests/golden.py)."""

from __future__ import annotations

import json

import pytest

from tests.golden import CASES, GOLDEN_PATH, csv_digest, run_case

GOLDEN = json.loads(GOLDEN_PATH.read_text(encoding="utf-8"))


@pytest.mark.parametrize("case", sorted(CASES))
def test_run_matches_the_recorded_metrics_and_csv_bit_for_bit(case, tmp_path):
    """`l1arm run --json --out` gives exactly the recorded metrics (every float equal, not close) and
    a CSV whose recorded columns hash to the recorded SHA-256 (same seed, same trajectory)."""
    golden = GOLDEN[case]
    metrics, csv_path = run_case(golden["args"], tmp_path)
    assert metrics == golden["metrics"]
    _, digest = csv_digest(csv_path, golden["csv_columns"])
    assert digest == golden["csv_sha256"]
