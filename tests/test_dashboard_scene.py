"""The 3D scene: the wrist target and force arrow of every robot, and the camera's framing."""

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from app.dashboard.scene import camera_pose, reach_of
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
