"""`l1arm compare`: one run per controller type, each row the same as `l1arm run --json` for that type."""

import csv
import json
import math

import numpy as np
import pytest

from app.cli import main
from controllers import CONTROLLER_TYPES

#: what differs between two runs of the same scenario: the clock
TIMING = {"wall_time", "real_time_factor"}


def _assert_same(a, b, where="row"):
    if isinstance(a, dict):
        assert set(a) == set(b), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{where}[{k}]")
    elif isinstance(a, float) and not isinstance(b, (str, type(None))):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=0.0), (where, a, b)
    else:
        assert a == b, where


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_each_row_equals_run_json_for_that_controller(capsys):
    """Every default controller's row is `l1arm run --json --set controller.type=X` plus u_total_rate_rms;
    a controller.type the user sets is replaced."""
    out = _json(capsys, ["compare", "sinusoid", "--set", "duration=2", "--set", "controller.type=pd", "--json"])
    assert out["scenario"] == "sinusoid"
    assert [r["controller"] for r in out["controllers"]] == list(CONTROLLER_TYPES)
    for row in out["controllers"]:
        alone = _json(capsys, ["run", "sinusoid", "--json", "--set", "duration=2",
                               "--set", f"controller.type={row['controller']}"])
        rate = row.pop("u_total_rate_rms")
        assert len(rate) == 3
        _assert_same({k: v for k, v in row.items() if k not in TIMING},
                     {k: v for k, v in alone.items() if k not in TIMING}, row["controller"])


def test_smoothness_is_the_rms_of_the_finite_difference_of_u_total(tmp_path, capsys):
    """u_total_rate_rms equals RMS((u_T[k+1] − u_T[k]) / dt) computed from `l1arm run --out`'s NPZ."""
    out = _json(capsys, ["compare", "sinusoid", "--set", "duration=2", "--controllers", "l1,pd", "--json"])
    for row in out["controllers"]:
        run_dir = tmp_path / row["controller"]
        assert main(["run", "sinusoid", "--set", "duration=2", "--set", f"controller.type={row['controller']}",
                     "--out", str(run_dir), "--json"]) == 0
        capsys.readouterr()
        data = np.load(run_dir / "sinusoid.npz")
        u, t = data["u_total"], data["t"]
        dt = t[1] - t[0]
        expected = [math.sqrt(sum(((u[k + 1, j] - u[k, j]) / dt) ** 2 for k in range(len(u) - 1)) / (len(u) - 1))
                    for j in range(u.shape[1])]
        np.testing.assert_allclose(row["u_total_rate_rms"], expected, rtol=1e-9)


@pytest.mark.parametrize("names,bad", [("l1,slotine", "'slotine'"), ("l1,,pd", "''"), ("PD", "'PD'")])
def test_unknown_controller_is_one_line_exit_2(capsys, names, bad):
    """An unknown --controllers entry: exit 2, one line naming it and every allowed controller."""
    assert main(["compare", "sinusoid", "--controllers", names]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1
    assert lines[0] == (f"l1arm: error: --controllers: unknown controller {bad}: expected a comma-separated list "
                        "of l1, l1-pc, mrac, slotine-li, computed-torque, pd, reference-system")


def test_controller_given_twice_is_exit_2(capsys):
    """The same controller twice in --controllers is a one-line error, not two identical rows."""
    assert main(["compare", "sinusoid", "--controllers", "l1,pd,l1"]) == 2
    assert capsys.readouterr().err == "l1arm: error: --controllers: expected each controller once, got 'l1' twice\n"


def test_out_writes_exactly_the_csv_and_the_figure(tmp_path, capsys):
    """--out writes compare.csv (one row per controller, metrics flattened) and compare.png, nothing else."""
    out_dir = tmp_path / "cmp"
    out = _json(capsys, ["compare", "sinusoid", "--set", "duration=1", "--controllers", "l1,mrac,pd",
                         "--out", str(out_dir), "--json"])
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["cmp", "compare.csv", "compare.png"]
    assert (out_dir / "compare.png").stat().st_size > 10_000
    with open(out_dir / "compare.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["controller"] for r in rows] == ["l1", "mrac", "pd"]
    for row, entry in zip(rows, out["controllers"]):
        for j in range(3):
            assert float(row[f"rms_error.q{j + 1}"]) == entry["rms_error"][j]
            assert float(row[f"u_total_rate_rms.q{j + 1}"]) == entry["u_total_rate_rms"][j]
        assert row["status"] == entry["status"] and float(row["delay.seconds"]) == 0.0


def test_step_scenario_rows_have_settling_times(capsys):
    """A step scenario's rows carry finite settling times, the same as `l1arm run --json`'s, and the table
    shows them."""
    argv = ["step", "--set", "duration=5"]
    out = _json(capsys, ["compare", *argv, "--controllers", "l1,reference-system", "--json"])
    for row in out["controllers"]:
        assert len(row["settling_time"]) == 3 and 0.0 < row["max_settling_time"] < 5.0
    alone = _json(capsys, ["run", *argv, "--json"])
    assert out["controllers"][0]["settling_time"] == pytest.approx(alone["settling_time"], rel=1e-9)
    assert main(["compare", *argv, "--controllers", "l1,reference-system"]) == 0
    table = capsys.readouterr().out.splitlines()
    assert "2 % settling [s]" in table[1] and table[4].startswith("l1 ") and len(table) == 6
    assert f"{out['controllers'][0]['max_settling_time']:.3f}" in table[4]
