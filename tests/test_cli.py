"""The CLI's JSON interface and its one-line errors (exit status 2, no traceback)."""

import json
import subprocess
import sys

import pytest

from app.cli import main


def test_run_json_has_the_specified_keys(capsys):
    """`l1arm run step --json` prints one JSON object with the documented keys."""
    assert main(["run", "step", "--json", "--set", "duration=6"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("scenario", "robot", "status", "diverged_at", "sim_time", "wall_time", "real_time_factor",
                "rms_error", "max_rms_error", "max_abs_u", "settling_time", "overshoot"):
        assert key in out
    assert out["status"] == "ok" and len(out["rms_error"]) == 3


def test_run_out_writes_trajectory_and_figure(tmp_path, capsys):
    """--out writes a CSV trajectory with a header and a PNG figure."""
    assert main(["run", "sinusoid", "--set", "duration=1", "--out", str(tmp_path), "--json"]) == 0
    csv = (tmp_path / "sinusoid.csv").read_text().splitlines()
    assert csv[0].startswith("t,q1,q2,q3,qd1") and len(csv) == 1001
    assert (tmp_path / "sinusoid.png").stat().st_size > 10_000
    import numpy as np

    data = np.load(tmp_path / "sinusoid.npz")
    assert data["q"].shape == (1000, 3) and np.allclose(data["t"][:2], [0.0, 0.001])


def test_critical_delay_json(capsys):
    """critical-delay brackets the boundary: bounded_max < unbounded_min, both within the bracket."""
    assert main(["critical-delay", "sinusoid", "--horizon", "8", "--resolution", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0.1 < out["bounded_max"] < out["unbounded_min"] < 0.5
    assert out["unbounded_min"] - out["bounded_max"] <= 0.02 + 1e-9


@pytest.mark.parametrize("argv,message", [
    (["run", "nope"], "unknown scenario 'nope'"),
    (["run", "step", "--set", "robot=r2d2"], "unknown robot 'r2d2'"),
    (["run", "step", "--set", "controller.gama=1"], "'controller.gama': unknown key"),
    (["run", "step", "--set", "controller.gamma=fast"], "expected a number, got 'fast'"),
    (["run", "step", "--set", "controller.gamma=-5"], "'controller.gamma': expected a finite number >= 0"),
    (["run", "step", "--set", "delay.seconds=-0.1"], "'delay.seconds': expected a number >= 0"),
    (["run", "step", "--set", "controller.zeta=0"], "'controller.zeta': expected a finite number > 0"),
    (["run", "step", "--set", "controller.type=mpc"], "expected one of l1 | l1-pc | mrac | slotine-li | computed-torque | pd | reference-system"),
    (["run", "step", "--set", "delay.applies_to=half"], "expected one of adaptive | total"),
    (["run", "step", "--set", "noise"], "expected KEY=VALUE"),
    (["critical-delay", "sinusoid", "--resolution", "0"], "--resolution: expected a finite number > 0"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
])
def test_bad_input_is_one_line_exit_2(argv, message, capsys):
    """Each bad input exits 2 with one line on stderr naming the thing and what is allowed."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err


def test_console_script_exit_status():
    """The installed entry point returns 2 on bad input, as a process."""
    proc = subprocess.run([sys.executable, "-m", "app.cli", "run", "nope"], capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.startswith("l1arm: error: unknown scenario")


def test_switching_out_writes_fig8_and_fig9(tmp_path, capsys):
    """`run switching --out` writes the Fig. 8 panels and the Fig. 9 3D path beside the trajectory."""
    assert main(["run", "switching", "--set", "duration=8", "--set", "sim.dt=0.001", "--out", str(tmp_path),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"switches", "ee_error_rms", "ee_error_max", "max_force"} <= set(out)
    for name in ("switching_fig8.png", "switching_fig9.png", "switching.csv"):
        assert (tmp_path / name).stat().st_size > 5_000
