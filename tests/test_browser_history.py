"""The history and the push in a real browser: rewind, step back, branch; a push and its recovery."""

import time

import numpy as np
import pytest

from app.dashboard.allowed_values import MODE_LABELS
from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from tests.browser_session import ARTIFACTS, CHARTS_JS, MARKS, browser_on, fill_slider, page_pixel, pick
from tests.margin_stubs import cheap_job
from tests.viser_client import free_port, wait_for

pytestmark = MARKS


@pytest.fixture(scope="module")
def app_page():
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True, margin_job=cheap_job).start()
    try:
        with browser_on(app) as page:
            yield app, page
    finally:
        app.stop()


def test_rewind_step_back_and_branch_through_the_page(app_page):
    """Sinusoid: Pause, Rewind −2 s (the charts end at that instant), ← one frame back, Branch from here,
    Γ = 1e3, Play: the run resumed from that exact period, the plot samples before it are bit for bit
    those of the original, and after it the branch and the original (now the ghost) differ."""
    app, page = app_page
    loop = app.loop
    old = loop.sim  # the settings change before the rebuild: wait for the new run, not the old one's time
    pick(page, "Task", MODE_LABELS["sinusoid"])
    assert wait_for(lambda: loop.sim is not old and loop.settings.mode == "sinusoid" and loop.sim.t > 6.0, timeout=30)
    page.get_by_role("button", name="❚❚ Pause").click()
    assert wait_for(lambda: loop.paused, timeout=30)
    fill_slider(page, "Rewind [s]", "-2")
    ok = wait_for(lambda: loop.rewind.frame is not None and loop.rewind.offset_s == pytest.approx(-2.0, abs=0.03),
                  timeout=30)
    assert ok, (loop.rewind.frame is not None, loop.rewind.offset_s, app.panel.rewind.value, loop.paused, loop.sim.t)
    # the charts end at the instant shown, to one control period (the plot ring's sample can be the period
    # before the frame's snapshot: seen 4.408 against 4.409 s; float32 times) — the loop's frame read at each
    # poll (a late slider message may still move it by a frame on a busy machine)
    period = loop.sim.dt
    assert wait_for(lambda: all(abs(c["last"] - loop.rewind.frame.snap.t) < 1.5 * period
                                for c in page.evaluate(CHARTS_JS)), timeout=60), \
        (loop.rewind.frame.snap.t, [c["last"] for c in page.evaluate(CHARTS_JS)])
    frame = loop.rewind.frame
    page.locator('canvas[data-engine^="three.js"]').click(position={"x": 20, "y": 400})
    page.keyboard.press("ArrowLeft")
    ok = wait_for(lambda: loop.rewind.frame is not None and loop.rewind.frame.k < frame.k, timeout=30)
    assert ok, (frame.k, loop.rewind.frame and loop.rewind.frame.k, loop.paused, loop.rewind.offset_s)
    frame = loop.rewind.frame
    before = loop.plots._ordered().copy()
    page.get_by_role("button", name="Branch from here").click()
    # the branch starts the original as the ghost, then puts the run on the frame
    assert wait_for(lambda: loop.ghost.original_from is not None and loop.sim.k == frame.k, timeout=30)
    assert loop.paused
    fill_slider(page, "log10 Γ", "3")
    assert wait_for(lambda: loop.settings.controller.log10_gamma == 3.0, timeout=30)
    page.get_by_role("button", name="▶ Play").click()
    assert wait_for(lambda: loop.sim.t > frame.snap.t + 2.0, timeout=20)
    rows = loop.plots._ordered()
    kept = before[before[:, 0] <= frame.snap.t]
    assert np.array_equal(rows[:len(kept)], kept, equal_nan=True)
    n = loop.sim.robot.nv
    after = rows[len(kept):]
    main_e, ghost_e = after[:, 1:1 + n] - after[:, 1 + n:1 + 2 * n], after[:, 3 + 4 * n:3 + 5 * n]
    assert np.all(np.isfinite(ghost_e)) and np.max(np.abs(main_e - ghost_e)) > 1e-3


def test_a_push_from_the_page_moves_the_arm_and_the_controller_recovers(app_page):
    """Drag task, static hold: the Push button draws the push arrow, the tracking error jumps by more than
    0.03 rad, and within 3 s it is back under a fifth of that peak."""
    app, page = app_page
    loop = app.loop
    old = loop.sim
    pick(page, "Task", MODE_LABELS["drag"])
    assert wait_for(lambda: loop.sim is not old and loop.settings.mode == "drag" and loop.sim.mode == "static"
                    and loop.sim.t > 10.0,
                    timeout=90)  # 10 s simulated after the branch test's run: ~30 s wall at a real-time factor of 0.3
    n = loop.sim.robot.nv
    error = lambda w: np.max(np.abs(w["q"] - w["qd"]), axis=1)  # noqa: E731
    quiet = float(np.max(error(loop.plots.window(1.0, None))))
    shown = app.scene.pushes_shown
    page.get_by_role("button", name="Push (p)").click()
    assert wait_for(lambda: app.scene.pushes_shown > shown, timeout=30)  # drawn, however the ticks fell
    t_push = loop.sim.engine.source.from_k * loop.sim.engine.dt  # [s] when it began (after the click's latency)
    assert wait_for(lambda: loop.sim.t > t_push + 3.5, timeout=20)
    w = loop.plots.window(5.0, None)
    e, t = error(w), w["t"]
    peak = float(np.max(e[t > t_push]))
    assert peak > 0.03 and peak > 5 * quiet, (peak, quiet, n)
    assert float(np.max(e[t > t_push + 3.0])) < 0.2 * peak
    assert not app.scene.push_arrow.visible


