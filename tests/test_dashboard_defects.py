"""Issue 12's defects, each reproduced on the old dashboard, each a test named after it."""

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.inbox import Inbox
from app.dashboard.loop import SimulationLoop
from app.dashboard.params import MODE_LABELS, MODES, Settings
from app.dashboard.scene import camera_pose, reach_of
from app.sim.divergence import JUMP_GRACE_S, DivergenceMonitor
from controllers import CONTROLLER_TYPES
from robots import robot_names
from tests.viser_client import ViserTestClient, free_port, wait_for


def headless(**settings) -> SimulationLoop:
    """The dashboard's simulation thread without a server or a clock: steps as fast as it can."""
    return SimulationLoop(Settings(**settings), Inbox())


def run(loop: SimulationLoop, seconds: float) -> None:
    for _ in range(int(round(seconds / loop.sim.dt / 10))):
        loop._guarded_steps(10)
        loop.sample_plots()


@pytest.mark.parametrize("delay_ms", [150.0, 200.0])
def test_delay_raised_live_stays_bounded(delay_ms):
    """Sinusoid, delay raised from 0 mid-run: bounded for 30 s, as from Reset (history kept, change ramped)."""
    loop = headless(mode="sinusoid")
    run(loop, 5.0)
    loop.inbox.put("delay_ms", delay_ms)
    loop.apply_pending()
    run(loop, 30.0)
    assert loop.sim.delay_steps == int(delay_ms)  # ramped in at DELAY_RATE, then held
    assert loop.sim.status == "ok" and not loop.halted_reason
    assert np.max(np.abs(loop.plots.window(10.0)["q"] - loop.plots.window(10.0)["qd"])) < 0.5


def test_halt_notice_closes_on_reset_and_task_change_and_resume_says_why(dash):
    """After a halt: Play says why it cannot resume; Reset and a new task remove the red notice and run."""
    c = ViserTestClient(dash.port)
    try:
        c.set_gui("Task", MODE_LABELS["sinusoid"])
        assert wait_for(lambda: dash.loop.settings.mode == "sinusoid")
        c.set_gui("Speed", "×8")
        c.set_gui("Delay [ms]", 400.0)
        assert wait_for(lambda: bool(dash.loop.halted_reason), timeout=30)
        note = c.until(lambda m: m.get("type") == "NotificationShowMessage" and "diverged" in str(m))
        play = c.gui_uuid_any("❚❚ Pause", "▶ Play")
        c.send({"type": "GuiUpdateMessage", "uuid": play, "updates": {"value": True}})
        c.until(lambda m: m.get("type") == "NotificationShowMessage" and "Cannot resume" in str(m))
        assert dash.loop.paused
        c.set_gui("Delay [ms]", 0.0)
        c.click("Reset")
        c.until(lambda m: m.get("type") == "RemoveNotificationMessage" and m.get("uuid") == note["uuid"])
        assert wait_for(lambda: not dash.loop.paused and dash.loop.sim.t > 0.5, timeout=10)
        c.set_gui("Delay [ms]", 400.0)
        assert wait_for(lambda: bool(dash.loop.halted_reason), timeout=30)
        c.set_gui("Task", MODE_LABELS["step"])  # a new task after a halt runs, it does not start paused
        assert wait_for(lambda: dash.loop.settings.mode == "step" and not dash.loop.paused
                        and dash.loop.sim.t > 0.5, timeout=10)
    finally:
        c.close()


def test_step_alpha_jump_is_not_a_divergence():
    """Step α from 1 to −2 mid-run (a 3 rad jump of qd) is a command, not a divergence."""
    loop = headless(mode="step")
    run(loop, 3.0)
    loop.inbox.put("alpha", -2.0)
    loop.apply_pending()
    run(loop, 10.0)
    assert loop.sim.status == "ok", loop.sim.reason
    assert np.max(np.abs(loop.plots.window(5.0)["q"] - loop.plots.window(5.0)["qd"])) < 0.05


def test_divergence_monitor_widens_for_a_jump_and_then_returns_to_the_bound():
    """A jump of 3 rad widens the 3 rad bound to 6 rad for the grace time; after it the bound is 3 again."""
    m = DivergenceMonitor(3.0)
    assert m.exceeded(0.0, 3.2)
    m.reference_jumped(1.0, 3.0)
    assert not m.exceeded(1.0, 5.9) and m.exceeded(1.0, 6.1) and m.exceeded(1.0, float("nan"))
    assert m.exceeded(1.0 + JUMP_GRACE_S, 3.2) and m.limit == 3.0


def _switches_in_slow_drag(loop: SimulationLoop) -> int:
    run(loop, 5.0)  # past the 4 s initialisation
    sim = loop.sim
    p0, n0 = sim.wrist_position().copy(), len(sim.supervisor.log)
    for k in range(1500):  # 15 s at 1 cm/s
        sim.task.set_wrist(p0 + np.array([0.0, 0.01 * k * 0.01, 0.0]))
        loop._guarded_steps(10)
    return len(sim.supervisor.log) - n0


