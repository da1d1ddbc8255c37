"""Child processes die with their parent: a sweep's pool workers and the dashboard's margin worker
survive neither SIGTERM nor SIGKILL of the command; a killed pool worker is one line saying --resume.

Each command runs in its own session (its process group is its pid), so that what it started can
be found after it is gone, re-parented or not. The waits below are guards against a hang, not
speed thresholds.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time

import psutil
import pytest

SPEC = """name: long
scenario: sinusoid
set: {duration: 60}
grid:
  controller.gamma: {logspace: [3, 5, 4]}
  controller.type: [l1, mrac, pd, l1-pc]
"""
SEARCHING_RSS = 90 << 20  # [bytes] a margin worker that has imported the simulation (~130 MB)
GUARD_S = 120.0  # [s] the longest a step below may take before the test fails instead of hanging


def _group(pgid: int) -> list[psutil.Process]:
    out = []
    for p in psutil.process_iter():
        try:
            if os.getpgid(p.pid) == pgid and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except (ProcessLookupError, psutil.NoSuchProcess):
            continue
    return out


def _wait_for(predicate, what: str):
    end = time.monotonic() + GUARD_S
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.2)
    pytest.fail(f"gave up waiting for {what}")


def _start(args: list[str], **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "app.cli", *args], start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _pool_workers(proc: subprocess.Popen) -> list[psutil.Process]:
    kids = psutil.Process(proc.pid).children(recursive=True)
    return [k for k in kids if "resource_tracker" not in " ".join(k.cmdline())]


def _kill_and_check_no_descendant_survives(proc: subprocess.Popen, sig: int) -> None:
    os.kill(proc.pid, sig)
    proc.communicate(timeout=GUARD_S)
    survivors = _wait_for(lambda: _group(proc.pid) == [] or None, "the command's processes to end")
    assert survivors is True


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_killed_sweep_leaves_no_pool_worker(tmp_path, sig):
    """After SIGTERM or SIGKILL of `l1arm sweep --workers 2`, no process of its group is left."""
    spec = tmp_path / "long.yaml"
    spec.write_text(SPEC)
    proc = _start(["sweep", str(spec), "--workers", "2", "--out", str(tmp_path / "o")])
    _wait_for(lambda: len(_pool_workers(proc)) >= 2, "two pool workers")
    _kill_and_check_no_descendant_survives(proc, sig)
    if sig == signal.SIGTERM:
        assert proc.returncode == 128 + signal.SIGTERM


def test_a_pool_worker_killed_is_one_line_naming_resume(tmp_path):
    """SIGKILL of one pool worker ends the sweep with exit 2 and one line that says --resume continues."""
    spec = tmp_path / "long.yaml"
    spec.write_text(SPEC)
    proc = _start(["sweep", str(spec), "--workers", "2", "--out", str(tmp_path / "o")])
    workers = _wait_for(lambda: _pool_workers(proc) if len(_pool_workers(proc)) >= 2 else None, "two pool workers")
    workers[0].kill()
    _, err = proc.communicate(timeout=GUARD_S)
    lines = [line for line in err.splitlines() if line.startswith("l1arm")]
    assert proc.returncode == 2 and "Traceback" not in err
    assert len(lines) == 1 and "worker process died" in lines[0] and "--resume" in lines[0]
    _wait_for(lambda: _group(proc.pid) == [] or None, "the other worker to end")


def _searching(p: psutil.Process) -> bool:
    """Past its imports (a spawned child whose parent dies while it starts ends by itself)."""
    try:
        return p.memory_info().rss > SEARCHING_RSS and "resource_tracker" not in " ".join(p.cmdline())
    except psutil.NoSuchProcess:
        return False


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_killed_dashboard_leaves_no_margin_worker(sig):
    """After SIGTERM or SIGKILL of `l1arm dashboard`, its margin worker (searching at start-up) is gone too."""
    proc = _start(["dashboard", "--port", str(_free_port()), "--test-mode"])
    _wait_for(lambda: any(_searching(k) for k in psutil.Process(proc.pid).children(recursive=True)),
              "the margin worker to search")
    _kill_and_check_no_descendant_survives(proc, sig)
