"""l1arm sweep: results equal l1arm run per cell, --plan runs nothing, resume skips finished batches,
bad specs exit 2 with one line, the output folder holds the results and figures."""

from __future__ import annotations

import csv
import json

import pytest

from app.analysis import sweep_run
from app.analysis.experiments import DelaySearchArgs, find_critical_delay
from app.cli import main
from app.config import load_scenario

SPEC = """name: small
scenario: sinusoid
set: {duration: 0.3}
grid:
  controller.gamma: {logspace: [3, 5, 3]}
  controller.omega_c: [8, 12]
  controller.type: [l1, mrac]
metrics: [status, rms_error, max_rms_error, max_abs_u]
"""


def _spec(tmp_path, text=SPEC, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _sweep(capsys, *argv):
    assert main(["sweep", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def test_sweep_results_equal_l1arm_run_for_the_same_cells(tmp_path, capsys):
    """Every cell's status, RMS error and max |u| equal `l1arm run` with the cell's --set (1e-9)."""
    out = _sweep(capsys, _spec(tmp_path), "--workers", "1", "--json")
    assert out["cells"] == 12 and out["runs"] == 12 and out["scheduler"] is None and len(out["results"]) == 12
    assert 0.0 < out["simulated_seconds"] <= 12 * 0.3 + 1e-9  # the diverged mrac cells end early
    for row in out["results"][::3]:
        over = ["duration=0.3", f"controller.gamma={row['controller.gamma']}",
                f"controller.omega_c={row['controller.omega_c']}", f"controller.type={row['controller.type']}"]
        assert main(["run", "sinusoid", "--json"] + [a for o in over for a in ("--set", o)]) == 0
        alone = json.loads(capsys.readouterr().out)
        assert row["status"] == alone["status"]
        assert row["rms_error"] == pytest.approx(alone["rms_error"], rel=1e-9)
        assert row["max_abs_u"] == pytest.approx(alone["max_abs_u"], rel=1e-9)


def test_plan_runs_nothing(tmp_path, capsys, monkeypatch):
    """--plan prints cells, batches, runs and an estimate, and never calls the engine."""
    monkeypatch.setattr(sweep_run, "run_group", lambda *a, **k: pytest.fail("--plan ran a batch"))
    plan = _sweep(capsys, _spec(tmp_path), "--plan", "--json", "--out", str(tmp_path / "o"))
    assert plan["cells"] == 12 and plan["batches"] == 2 and plan["runs"] == 12 and plan["estimated_wall_time"] > 0
    assert not (tmp_path / "o").exists()
    assert main(["sweep", _spec(tmp_path), "--plan"]) == 0
    assert "12 cells in 2 batches" in capsys.readouterr().out


def test_out_folder_holds_csv_jsonl_spec_and_figures(tmp_path, capsys):
    """results.csv has one row per cell (axes, then metrics flattened), figures for the metrics."""
    out_dir = tmp_path / "out"
    _sweep(capsys, _spec(tmp_path), "--workers", "1", "--json", "--out", str(out_dir))
    with open(out_dir / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 12
    assert list(rows[0])[:8] == ["cell", "controller.gamma", "controller.omega_c", "controller.type", "status",
                                 "rms_error.q1", "rms_error.q2", "rms_error.q3"]
    assert len((out_dir / "results.jsonl").read_text().splitlines()) == 12
    assert "controller.gamma" in (out_dir / "spec.yaml").read_text()
    assert (out_dir / "max_rms_error.png").stat().st_size > 1000
    assert not [p for p in out_dir.iterdir() if p.name.startswith(".")]


def test_resume_after_an_interrupted_sweep_skips_finished_batches(tmp_path, capsys, monkeypatch):
    """Ctrl-C after the first batch keeps its rows; --resume runs only the rest; the results are the same."""
    spec = _spec(tmp_path)
    whole = _sweep(capsys, spec, "--workers", "1", "--json")["results"]
    real, calls = sweep_run.run_unit, []

    def interrupted(*args):
        calls.append(args[0])
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(sweep_run, "run_unit", interrupted)
    out_dir = tmp_path / "out"
    assert main(["sweep", spec, "--workers", "1", "--out", str(out_dir)]) == 130
    assert len((out_dir / "results.jsonl").read_text().splitlines()) == 6
    capsys.readouterr()
    calls.clear()
    monkeypatch.setattr(sweep_run, "run_unit", lambda *a: (calls.append(a[0]), real(*a))[1])
    resumed = _sweep(capsys, spec, "--workers", "1", "--json", "--out", str(out_dir), "--resume")
    assert calls == [1] and resumed["skipped_batches"] == 1
    assert resumed["results"] == whole
    assert main(["sweep", spec, "--workers", "1", "--out", str(out_dir)]) == 2  # no --resume: refused
    assert "give --resume" in capsys.readouterr().err


def test_two_workers_give_the_results_of_one(tmp_path, capsys):
    """Units run in two processes give exactly the rows of one process."""
    spec = _spec(tmp_path)
    one = _sweep(capsys, spec, "--workers", "1", "--json")
    two = _sweep(capsys, spec, "--workers", "2", "--json")
    assert two["workers"] == 2 and two["results"] == one["results"]


def test_critical_delay_per_horizon_equals_find_critical_delay(tmp_path, capsys):
    """critical_delay: {horizons: [...]} reports each horizon's bounded maximum, as l1arm critical-delay."""
    text = ("name: cd\nscenario: sinusoid\nset: {duration: 1}\ngrid:\n  controller.omega_c: [12]\n"
            "metrics: [status, critical_delay]\ncritical_delay: {horizons: [0.5, 1], resolution: 0.01, max: 0.4}\n")
    row, = _sweep(capsys, _spec(tmp_path, text), "--workers", "1", "--json")["results"]
    sc = load_scenario("sinusoid", ["duration=1"])
    for h in (0.5, 1.0):
        expected = find_critical_delay(sc, DelaySearchArgs(h, 0.01, 0.4)).bounded_max
        assert row["critical_delay"][format(h, "g")] == pytest.approx(expected, abs=1e-9)


BAD = [
    ("name: x\nscenario: sinusoid\ngrid: {controller.gamma: []}\n", "key 'grid.controller.gamma': expected at least one"),
    ("name: x\nscenario: sinusoid\ngrid: {controller.gama: [1]}\n", "key 'grid.controller.gama': unknown key"),
    ("name: x\nscenario: sinusoid\ngrid: {controller.gamma: [-1]}\n", "key 'grid.controller.gamma': expected"),
    ("name: x\nscenario: sinusoid\ngrid: {a: 1}\nbogus: 1\n", "key 'bogus': unknown key; allowed here"),
    ("name: x\nscenario: sinusoid\n", "key 'grid': missing key"),
    ("name: x\nscenario: nope\ngrid: {seed: [1]}\n", "unknown scenario 'nope'"),
    ("name: x\nscenario: sinusoid\ngrid: {seed: {logspace: [1, 2]}}\n", "expected logspace: [start, stop, count]"),
    ("name: x\nscenario: sinusoid\ngrid: {seed: {range: [1, 2, 3]}}\n", "expected a list of values, {logspace"),
    ("name: x\nscenario: sinusoid\ngrid: {seed: [1]}\nmetrics: [speed]\n", "key 'metrics': expected names among"),
    ("name: x\nscenario: sinusoid\ngrid: {seed: [1]}\nmetrics: [critical_delay]\ncritical_delay: {horizon: 1, max: 2}\n",
     "key 'critical_delay.max': expected a delay no longer than the horizon"),
    ("name: x\nscenario: sinusoid\ngrid: {seed: [1]}\ncritical_delay: {horizon: 1}\n",
     "key 'critical_delay': given, but critical_delay is not among the metrics"),
    ("name: x\nscenario: sinusoid\nset: {duration: 0.1}\ngrid: {robot.armature: [[1, 2]]}\n",
     "key 'grid.robot.armature': expected one number >= 0 or 3 of them"),
    ("name: x\nscenario: sinusoid\ngrid: {seed: [1]}\nset: [1]\n", "key 'set': expected a mapping"),
    ("- 1\n", "key '<top>': expected a mapping"),
]


@pytest.mark.parametrize("text,message", BAD, ids=[m for _, m in BAD])
def test_bad_specs_exit_2_with_one_line(tmp_path, capsys, monkeypatch, text, message):
    """Each bad spec is one line on stderr naming the key, exit 2, and no run starts."""
    monkeypatch.setattr(sweep_run, "run_group", lambda *a, **k: pytest.fail("a run started"))
    assert main(["sweep", _spec(tmp_path, text)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("l1arm: error: ") and err.count("\n") == 1 and message in err, err


def test_set_of_an_axis_and_workers_are_refused(tmp_path, capsys):
    """--set of a grid axis and --workers 0 are one-line errors."""
    assert main(["sweep", _spec(tmp_path), "--set", "controller.omega_c=3"]) == 2
    assert "is an axis of the sweep's grid" in capsys.readouterr().err
    assert main(["sweep", _spec(tmp_path), "--workers", "0"]) == 2
    assert "--workers: expected an integer >= 1" in capsys.readouterr().err


def test_scheduler_on_a_local_dask_cluster_gives_the_results_of_one_process(tmp_path, capsys):
    """--scheduler tcp://127.0.0.1:PORT (a LocalCluster, one worker process) gives exactly the local rows."""
    from distributed import LocalCluster

    spec = _spec(tmp_path)
    local = _sweep(capsys, spec, "--workers", "1", "--json")
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        remote = _sweep(capsys, spec, "--scheduler", cluster.scheduler_address, "--json")
    assert remote["scheduler"] == cluster.scheduler_address and remote["workers"] == 1
    assert remote["results"] == local["results"]


@pytest.mark.parametrize("argv,message", [
    (["--scheduler", "127.0.0.1:8786"], "--scheduler: expected tcp://HOST:PORT, got '127.0.0.1:8786'"),
    (["--scheduler", "tcp://host:99999"], "--scheduler: expected tcp://HOST:PORT"),
    (["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "give --workers or --scheduler"),
])
def test_bad_scheduler_arguments_exit_2(tmp_path, capsys, argv, message):
    """A malformed address, or --workers with --scheduler, is a one-line error before anything connects."""
    assert main(["sweep", _spec(tmp_path), *argv]) == 2
    assert message in capsys.readouterr().err


def test_each_cell_is_the_scenario_its_overrides_load(tmp_path):
    """A cell's scenario (the base read once, only the touched sections rebuilt) equals load_scenario with
    the cell's --set, for section keys and for whole-scenario keys (duration, robot.payload) alike."""
    from app.analysis.sweep_spec import load_spec

    spec = load_spec(_spec(tmp_path, "name: x\nscenario: sinusoid\nset: {duration: 0.3}\ngrid:\n"
                                     "  controller.gamma: [1e3, 1.0e4]\n  delay.seconds: [0, 0.01]\n"
                                     "  robot.payload: [1.0, 1.25]\n"))
    plain = load_spec(_spec(tmp_path, SPEC, "plain.yaml"))
    for cell in spec.cells() + plain.cells():
        sets = ["duration=0.3"] + [f"{k}={v}" for k, v in cell.values.items()]
        assert cell.scenario == load_scenario("sinusoid", sets)


def test_the_base_scenario_is_read_once_per_sweep(tmp_path, monkeypatch):
    """Building every cell of a 12-cell grid reads and parses the scenario YAML once, not per cell."""
    from app.analysis.sweep_spec import load_spec
    from app.config import scenario

    reads = []
    real = scenario.read_yaml_file
    monkeypatch.setattr(scenario, "read_yaml_file", lambda path: reads.append(path) or real(path))
    assert len(load_spec(_spec(tmp_path)).cells()) == 12
    assert len(reads) == 1
