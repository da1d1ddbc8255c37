"""The 3D scene: the arm from its Pinocchio visual model, the wrist target, the force, trails, a floor."""

from __future__ import annotations

from collections import deque

import numpy as np
import pinocchio as pin
from pinocchio.visualize import ViserVisualizer

TRAIL_POINTS = 240  # ~8 s at 30 Hz


class SceneView:
    def __init__(self, server, inbox):
        self.server = server
        self.inbox = inbox
        self._vis = None
        self._robot = None
        self._grid = None
        self._ee_trail: deque = deque(maxlen=TRAIL_POINTS)
        self._wrist_trail: deque = deque(maxlen=TRAIL_POINTS)
        self.gizmo = None
        self.drags = 0
        scene = server.scene
        self.force_line = scene.add_line_segments("/force", points=np.zeros((1, 2, 3)), colors=(230, 40, 40),
                                                  thickness=4.0, thickness_units="screen")
        self.ee_trail = scene.add_line_segments("/trail/ee", points=np.zeros((1, 2, 3)), colors=(40, 120, 230),
                                                thickness=2.0, thickness_units="screen")
        self.wrist_trail = scene.add_line_segments("/trail/wrist", points=np.zeros((1, 2, 3)),
                                                   colors=(240, 160, 30), thickness=2.0, thickness_units="screen")
        self.wrist_ball = scene.add_icosphere("/wrist_ball", radius=0.012, color=(240, 160, 30))

    # -- robot ------------------------------------------------------------------------------
    def set_robot(self, robot, mode: str, p_ee: np.ndarray) -> None:
        if self._robot is not robot:
            self._remove_robot()
            vis = ViserVisualizer(robot.model, robot.visual_model, robot.visual_model)
            vis.initViewer(viewer=self.server)
            vis.loadViewerModel(rootNodeName="/robot")
            self._vis, self._robot = vis, robot
            reach = self._reach(robot)
            floor_z = min(0.0, float(robot.model.jointPlacements[1].translation[2]))
            if self._grid is not None:
                self._grid.remove()
            self._grid = self.server.scene.add_grid("/floor", width=4 * reach, height=4 * reach,
                                                    cell_size=reach / 5, position=(0.0, 0.0, floor_z))
            self.wrist_ball.radius = 0.03 * reach
            self._gizmo_scale = 0.35 * reach
            # the wrist may be dragged anywhere within this box [m] (clamped on the server)
            self.wrist_box = (np.array([-1.5 * reach, -1.5 * reach, floor_z]), np.array([1.5 * reach, 1.5 * reach, 2.0 * reach]))
        self._ee_trail.clear()
        self._wrist_trail.clear()
        if self.gizmo is not None:
            self.gizmo.remove()
            self.gizmo = None
        if mode == "drag":
            self.gizmo = self.server.scene.add_transform_controls(
                "/wrist_target", scale=self._gizmo_scale, disable_rotations=True, position=tuple(p_ee))

            @self.gizmo.on_update
            def _(event) -> None:  # validate, clamp, hand the position over; never step here
                pos = np.asarray(event.target.position, dtype=float)
                if pos.shape != (3,) or not np.all(np.isfinite(pos)):
                    return
                lo, hi = self.wrist_box
                clamped = np.clip(pos, lo, hi)
                if not np.array_equal(clamped, pos):
                    event.target.position = tuple(clamped)  # put the gizmo back inside the box
                self.drags += 1
                self.inbox.put("wrist", clamped)

    @staticmethod
    def _reach(robot) -> float:
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, robot.to_pin(robot.home))
        return max(0.3, float(np.linalg.norm(data.oMf[robot.ee_frame_id].translation)) * 1.2)

    def _remove_robot(self) -> None:
        if self._vis is None:
            return
        for handle in list(self._vis.frames.values()):
            handle.remove()
        for root in (self._vis.visualRootFrame, self._vis.collisionRootFrame, self._vis.framesRootFrame):
            root.remove()
        self._vis = None

    # -- per frame --------------------------------------------------------------------------
    def draw(self, snap) -> None:
        if self._vis is None:
            return
        with self.server.atomic():
            self._vis.display(snap.q_pin)
            self._ee_trail.append(np.array(snap.p_ee))
            self.ee_trail.points = _segments(self._ee_trail)
            if snap.p_wrist is not None:
                self.wrist_ball.visible = True
                self.wrist_ball.position = tuple(snap.p_wrist)
                self._wrist_trail.append(np.array(snap.p_wrist))
                self.wrist_trail.points = _segments(self._wrist_trail)
                self.force_line.visible = snap.attached
                self.force_line.points = np.array([[snap.p_ee, snap.p_wrist]])
            else:
                self.wrist_ball.visible = False
                self.force_line.visible = False


def _segments(points: deque) -> np.ndarray:
    p = np.array(points)
    if len(p) < 2:
        return np.zeros((1, 2, 3))
    return np.stack([p[:-1], p[1:]], axis=1)
