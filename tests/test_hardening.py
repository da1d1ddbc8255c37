"""Regression tests of the CLI's hardening (issue 11): bounded runs, files only inside --out, errors
that quote at most ~80 characters of untrusted content, one-line errors instead of tracebacks,
whole files on interruption, valid critical-delay answers, a stated seed range."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.cli import main
from app.config import load_scenario
from app.errors import ScenarioError
from app.outputs.atomic import safe_stem, write_atomic
from app.sim import make_simulation


def _run_cli(capsys, *argv) -> tuple[int, str, str]:
    rc = main(list(argv))
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


@pytest.fixture
def no_period_runs(monkeypatch):
    """Any control period stepped fails the test: what is refused must be refused before a run starts
    (checked by what runs, not by how long it took)."""
    from app.sim.engine import BatchSimulation
    from app.sim.simulation import Simulation

    def ran(*_args, **_kwargs):
        raise AssertionError("a control period ran: the input was not refused before the run")

    monkeypatch.setattr(BatchSimulation, "step", ran)
    monkeypatch.setattr(Simulation, "step", ran)


@pytest.fixture
def yaml_never_parsed(monkeypatch):
    """Parsing any YAML fails the test (for what must be refused before parsing)."""
    import yaml

    def parsed(*_args, **_kwargs):
        raise AssertionError("the YAML was parsed: the input was not refused before parsing")

    monkeypatch.setattr(yaml, "load", parsed)


def _one_line_error(capsys, *argv) -> str:
    rc, _, err = _run_cli(capsys, *argv)
    assert rc == 2 and err.startswith("l1arm: error: ") and err.count("\n") == 1, err
    return err


# -- 2. run size -------------------------------------------------------------------------------
def test_run_over_the_memory_budget_is_refused_before_it_starts(capsys, no_period_runs):
    """duration=1e9 is refused before any period runs (no allocation), naming the key and the budget."""
    err = _one_line_error(capsys, "run", "sinusoid", "--set", "duration=1e9")
    assert "duration" in err and "GiB budget" in err


def test_delay_longer_than_the_run_is_refused(capsys):
    err = _one_line_error(capsys, "run", "sinusoid", "--set", "delay.seconds=1e6")
    assert "delay.seconds" in err and "no longer than the run" in err


def test_runs_that_need_no_trajectory_record_none():
    """run(record=False) keeps no per-period arrays and ends with the same status and time."""
    sc = load_scenario("sinusoid", ["duration=1", "delay.seconds=0.3"])
    full = make_simulation(sc).run()
    bare = make_simulation(sc).run(record_trajectory=False)
    assert bare.q.shape == (0, 3) and len(full.t) > 0
    assert (bare.status, bare.sim_time) == (full.status, full.sim_time)


# -- 3. output names -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["/abs/elsewhere", "../../x", "", "..", ".hidden", "a/b\\c:d"])
def test_output_name_stays_inside_out_dir(name, tmp_path, capsys):
    """Whatever the scenario's name, every file lands directly inside --out with a safe, non-empty stem."""
    path = tmp_path / "sc.yaml"
    path.write_text(f"name: {json.dumps(name)}\nduration: 0.05\nreference: {{type: sinusoid}}\n", encoding="utf-8")
    out = tmp_path / "out"
    rc, stdout, _ = _run_cli(capsys, "run", str(path), "--out", str(out), "--json")
    assert rc == 0
    files = [Path(f) for f in json.loads(stdout)["files"]]
    assert len(files) == 3
    for f in files:
        assert f.resolve().parent == out.resolve() and f.exists()
        assert not f.name.startswith(".") and f.stem not in ("", ".png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "sc.yaml"]


def test_safe_stem_is_never_empty_or_a_path():
    for name in ["", "/", "../..", "\x00", "é" * 300]:
        stem = safe_stem(name)
        assert stem and "/" not in stem and not stem.startswith(".") and len(stem) <= 100


# -- 4. errors that echo untrusted content --------------------------------------------------------
def test_alias_bomb_is_refused_with_a_short_message(tmp_path, capsys):
    lines = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for k in range(1, 9):
        lines.append(f"{chr(97 + k)}: &{chr(97 + k)} [" + ",".join([f"*{chr(96 + k)}"] * 9) + "]")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    err = _one_line_error(capsys, "run", str(path))
    assert "aliases" in err and len(err) < 300


def test_symlinked_scenario_error_does_not_echo_the_target(tmp_path, capsys):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:SECRETHASH:1:0: {[ unbalanced\n", encoding="utf-8")
    link = tmp_path / "sc.yaml"
    link.symlink_to(secret)
    err = _one_line_error(capsys, "run", str(link))
    assert "SECRETHASH" not in err


def test_oversized_scenario_is_refused_before_parsing(tmp_path, capsys, yaml_never_parsed):
    path = tmp_path / "big.yaml"
    path.write_text("name: big\n" + "x: " + "a" * (20 << 20) + "\n", encoding="utf-8")
    err = _one_line_error(capsys, "run", str(path))
    assert "KiB" in err and len(err) < 300


@pytest.mark.parametrize("override", ["robot=" + "r" * 100_000, "controller.type=" + "t" * 100_000,
                                      "k" * 100_000 + "=1", "reference.type=" + "x" * 100_000])
def test_error_messages_quote_at_most_80_characters(override, capsys):
    err = _one_line_error(capsys, "run", "sinusoid", "--set", override)
    assert len(err) < 400


# -- 5. tracebacks where a one-line error belongs -------------------------------------------------
def test_zero_step_run_is_a_one_line_error(capsys):
    assert "duration" in _one_line_error(capsys, "run", "sinusoid", "--set", "duration=1e-9")


def test_huge_gamma_prints_in_human_output(capsys):
    """A run that ends non-finite prints — for its non-finite metrics instead of raising."""
    rc, out, _ = _run_cli(capsys, "run", "sinusoid", "--set", "controller.gamma=1e308", "--set", "duration=0.2")
    assert rc == 0 and "diverged" in out


@pytest.mark.parametrize("target", ["file", "/proc/x", "unwritable"])
def test_bad_out_is_refused_before_the_run(target, tmp_path, capsys, no_period_runs):
    if target == "file":
        out = tmp_path / "f"
        out.write_text("x")
    elif target == "unwritable":
        if os.geteuid() == 0:
            out = Path("/proc/self/l1arm-out")  # root may write anywhere else
        else:
            ro = tmp_path / "ro"
            ro.mkdir()
            ro.chmod(0o500)
            out = ro / "out"
    else:
        out = Path(target)
    err = _one_line_error(capsys, "run", "sinusoid", "--out", str(out))  # a 20 s run if not checked first
    assert "--out" in err


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\x00binary", "name: é\n".encode("utf-16"),
                                     "name: caf\xe9\n".encode("latin-1")], ids=["binary", "utf16", "latin1"])
def test_binary_or_non_utf8_scenario_is_a_one_line_error(content, tmp_path, capsys):
    path = tmp_path / "sc.yaml"
    path.write_bytes(content)
    assert "UTF-8" in _one_line_error(capsys, "run", str(path))


def test_deeply_nested_yaml_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "deep.yaml"
    path.write_text("name: " + "[" * 5000 + "]" * 5000 + "\n", encoding="utf-8")
    assert "nested deeper" in _one_line_error(capsys, "run", str(path))


def test_duplicate_keys_are_an_error_naming_the_key(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("name: a\nduration: 1\nduration: 2\nreference: {type: step}\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    assert info.value.key == "duration" and "duplicate" in str(info.value)


# -- 6. interrupted writes -----------------------------------------------------------------------
def test_interrupted_write_leaves_previous_file(tmp_path):
    """A write interrupted half-way leaves the previous file whole and no temporary file behind."""
    path = tmp_path / "report.md"
    path.write_text("previous report\n", encoding="utf-8")
    with pytest.raises(KeyboardInterrupt):
        with write_atomic(path) as fh:
            fh.write(b"half of a new")
            raise KeyboardInterrupt
    assert path.read_text(encoding="utf-8") == "previous report\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]


def test_sigint_during_run_exits_130_with_one_line(tmp_path):
    """Ctrl-C during `run --out` exits 130 with one line saying what was written; no partial file."""
    out = tmp_path / "out"
    # as from a terminal: Ctrl-C's default action (a job started in the background of a
    # non-interactive shell, e.g. `nohup ./.ci/run &`, inherits SIGINT ignored, and would keep it)
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "run", "sinusoid", "--set", "duration=60",
                             "--out", str(out)], stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 30
    while not out.exists() and time.time() < deadline:  # --out is checked (created) before the run
        time.sleep(0.05)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    assert err.count("\n") == 1 and "interrupted" in err
    assert list(out.iterdir()) == []


# -- 7. critical-delay answers --------------------------------------------------------------------
@pytest.mark.parametrize("args,key", [(["--horizon", "1e-9"], "--horizon"),
                                      (["--resolution", "1", "--max", "0.5"], "--resolution"),
                                      (["--max", "100"], "--max")])
def test_critical_delay_arguments_are_validated(args, key, capsys):
    assert key in _one_line_error(capsys, "critical-delay", "sinusoid", *args)


def test_critical_delay_unbounded_at_zero_is_null_in_json_and_said_in_words(capsys):
    base = ["critical-delay", "sinusoid", "--set", "sim.divergence_bound=1e-4", "--horizon", "0.5"]
    rc, out, _ = _run_cli(capsys, *base, "--json")
    assert rc == 0
    data = json.loads(out, parse_constant=lambda c: pytest.fail(f"invalid JSON constant {c}"))
    assert data["bounded_max"] is None and data["critical_delay"] is None and data["unbounded_min"] == 0.0
    rc, out, _ = _run_cli(capsys, *base)
    assert rc == 0 and "unbounded at every delay tried" in out and "nan" not in out


# -- 12. seeds -------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [-1, 2**64, 10**30])
def test_seed_outside_the_stated_range_is_refused(seed, capsys):
    assert "2**64 - 1" in _one_line_error(capsys, "run", "sinusoid", "--set", f"seed={seed}")


def test_largest_seed_is_accepted():
    assert load_scenario("sinusoid", [f"seed={2**64 - 1}"]).seed == 2**64 - 1
