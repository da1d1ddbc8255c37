"""Hardening, round 2 (issue 20): nothing hangs, damaged input and a full disk are one line (exit 2),
files get the umask's mode, axis values are numbers as a person means them, and --workers is capped."""

from __future__ import annotations

import errno
import json
import os
import socket
import stat
import threading

import pytest

from app import cli
from app.analysis import scheduler
from app.cli import main
from app.dashboard.origin import OriginPolicy, interface_names
from app.outputs import atomic

SPEC = "name: s\nscenario: sinusoid\nset: {duration: 0.05}\ngrid:\n  controller.gamma: [1e3, 1e4]\n"


def _one_line(capsys, *argv) -> str:
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    return err


def test_special_files_are_refused_as_a_sweep_spec(tmp_path, capsys):
    """/dev/zero and a FIFO named f.yaml are one line (a regular file is expected), not a read without bound."""
    fifo = tmp_path / "f.yaml"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo)):
        assert "expected a regular file" in _one_line(capsys, "sweep", path, "--plan")


def test_workers_are_capped_at_the_cores_and_the_batches(tmp_path, capsys):
    """--workers 99999999999999999999 is accepted, capped at min(cores, batches), and a note says so."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC)
    assert main(["sweep", str(spec), "--plan", "--json", "--workers", "99999999999999999999"]) == 0
    captured = capsys.readouterr()
    plan = json.loads(captured.out)
    assert plan["workers"] == min(os.cpu_count() or 1, plan["batches"])
    assert f"using {plan['workers']}" in captured.err


def test_axis_values_written_1e7_are_numbers(tmp_path, capsys):
    """An axis list [1e3, 1.0e4] (strings to YAML 1.1) runs with numbers and stores numbers."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC.replace("[1e3, 1e4]", "[1e3, 1.0e4]"))
    assert main(["sweep", str(spec), "--json", "--workers", "1"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    assert [r["controller.gamma"] for r in rows] == [1e3, 1e4]


def test_a_logspace_beyond_floats_is_one_line_without_a_warning(tmp_path, capsys, recwarn):
    """{logspace: [1, 400, 3]} is refused naming the key, and numpy warns nothing."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC.replace("[1e3, 1e4]", "{logspace: [1, 400, 3]}"))
    assert "grid.controller.gamma.logspace" in _one_line(capsys, "sweep", str(spec), "--plan")
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_resume_drops_rows_that_are_not_in_the_grid(tmp_path, capsys):
    """A results.jsonl row of no cell of the grid (or without an axis key) is not kept by --resume."""
    spec, out = tmp_path / "s.yaml", tmp_path / "o"
    spec.write_text(SPEC)
    assert main(["sweep", str(spec), "--workers", "1", "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    lines = (out / "results.jsonl").read_text().splitlines()
    stray = [json.dumps({"cell": 7, "controller.gamma": 5.0}), json.dumps({"cell": 1, "status": "ok"})]
    (out / "results.jsonl").write_text("\n".join(lines[:1] + stray) + "\n")
    assert main(["sweep", str(spec), "--workers", "1", "--out", str(out), "--json", "--resume"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    assert [r["cell"] for r in rows] == [0, 1] and all("controller.gamma" in r for r in rows)


def test_a_full_disk_is_one_line(tmp_path, capsys, monkeypatch):
    """ENOSPC while writing `l1arm run --out` files is one line naming the file, exit 2."""
    def full(fd, mode):
        os.close(fd)
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(atomic.os, "fdopen", full)
    err = _one_line(capsys, "run", "step", "--set", "duration=0.05", "--out", str(tmp_path / "o"))
    assert "No space left on device" in err and "cannot write" in err


def test_output_files_get_the_umask_mode(tmp_path):
    """A file written whole has the mode open() would give it (0o666 less the umask), not mkstemp's 0o600."""
    path = atomic.write_text_atomic(tmp_path / "x.txt", "x")
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~atomic._umask()


def test_ctrl_c_while_commands_import_is_one_line_and_130(capsys, monkeypatch):
    """A KeyboardInterrupt raised while the commands are imported is caught: one line, exit 130."""
    def interrupted(name):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli.importlib, "import_module", interrupted)
    assert main(["run", "step"]) == cli.EXIT_INTERRUPTED
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_a_closed_stdout_is_no_traceback(capsys, monkeypatch):
    """When the reader of stdout went away (`| head`), the command ends with 141 and no traceback."""
    def closed(args):
        raise BrokenPipeError(errno.EPIPE, "Broken pipe")

    fd = os.dup(1)
    try:
        monkeypatch.setattr("app.commands.run.main", closed)
        assert main(["run", "step"]) == cli.EXIT_BROKEN_PIPE
    finally:
        os.dup2(fd, 1)
        os.close(fd)


@pytest.mark.parametrize("answer", [b"", b"HTTP/1.0 400 Bad request\r\n\r\n"])
def test_a_scheduler_that_is_not_dask_is_one_line_naming_it(capsys, monkeypatch, tmp_path, answer):
    """An address that accepts and never answers, or answers HTTP, is one line naming it (no hang)."""
    monkeypatch.setattr(scheduler, "HANDSHAKE_TIMEOUT_S", 0.5)
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    held = []

    def accept():
        conn, _ = server.accept()
        held.append(conn)
        if answer:
            conn.sendall(answer)

    threading.Thread(target=accept, daemon=True).start()
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC)
    try:
        err = _one_line(capsys, "sweep", str(spec), "--scheduler", f"tcp://127.0.0.1:{port}")
    finally:
        server.close()
        for c in held:
            c.close()
    assert f"tcp://127.0.0.1:{port}" in err and "Dask" in err


def test_a_wildcard_bind_accepts_only_this_machines_names():
    """With --host 0.0.0.0 a Host of another name (DNS rebinding) is refused; interface addresses, localhost
    and --allow-host names are accepted."""
    policy = OriginPolicy("0.0.0.0", allowed_hosts=("arm.lab",))
    assert "does not name" in policy.refusal("evil.example:8080", "http://evil.example:8080", 8080)
    for name in ("localhost", "127.0.0.1", "arm.lab", *interface_names()):
        assert policy.refusal(f"{name}:8080", f"http://{name}:8080", 8080) is None


def test_a_damaged_margin_map_is_one_line_naming_the_file(tmp_path, capsys):
    """--margin-map with results.csv cut mid-row, or binary, is one line naming the file (and the row), exit 2."""
    cut, binary = tmp_path / "cut", tmp_path / "bin"
    for d in (cut, binary):
        d.mkdir()
    (cut / "results.csv").write_text("cell,controller.gamma,controller.omega_c,critical_delay\n0,1000.0,8,0.2\n1,1e4")
    (binary / "results.csv").write_bytes(b"cell,controller.gamma\n\xff\xfe\x00\x81")
    assert "row 2" in _one_line(capsys, "dashboard", "--margin-map", str(cut))
    assert "results.csv" in _one_line(capsys, "dashboard", "--margin-map", str(binary))


def test_a_cluster_without_workers_is_said_and_given_up(tmp_path, capsys):
    """A Dask cluster with no worker: the progress line says so, and after --wait-for-workers S one line, exit 2."""
    from distributed import LocalCluster

    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC)
    with LocalCluster(n_workers=0, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
        rc = main(["sweep", str(spec), "--scheduler", cluster.scheduler_address, "--wait-for-workers", "2"])
    err = capsys.readouterr().err
    assert rc == 2 and "the cluster has no workers" in err
    assert [line for line in err.splitlines() if line.startswith("l1arm: error:")][0].count("no workers for") == 1
