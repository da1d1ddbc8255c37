"""The dashboard with a real headless viser server and websocket clients (no browser)."""

import math

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from tests.viser_client import ViserTestClient, wait_for


def test_binds_loopback_and_reports_its_port(dash):
    """The server listens on 127.0.0.1 and the URL names the port it really serves."""
    assert dash.url == f"http://127.0.0.1:{dash.port}"
    assert dash.server.get_host() == "127.0.0.1"


def test_scene_and_panel_arrive(dash):
    """A client receives the arm's meshes, the wrist gizmo, the panel's sliders and the uPlot charts."""
    c = ViserTestClient(dash.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        types = {m.get("type") for m in c.messages}
        names = {m.get("name", "") for m in c.messages}
        assert any(n.startswith("/robot/visual") for n in names)
        assert "/wrist_target" in names and "/floor" in names
        assert {"GuiSliderMessage", "GuiDropdownMessage", "GuiButtonMessage", "GuiUplotMessage"} <= types
        labels = {m.get("props", {}).get("label") for m in c.messages}
        assert {"log10 Γ", "ωc [rad/s]", "Delay [ms]", "F_cr [N]", "Speed"} <= labels
    finally:
        c.close()


def test_slider_changes_the_simulation_parameter(dash):
    """Moving the Γ slider to 6 makes the running controller's Γ 1e6, without a restart."""
    c = ViserTestClient(dash.port)
    try:
        t_before = dash.loop.sim.t
        sim_before = dash.loop.sim
        c.set_gui("log10 Γ", 6.0)
        assert wait_for(lambda: dash.loop.sim.config.gamma == pytest.approx(1e6))
        assert wait_for(lambda: dash.loop.sim.t > t_before) and dash.loop.sim is sim_before  # the run went on
        c.set_gui("Delay [ms]", 150.0)
        assert wait_for(lambda: dash.loop.sim.delay_steps == 150)
    finally:
        c.close()


def test_out_of_range_values_are_clamped_and_non_finite_refused(dash):
    """Γ exponent 12 is clamped to 7 (and the widget corrected); NaN and text are refused."""
    c = ViserTestClient(dash.port)
    try:
        uuid = c.gui_uuid("log10 Γ")
        c.set_gui("log10 Γ", 12.0)
        assert wait_for(lambda: dash.loop.sim.config.gamma == pytest.approx(1e7))
        c.until(lambda m: m.get("type") == "GuiUpdateMessage" and m.get("uuid") == uuid
                and m["updates"].get("value") == 7.0)
        c.set_gui("Delay [ms]", -50.0)
        assert wait_for(lambda: dash.loop.settings.delay_ms == 0.0)
        refused = dash.panel.refused
        c.set_gui("ωc [rad/s]", math.nan)
        assert wait_for(lambda: dash.panel.refused == refused + 1)
        c.set_gui("ωc [rad/s]", "fast")  # viser itself fails to convert this; nothing reaches the simulation
        c.pump(0.3)
        assert dash.loop.sim.config.omega_c == 12.0
        c.set_gui("Robot", "../../etc/passwd.urdf")
        assert wait_for(lambda: dash.panel.refused == refused + 2)
        assert dash.loop.settings.robot == "paper-arm"
    finally:
        c.close()


def test_divergence_pauses_notifies_and_reset_recovers(dash):
    """A delay far past the critical one pauses the run, notifies the client; Reset resumes from the start."""
    c = ViserTestClient(dash.port)
    try:
        c.set_gui("Task", "trajectory tracking: sinusoid")
        assert wait_for(lambda: dash.loop.settings.mode == "sinusoid")
        c.set_gui("Speed", "×4")
        c.set_gui("Delay [ms]", 400.0)
        assert wait_for(lambda: bool(dash.loop.halted_reason), timeout=30)
        assert "diverged" in dash.loop.halted_reason
        c.until(lambda m: m.get("type") == "NotificationShowMessage" and "diverged" in str(m), timeout=5)
        t_halt = dash.loop.sim.t
        c.pump(0.5)
        assert dash.loop.sim.t == t_halt and np.all(np.isfinite(dash.loop.good.q_pin))
        c.set_gui("Delay [ms]", 0.0)
        assert wait_for(lambda: dash.loop.settings.delay_ms == 0.0)  # two callbacks: their order is not kept
        c.click("Reset")
        assert wait_for(lambda: not dash.loop.halted_reason and dash.loop.sim.t > 0.2, timeout=10)
        assert dash.loop.sim.delay_steps == 0
    finally:
        c.close()


def test_exception_in_simulation_thread_is_reported_and_server_keeps_serving(dash, monkeypatch):
    """If a step raises, the loop pauses with the message; new clients still connect; Reset rebuilds."""
    def boom():
        raise RuntimeError("injected failure")
    monkeypatch.setattr(dash.loop.sim, "step", boom)
    assert wait_for(lambda: "injected failure" in dash.loop.halted_reason)
    c = ViserTestClient(dash.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.click("Reset")
        assert wait_for(lambda: not dash.loop.halted_reason and dash.loop.sim.t > 0.1)
    finally:
        c.close()


def test_two_clients_drive_one_simulation(dash):
    """Two clients see one simulation: a change by one reaches the simulation and the other's widget."""
    a, b = ViserTestClient(dash.port), ViserTestClient(dash.port)
    try:
        b.until(lambda m: m.get("type") == "ReplayDoneMessage")
        uuid = b.gui_uuid("ωc [rad/s]")
        a.set_gui("ωc [rad/s]", 8.0)
        assert wait_for(lambda: dash.loop.sim.config.omega_c == 8.0)
        b.until(lambda m: m.get("type") == "GuiUpdateMessage" and m.get("uuid") == uuid
                and m["updates"].get("value") == 8.0)
        b.set_gui("F_cr [N]", 0.2)
        assert wait_for(lambda: dash.loop.sim.supervisor.f_cr == 0.2)
    finally:
        a.close()
        b.close()


def test_wrist_drag_message_moves_the_target_and_the_arm_follows(dash):
    """A transform-control update moves the wrist; the supervisor switches to following and the arm moves to it."""
    c = ViserTestClient(dash.port)
    try:
        assert wait_for(lambda: dash.loop.sim.mode == "static", timeout=15)
        p0 = dash.loop.sim.ee_position
        target = p0 + np.array([0.0, 0.06, 0.03])
        c.send({"type": "TransformControlsUpdateMessage", "name": "/wrist_target", "wxyz": (1.0, 0.0, 0.0, 0.0),
                "position": tuple(target.tolist()), "owner": ""})
        assert wait_for(lambda: np.allclose(dash.loop.sim.wrist_position(), target))
        assert wait_for(lambda: any(w.to_mode == "follow" for w in dash.loop.sim.supervisor.log), timeout=5)
        assert wait_for(lambda: np.linalg.norm(dash.loop.sim.ee_position - target) < 0.02, timeout=15)
    finally:
        c.close()


def test_the_status_reports_the_measured_real_time_factor(dash):
    """With a client attached the status line gives the real-time factor the loop measures over its last
    second, and the "cannot keep up" line appears exactly when the loop is behind (the factor itself depends
    on free CPU: `l1arm bench`; keeping time on a controlled clock: tests/test_dashboard_timing.py)."""
    c = ViserTestClient(dash.port)
    try:
        c.pump(1.5)
        loop = dash.loop

        def consistent() -> bool:
            text = dash.panel.status.content
            return (f"measured ×{loop.real_time_factor * loop.settings.speed:.2f}" in text
                    and ("cannot keep up" in text) == loop.behind)

        assert wait_for(consistent, timeout=10, interval=0.02)
    finally:
        c.close()


def test_wrist_dragged_far_away_is_clamped_to_the_workspace_box(dash):
    """A gizmo position 100 m away is clamped on the server to the box around the arm."""
    c = ViserTestClient(dash.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.send({"type": "TransformControlsUpdateMessage", "name": "/wrist_target", "wxyz": (1.0, 0.0, 0.0, 0.0),
                "position": (100.0, -100.0, 50.0), "owner": ""})
        lo, hi = dash.scene.wrist_box
        assert wait_for(lambda: np.allclose(dash.loop.sim.wrist_position(), [hi[0], lo[1], hi[2]]))
        assert np.allclose(dash.scene.gizmo.position, [hi[0], lo[1], hi[2]])
    finally:
        c.close()


def test_status_says_so_when_real_time_cannot_be_kept(dash, monkeypatch):
    """If a period costs more wall time than it simulates, the status line warns instead of drifting silently."""
    import time as _time

    real_step = dash.loop.sim.step

    def slow_step():
        _time.sleep(0.002)  # 2 ms of wall time per 1 ms period
        return real_step()

    monkeypatch.setattr(dash.loop.sim, "step", slow_step)
    assert wait_for(lambda: "cannot keep up" in dash.loop.status_text(), timeout=20)
    assert dash.loop.real_time_factor < 0.97  # sleeping 2 ms per 1 ms period: ≤ 0.5 on any machine
    assert "cannot keep up" in dash.panel.status.content or wait_for(
        lambda: "cannot keep up" in dash.panel.status.content, timeout=2)


def test_busy_port_is_reported_not_hidden():
    """viser moves to another port when the asked one is busy: the app reports the port it really serves."""
    import socket

    blocker = socket.socket()
    blocker.bind(("127.0.0.1", 0))
    blocker.listen(1)
    busy = blocker.getsockname()[1]
    app = DashboardApp(Settings(), host="127.0.0.1", port=busy, test_mode=True)
    try:
        assert app.port != busy
        assert app.url == f"http://127.0.0.1:{app.port}"
        c = ViserTestClient(app.port)
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.close()
    finally:
        app.stop()
        blocker.close()


def test_cli_rejects_bad_dashboard_arguments(capsys):
    """`l1arm dashboard` with an unknown robot, task or port exits 2 with one line."""
    from app.cli import main

    for argv, msg in ((["dashboard", "--robot", "r2d2"], "unknown robot 'r2d2'"),
                      (["dashboard", "--scenario", "dance"], "expected one of drag | step | sinusoid | switching"),
                      (["dashboard", "--port", "70000"], "--port: expected 1..65535"),
                      (["dashboard", "--port", "http"], "invalid int value")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert msg in err and err.count("\n") == 1