def test_a_ctrl_drag_on_a_link_pulls_it_toward_the_mouse_and_lets_go(app_page):
    """Step task, holding: a quick Ctrl + left drag from the middle of the second link upward grabs that
    link (its spring and arrow show while held), lifts the grabbed point more than 5 mm before the
    controller takes the pull up, and the release ends the pull."""
    import pinocchio as pin

    app, page = app_page
    loop = app.loop
    old = loop.sim
    pick(page, "Task", MODE_LABELS["step"])
    assert wait_for(lambda: loop.sim is not old and loop.settings.mode == "step" and loop.sim.t > 3.0, timeout=30)
    client = next(iter(app.server.get_clients().values()))
    reports = []  # the browser's camera messages: (wall time, position)
    client.camera.on_update(lambda cam: reports.append((time.monotonic(), np.array(cam.position))))
    framed0, before = app.scene._framed.get(client.client_id), np.array(client.camera.position)
    page.get_by_role("button", name="Reset view").click()
    assert wait_for(lambda: app.scene._framed.get(client.client_id) is not framed0, timeout=15)  # framed
    framed = app.scene._framed[client.client_id][2]
    # the page_pixel projections below use the server's copy of the camera: if the framing moved it, wait
    # until the browser has reported the framed camera and sent nothing new for 0.5 s
    assert np.allclose(before, framed, atol=1e-3) or wait_for(
        lambda: reports and np.allclose(reports[-1][1], framed, atol=1e-3)
        and time.monotonic() - reports[-1][0] > 0.5, timeout=15), (reports[-3:], framed)
    r = loop.sim.robot
    data = r.model.createData()
    q_before, t_before = loop.sim.plant.q_pin, loop.sim.t  # still holding: the step settled by t = 3 s
    pin.forwardKinematics(r.model, data, q_before)
    middle = 0.5 * (data.oMi[2].translation + data.oMi[3].translation)  # on the link between joints 2 and 3
    cam = client.camera
    cam_at_pixel = (cam.position.copy(), cam.wxyz.copy())
    start = page_pixel(page, cam, middle)
    above = page_pixel(page, cam, middle + [0.0, 0.0, 0.15])
    pulls = app.scene.pulls
    page.mouse.move(*start)
    page.keyboard.down("Control")
    page.mouse.down()
    # a quick pull (two moves): the controller rejects a slow pull as it grows (measured: 10 moves over
    # 1.8 s lift the point 8.5 mm, 100 moves over 25 s 0.2 mm), a force step only after a lift of ~10 mm
    page.mouse.move(*(start + 0.05 * (above - start)))
    page.mouse.move(*above)
    # the run's PushSource is installed by its first push or pull: until then the engine's source is the task
    ok = wait_for(lambda: app.scene.pulls > pulls and getattr(loop.sim.engine.source, "drag", None) is not None,
                  timeout=10)
    assert ok, dict(pulls=(pulls, app.scene.pulls), start=start, above=above, camera=cam_at_pixel)
    drag, t_grab = loop.sim.engine.source.drag, loop.sim.t
    z0 = data.oMi[drag.joint].act(drag.point_local)[2]  # the grabbed point before the pull
    assert wait_for(lambda: app.scene.push_arrow.visible and "pull" in app.scene.push_label.text, timeout=10)
    # the controller rejects the pull within a fraction of a second: the lift is read from the plot
    # samples (every 20 ms of the run) of the 2 s held, not from this thread's polls, which load can space out
    assert wait_for(lambda: loop.sim.t > t_grab + 2.0, timeout=30) and loop.sim.engine.source.drag is not None

    def grabbed_z(q) -> float:
        pin.forwardKinematics(r.model, data, r.to_pin(np.asarray(q, dtype=float)))
        return data.oMi[drag.joint].act(drag.point_local)[2]

    w = loop.plots.window(loop.sim.t - t_before + 0.1, None)
    lift = max(grabbed_z(q) for q in w["q"][w["t"] >= t_before]) - z0
    assert lift > 0.005, lift
    page.screenshot(path=str(ARTIFACTS / "pull.png"))
    page.mouse.up()
    page.keyboard.up("Control")
    assert wait_for(lambda: loop.sim.engine.source.drag is None, timeout=10)
    assert wait_for(lambda: not app.scene.push_arrow.visible, timeout=10)
