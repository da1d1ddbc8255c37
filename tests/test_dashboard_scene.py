"""The 3D scene: the wrist target and force arrow of every robot, and the camera's framing."""

import math

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from app.dashboard.framing import camera_pose, framing_sphere, home_points
from app.dashboard.scene import reach_of
from robots import robot_names
from tests.viser_client import ViserTestClient, free_port, wait_for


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


def test_a_push_arrow_stays_on_screen_for_its_minimum_wall_time():
    """A push drawn for one frame (a 0.2 s pulse at ×8 lasts 25 ms of wall time) stays on screen PUSH_SHOWN_S
    after its last frame, counted once, and is hidden by the first frame without it after that."""
    from app.dashboard.scene import PUSH_SHOWN_S

    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        scene, snap = app.scene, app.loop.good
        pushed = snap.__class__(**{**snap.__dict__, "push": np.array([0.0, 15.0, 0.0])})
        shown = scene.pushes_shown
        scene._draw_push(pushed, 100.0)
        assert scene.push_arrow.visible and scene.push_label.text == "push 15 N" and scene.pushes_shown == shown + 1
        scene._draw_push(snap, 100.0 + 0.9 * PUSH_SHOWN_S)
        assert scene.push_arrow.visible
        scene._draw_push(snap, 100.0 + 1.1 * PUSH_SHOWN_S)
        assert not scene.push_arrow.visible and scene.pushes_shown == shown + 1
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
            pos, look = camera_pose(dash.loop.sim.robot, client.camera.fov, client.camera.aspect)
            assert wait_for(lambda: np.allclose(client.camera.position, pos, atol=1e-6), timeout=20)  # after the meshes
        client.camera.position = (5.0, 5.0, 5.0)
        c.click("Reset view")
        assert wait_for(lambda: np.allclose(client.camera.position, pos, atol=1e-6)), (client.camera.position, pos)
    finally:
        c.close()


def _in_view(pos, look, points, fov, aspect):
    """(x, y) of world ``points`` across a view looking from ``pos`` at ``look`` (z up): −1…1 edge to edge."""
    f = np.subtract(look, pos) / np.linalg.norm(np.subtract(look, pos))
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    rel = np.asarray(points) - np.asarray(pos)
    depth = rel @ f
    t = math.tan(0.5 * fov)
    return (rel @ right) / depth / (aspect * t), (rel @ up) / depth / t


@pytest.mark.parametrize("aspect", [0.76, 0.5, 1.6])  # 1440×900 with both panels, 1280×720, panels hidden
def test_camera_frames_each_robot_by_its_own_size_in_any_view(aspect):
    """For every view shape: each robot's framing sphere (its tasks' motions) just fits the narrower field
    of view, the home arm lies inside the view, and every robot's home box subtends the same angle
    (a ur5 is not shown smaller for its size than the paper arm)."""
    from tests.conftest import cached_robot

    fov = math.radians(75.0)
    half = min(0.5 * fov, math.atan(aspect * math.tan(0.5 * fov)))
    angles = {}
    for robot in robot_names():
        r = cached_robot(robot)
        pos, look = camera_pose(r, fov, aspect)
        centre, radius = framing_sphere(r)
        distance = np.linalg.norm(np.subtract(pos, centre))
        assert np.allclose(look, centre)
        assert math.asin(radius / distance) == pytest.approx(half, rel=1e-12)
        x, y = _in_view(pos, look, home_points(r), fov, aspect)
        assert np.all(np.abs(x) < 1.0) and np.all(np.abs(y) < 1.0)
        lo, hi = home_points(r).min(axis=0), home_points(r).max(axis=0)
        angles[robot] = 0.5 * np.linalg.norm(hi - lo) / distance
    assert max(angles.values()) == pytest.approx(min(angles.values()), rel=1e-9), angles


def test_while_a_robot_loads_the_status_margin_and_plots_say_so_and_then_name_it(dash, dash_client):
    """Picking ur5: while its meshes load, the camera is already framed on it and the status, the margin
    label and the plots' folder say "loading ur5" (not the paper arm's figures); once loaded, the folder is "Live" again, the charts
    have ur5's 6 joints and the margin label names ur5."""
    seen = []
    set_robot = dash.scene.set_robot

    def spy(robot, mode, p_ee):
        cam = next(iter(dash.server.get_clients().values())).camera
        framed = np.allclose(cam.position, camera_pose(robot, cam.fov, cam.aspect)[0], atol=1e-6)
        seen.append((dash.panel.status.content, dash.panel.margin_label.content, dash.plots_tab.label, framed))
        set_robot(robot, mode, p_ee)

    dash.scene.set_robot = spy
    assert wait_for(lambda: dash.loop.sim.t > 0.5)
    dash_client.set_gui("Robot", "ur5")
    assert wait_for(lambda: dash.loop.sim.robot.name == "ur5" and dash.plots.n == 6, timeout=30)
    status, margin, folder, framed = seen[-1]
    assert framed  # the camera is on ur5 before its meshes load (they appear in view, not huge in the old framing)
    assert "loading ur5…" in status and margin == "delay margin: after ur5 loads…" and "loading ur5" in folder
    assert wait_for(lambda: dash.plots_tab.label == "Live" and "ur5" in dash.panel.margin_label.content)


def test_a_view_that_changes_shape_is_framed_again_unless_the_user_moved_the_camera(dash, dash_client):
    """The first camera message can come before the side panels dock (a wide view): when the view then
    narrows, the framing follows; once the user has moved the camera, a new shape leaves it alone."""
    assert wait_for(lambda: len(dash.server.get_clients()) == 1)
    client = next(iter(dash.server.get_clients().values()))
    robot = dash.loop.sim.robot
    wide = camera_pose(robot, client.camera.fov, client.camera.aspect)
    assert wait_for(lambda: np.allclose(client.camera.position, wide[0], atol=1e-6))

    def view(position, look_at, width, height):
        dash_client.send({"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0), "position": position,
                          "fov": client.camera.fov, "near": 0.01, "far": 100.0, "image_height": height,
                          "image_width": width, "look_at": look_at, "up_direction": (0.0, 0.0, 1.0)})

    view(wide[0], wide[1], 500, 800)  # the panels docked: the view is narrow now
    narrow = camera_pose(robot, client.camera.fov, 500 / 800)
    assert wait_for(lambda: np.allclose(client.camera.position, narrow[0], atol=1e-6))
    moved = (2.0, -2.0, 1.0)
    view(moved, narrow[1], 500, 800)  # the user orbits
    assert wait_for(lambda: np.allclose(client.camera.position, moved, atol=1e-6))
    view(moved, narrow[1], 1200, 800)  # then the window grows
    assert wait_for(lambda: client.camera.aspect == 1.5)
    assert not wait_for(lambda: not np.allclose(client.camera.position, moved, atol=1e-6), timeout=2.0), \
        (client.camera.position, client.camera.aspect, dash.scene._framed)