def test_slow_drag_does_not_flicker_with_the_dashboard_default_hysteresis():
    """A 15 s drag at 1 cm/s: the dashboard's default rule switches once; the paper's rule (one click) flickers."""
    assert _switches_in_slow_drag(headless()) <= 2
    assert _switches_in_slow_drag(headless(paper_rule=True)) >= 10


def test_thresholds_are_printed_with_the_digits_that_make_them_true():
    """The status says the exact thresholds a switch crossed (0.005 N, not a rounded 0.05 N)."""
    loop = headless()
    run(loop, 5.0)
    sim = loop.sim
    sim.task.set_wrist(sim.wrist_position() + np.array([0.0, 0.05, 0.0]))
    run(loop, 1.0)
    assert "(|F| > 0.05 N or |v_ee| > 0.05 m/s)" in loop.status_text()
    sim.task.set_wrist(sim.ee_position)
    for _ in range(20):
        run(loop, 0.5)
        if sim.mode == "static":
            break
    assert "(|F| < 0.005 N and |v_ee| < 0.005 m/s)" in loop.status_text()


@pytest.mark.parametrize("robot", robot_names())
def test_wrist_target_is_visible_and_grabbable_at_rest_and_the_force_arrow_shows(robot):
    """For every robot: the wrist ball is bigger than the end-effector sphere, the gizmo draws over the arm,
    and the force arrow with its |F| label shows whenever |F| is non-zero."""
    app = DashboardApp(Settings(robot=robot), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        scene = app.scene
        assert scene.wrist_ball.radius >= 0.045 and scene.gizmo is not None and not scene.gizmo.depth_test
        assert scene.gizmo.scale >= 0.4 * reach_of(app.loop.sim.robot)
        snap = app.loop.good
        scene._draw_force(snap.__class__(**{**snap.__dict__, "force": np.array([0.0, 0.02, 0.0]), "attached": True}))
        assert scene.force_arrow.visible and scene.force_label.text == "|F| = 0.020 N"
        scene._draw_force(snap.__class__(**{**snap.__dict__, "force": np.zeros(3), "attached": True}))
        assert not scene.force_arrow.visible
    finally:
        app.stop()


def test_camera_frames_every_robot_on_load_and_on_robot_change_and_reset_view(dash):
    """A connecting client is framed on the robot; a robot change reframes; Reset view restores the framing."""
    c = ViserTestClient(dash.port)
    try:
        assert wait_for(lambda: len(dash.server.get_clients()) == 1)
        client = next(iter(dash.server.get_clients().values()))
        for robot in ("ur5", "panda", "paper-arm"):
            c.set_gui("Robot", robot)
            assert wait_for(lambda: dash.loop.sim.robot.name == robot, timeout=20)
            pos, look = camera_pose(dash.loop.sim.robot)
            assert wait_for(lambda: np.allclose(client.camera.position, pos, atol=1e-6))
        client.camera.position = (5.0, 5.0, 5.0)
        c.click("Reset view")
        assert wait_for(lambda: np.allclose(client.camera.position, pos, atol=1e-6))
    finally:
        c.close()


@pytest.mark.parametrize("robot", ["paper-arm", "panda"])
def test_updates_are_light_enough_for_a_slow_renderer(robot):
    """Over 5 s: ≤ 200 KB/s on the wire in all and ≤ 10 plot updates per second (3 and 7 joints)."""
    dash = DashboardApp(Settings(robot=robot), host="127.0.0.1", port=free_port(), test_mode=True).start()
    c = ViserTestClient(dash.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.pump(2.0)
        plots = {m["uuid"] for m in c.messages if m.get("type") == "GuiUplotMessage"}
        b0 = c.bytes_received
        got = c.pump(5.0)
        rate = (c.bytes_received - b0) / 5.0
        plot_updates = sum(1 for m in got if m.get("type") == "GuiUpdateMessage" and m.get("uuid") in plots
                           and "data" in m.get("updates", {}))
        print(f"wire: {rate / 1000:.0f} KB/s, {plot_updates / len(plots) / 5.0:.1f} updates/s per plot")
        assert rate < 200_000, f"{rate / 1000:.0f} KB/s"
        assert 0 < plot_updates / len(plots) / 5.0 <= 10.0
    finally:
        c.close()
        dash.stop()


def test_three_clients_keep_real_time(dash):
    """With three clients receiving everything, the real-time factor measured over a second stays ≥ 0.98."""
    import threading

    clients = [ViserTestClient(dash.port) for _ in range(3)]
    stop = threading.Event()

    def drain(c):
        while not stop.is_set():
            c.pump(0.2)
            c.messages.clear()

    threads = [threading.Thread(target=drain, args=(c,)) for c in clients]
    for t in threads:
        t.start()
    try:
        wait_for(lambda: False, timeout=3.0)
        samples = []
        for _ in range(8):
            wait_for(lambda: False, timeout=0.5)
            samples.append(dash.loop.real_time_factor)
        print(f"three clients: 1 s real-time factors {min(samples):.3f}..{max(samples):.3f}")
        assert min(samples) >= 0.98, samples
        assert not dash.loop.behind
    finally:
        stop.set()
        for t in threads:
            t.join()
        for c in clients:
            c.close()


def test_status_has_fixed_height_and_shows_time_to_the_millisecond(dash):
    """The status area always holds three rows in a fixed box; Step (one period) changes the shown time by 1 ms."""
    from app.dashboard.panel import STATUS_LINES

    c = ViserTestClient(dash.port)
    try:
        assert wait_for(lambda: dash.loop.sim.t > 0.5)
        assert dash.panel.status.content.count('height:1.5em') == STATUS_LINES
        c.send({"type": "GuiUpdateMessage", "uuid": c.gui_uuid_any("❚❚ Pause", "▶ Play"), "updates": {"value": True}})
        assert wait_for(lambda: dash.loop.paused)
        t0 = dash.loop.sim.t
        c.click("Step (one period)")
        assert wait_for(lambda: dash.loop.sim.t == pytest.approx(t0 + 0.001))
        assert wait_for(lambda: f"t = {t0 + 0.001:.3f} s" in dash.panel.status.content)
        assert dash.panel.status.content.count('height:1.5em') == STATUS_LINES
    finally:
        c.close()


@pytest.mark.parametrize("mode", MODES)
def test_controls_are_shown_only_where_they_apply(mode):
    """Step α only in the step task; the switching folder (F_cr, V_cr) only in drag and switching; Robot under Task."""
    app = DashboardApp(Settings(mode=mode), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        p = app.panel
        assert p.alpha.visible == (mode == "step")
        assert p.switching.visible == (mode in ("drag", "switching"))
        assert p.attached.visible == (mode == "drag")
    finally:
        app.stop()


def test_r_tilde_plot_is_drawn_in_a_readable_unit():
    """r̃ of a few 1e-6 rad/s is drawn in 10^-6 rad/s with a range of a few units, not one tick on a band."""
    from app.dashboard.plots import next_range

    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        n = 3
        t = np.linspace(0.0, 1.0, 50, dtype=np.float32)
        r = (3e-6 * np.sin(np.outer(t, np.ones(n)) * 20)).astype(np.float32)
        z = np.zeros((50, n), dtype=np.float32)
        win = {"t": t, "q": z, "qd": z, "u": z, "r_tilde": r, "force": t * 0, "speed": t * 0}
        app.plots.update(win, 0.05, 0.05)
        assert app.plots.handles["r_tilde"].title.endswith("[10^-6 rad/s]")
        lo, hi = app.plots._ranges["r_tilde"]
        assert -5 <= lo < -2.9 and 2.9 < hi <= 5
        assert next_range(None, -5.1, -0.01)[1] >= 0.0  # the top of u's range is above its data: no clipped tick
    finally:
        app.stop()


@pytest.mark.parametrize("robot", robot_names())
@pytest.mark.parametrize("mode", MODES)
def test_every_robot_runs_every_task_with_its_defaults_for_30_s(robot, mode):
    """Per-robot defaults (for_robot): every catalog robot runs every dashboard task for 30 simulated s."""
    loop = headless(robot=robot, mode=mode)
    run(loop, 30.0)
    assert loop.sim.status == "ok", f"{robot} {mode}: {loop.sim.reason}"


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_every_controller_type_is_offered_with_only_its_own_gains(kind):
    """The controller choice lists every type the scenario accepts; each gain shows only for the types
    that use it (Γ and the regressor for l1 and mrac, Γ_a and K_D for slotine-li, the payload scale
    for computed-torque), l1-pc says its adaptation rate is set by the control period, not by Γ,
    and each type runs live."""
    app = DashboardApp(Settings(controller_type=kind), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        p = app.panel
        assert tuple(p.handles["controller_type"].options) == CONTROLLER_TYPES
        assert p.gamma.visible == p.handles["regressor"].visible == (kind in ("l1", "mrac"))
        assert p.handles["omega_c"].visible == (kind in ("l1", "l1-pc", "reference-system"))
        assert p.handles["gamma_a"].visible == p.handles["k_d"].visible == (kind == "slotine-li")
        assert p.handles["payload_scale"].visible == (kind == "computed-torque")
        if kind == "l1-pc":
            assert "not by Γ" in p.controller_note.content
        loop = headless(controller_type=kind, mode="sinusoid", log10_gamma=4.0)  # mrac diverges at 1 ms from Γ = 1e5
        run(loop, 2.0)
        assert loop.sim.status == "ok" and loop.sim.controller.kind == kind
    finally:
        app.stop()


def test_every_controller_type_names_the_gains_it_uses():
    """GAINS_BY_TYPE covers exactly the controller types, names only gains the panel has, and every
    type has a note or is l1 (the panel says what the chosen type does)."""
    from app.dashboard.params import CONTROLLER_GAINS, CONTROLLER_NOTES, GAINS_BY_TYPE
    assert set(GAINS_BY_TYPE) == set(CONTROLLER_TYPES) == set(CONTROLLER_NOTES)
    assert all(set(g) <= set(CONTROLLER_GAINS) for g in GAINS_BY_TYPE.values())
    assert all(CONTROLLER_NOTES[k] for k in CONTROLLER_TYPES if k != "l1")
