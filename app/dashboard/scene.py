"""The 3D scene: the arm from its Pinocchio visual model, the wrist target and its gizmo, the
force arrow with its |F| label, trails, a floor, and the camera on each robot (framing.py)."""

from __future__ import annotations

from collections import deque

import numpy as np

from .arm_visual import GhostArm, load_arm, remove_arm
from .framing import camera_pose, reach_of

TRAIL_HZ = 10.0  # trails are resent at this rate (fewer bytes than at the scene's 30 Hz)
TRAIL_POINTS = 80  # ~8 s at TRAIL_HZ
FORCE_M_PER_N = 0.6  # [m/N] × reach: the force arrow's length per newton, relative to the reach
FLOOR_RGB = (92, 104, 122)  # a slate blue-grey: a white arm (the panda) stands out from it in light and dark mode
FLOOR_OPACITY = 0.8
FORCE_SHOWN_N = 1e-4  # [N] below this the force arrow and its label are hidden
ORANGE, RED, BLUE, MAGENTA = (240, 160, 30), (220, 30, 30), (40, 120, 230), (200, 40, 200)
PUSH_LENGTH = 0.5  # × reach: the push arrow's length (its label says the force)
PUSH_SHOWN_S = 0.5  # [s] of wall time a push's arrow stays on screen at least
ASPECT_CHANGE = 0.05  # a view whose width / height changed by more than this is framed again (if untouched)
PUSH_N_SHOWN = 20.0  # [N] a pull of this force is drawn PUSH_LENGTH long


class SceneView:
    def __init__(self, server, inbox):
        self.server = server
        self.inbox = inbox
        self.ghost_arm = GhostArm(server)
        self._vis = None
        self._robot = None
        self._grid = None
        self._ee_trail: deque = deque(maxlen=TRAIL_POINTS)
        self._wrist_trail: deque = deque(maxlen=TRAIL_POINTS)
        self._next_trail = 0.0
        self.gizmo = None
        self.good_wrist: np.ndarray | None = None  # the last accepted gizmo position [m]
        self.drags = 0
        self.pulls = 0  # Ctrl-drags begun on the arm's links
        self.pushes_shown = 0  # times the push arrow appeared (each held at least PUSH_SHOWN_S on screen)
        self._push_until = -np.inf  # [s] wall time the push arrow stays shown until
        self._frame_robot = None  # the robot the camera frames (set before its meshes load)
        self._framed: dict[int, tuple] = {}  # client id -> (robot, aspect, position [m]) of its last framing
        self.reach = 0.5
        scene = server.scene
        self.force_arrow = scene.add_arrows("/force", points=np.zeros((1, 2, 3)), colors=RED, shaft_radius=0.004,
                                            head_radius=0.01, head_length=0.02, visible=False)
        self.force_label = scene.add_label("/force_label", "", visible=False, font_screen_scale=0.9)
        self.push_arrow = scene.add_arrows("/push", points=np.zeros((1, 2, 3)), colors=MAGENTA, shaft_radius=0.006,
                                           head_radius=0.016, head_length=0.03, visible=False)
        self.push_label = scene.add_label("/push_label", "", visible=False, font_screen_scale=0.9)
        self.ee_trail = scene.add_line_segments("/trail/ee", points=np.zeros((1, 2, 3)), colors=BLUE,
                                                thickness=2.0, thickness_units="screen")
        self.wrist_trail = scene.add_line_segments("/trail/wrist", points=np.zeros((1, 2, 3)), colors=ORANGE,
                                                   thickness=2.0, thickness_units="screen")
        self.wrist_ball = scene.add_icosphere("/wrist_ball", radius=0.03, color=ORANGE, opacity=0.55,
                                              cast_shadow=False)

    # -- robot ------------------------------------------------------------------------------
    def set_robot(self, robot, mode: str, p_ee: np.ndarray) -> None:
        if self._robot is not robot:
            self._remove_robot()
            self._vis, self._robot = load_arm(self.server, robot, "/robot"), robot
            self._pullable(robot)
            self.ghost_arm.set_robot(robot)
            self.reach = reach = reach_of(robot)
            floor_z = min(0.0, float(robot.model.jointPlacements[1].translation[2]))
            if self._grid is not None:
                self._grid.remove()
            # a tinted floor: a white arm (the panda) stands out from it, as from the white background
            self._grid = self.server.scene.add_grid("/floor", width=4 * reach, height=4 * reach,
                                                    cell_size=reach / 5, position=(0.0, 0.0, floor_z),
                                                    plane_color=FLOOR_RGB, plane_opacity=FLOOR_OPACITY)
            # bigger than any end-effector sphere of the catalog, so that it shows around it at rest
            self.wrist_ball.radius = max(0.045, 0.07 * reach)
            self._gizmo_scale = 0.45 * reach
            self.force_arrow.shaft_radius = 0.008 * reach
            self.force_arrow.head_radius = 0.02 * reach
            self.force_arrow.head_length = 0.04 * reach
            self.push_arrow.shaft_radius = 0.012 * reach
            self.push_arrow.head_radius = 0.03 * reach
            self.push_arrow.head_length = 0.06 * reach
            # the wrist may be dragged anywhere within this box [m] (clamped on the server)
            self.wrist_box = (np.array([-1.5 * reach, -1.5 * reach, floor_z]),
                              np.array([1.5 * reach, 1.5 * reach, 2.0 * reach]))
        self._ee_trail.clear()
        self._wrist_trail.clear()
        if self.gizmo is not None:
            self.gizmo.remove()
            self.gizmo = None
        self.good_wrist = np.array(p_ee, dtype=float)
        if mode == "drag":
            self._add_gizmo()

    def _pullable(self, robot) -> None:
        """Ctrl (⌘) + left drag on a link's meshes pulls that link (perturb.py; viser 1.1.1's ``on_drag``
        with a modifier: a plain drag still orbits the camera)."""
        for geom in robot.visual_model.geometryObjects:
            handle = self._vis.frames.get(f"/robot/visual/{geom.name}")
            if geom.parentJoint >= 1 and hasattr(handle, "on_drag"):
                async def on_drag(event, j=int(geom.parentJoint)) -> None:  # async: viser keeps the phases in order
                    self._on_pull(j, event)
                handle.on_drag("left", modifier="cmd/ctrl")(on_drag)

    def _on_pull(self, joint: int, event) -> None:
        """Hand the grab over (validated): its id, the link's joint, the grabbed point and the mouse [m]."""
        try:
            point = np.asarray(event.start_position, dtype=float).reshape(3)
            target = np.asarray(event.end_position, dtype=float).reshape(3)
        except (TypeError, ValueError):
            return
        if not (np.all(np.isfinite(point)) and np.all(np.isfinite(target))):
            return
        if event.phase == "start":
            self.pulls += 1
        lo, hi = self.wrist_box
        self.inbox.put("pull", (self.pulls, None if event.phase == "end" else joint, tuple(point),
                                tuple(np.clip(target, lo, hi))))

    def _add_gizmo(self) -> None:
        # drawn over the arm (no depth test), so that no arrow hides behind a link
        self.gizmo = self.server.scene.add_transform_controls(
            "/wrist_target", scale=self._gizmo_scale, line_width=4.0, disable_rotations=True,
            depth_test=False, position=tuple(self.good_wrist))
        self.gizmo.on_update(self._on_gizmo)

    def _on_gizmo(self, event) -> None:
        """Validate, clamp, hand the position over; a refused one puts the gizmo back. Never steps."""
        try:
            pos = np.asarray(event.target.position, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            pos = np.full(1, np.nan)
        if pos.shape != (3,):
            self._add_gizmo()  # viser stored the malformed pose as it came: a new gizmo at the last good one
            return
        if not np.all(np.isfinite(pos)):
            event.target.position = tuple(self.good_wrist)  # every client's gizmo back to the last good one
            return
        lo, hi = self.wrist_box
        clamped = np.clip(pos, lo, hi)
        if not np.array_equal(clamped, pos):
            event.target.position = tuple(clamped)  # put the gizmo back inside the box
        self.good_wrist = clamped
        self.drags += 1
        self.inbox.put("wrist", clamped)

    @property
    def robot(self):
        """The robot the scene shows (None before the first)."""
        return self._robot

    def frame(self, clients, robot=None) -> None:
        """Point every given client's camera at ``robot`` (default: the one shown), framed for that
        client's view (on load, robot change — before its meshes load — and Reset view: framing.py)."""
        if robot is not None:
            self._frame_robot = robot  # the robot on its way in (Reset view during its load frames it too)
        robot = self._frame_robot or self._robot
        if robot is None:
            return
        for client in clients:
            cam = client.camera
            pos, look = camera_pose(robot, cam.fov, cam.aspect)
            self._framed[client.client_id] = (robot, cam.aspect, np.array(pos))
            with client.atomic():
                cam.up_direction = (0.0, 0.0, 1.0)
                cam.position = pos
                cam.look_at = look

    def watch(self, client) -> None:
        """Frame ``client`` again when its view changes shape (the side panels docking after the first
        camera message, H, a resized window) as long as the camera is where the framing put it."""
        client.camera.on_update(lambda _cam, c=client: self._on_camera(c))

    def _on_camera(self, client) -> None:
        framed = self._framed.get(client.client_id)
        if framed is None:
            return
        robot, aspect, pos = framed
        cam = client.camera
        if abs(cam.aspect / aspect - 1.0) > ASPECT_CHANGE and np.allclose(cam.position, pos, atol=1e-3):
            self.frame([client], robot)

    def _remove_robot(self) -> None:
        if self._vis is not None:
            remove_arm(self._vis)
        self._vis = None

    # -- per frame --------------------------------------------------------------------------
    def draw(self, snap, now: float, trail: list | None = None) -> None:
        """Draw ``snap``; ``trail`` (snapshots up to it, oldest first): a rewound instant's trails."""
        if self._vis is None:
            return
        if trail is not None:  # rewound: the trails as they were then
            stride = max(1, len(trail) // TRAIL_POINTS)
            kept = trail[::-1][::stride][::-1]
            self._ee_trail = deque((np.array(s.p_ee, dtype=np.float32) for s in kept), maxlen=TRAIL_POINTS)
            self._wrist_trail = deque((np.array(s.p_wrist, dtype=np.float32) for s in kept
                                       if s.p_wrist is not None), maxlen=TRAIL_POINTS)
            self._next_trail = now + 1.0 / TRAIL_HZ
            with self.server.atomic():
                self.ee_trail.points = _segments(self._ee_trail)
                self.wrist_trail.points = _segments(self._wrist_trail)
        trails = now >= self._next_trail
        if trails:
            self._next_trail = now + 1.0 / TRAIL_HZ
            self._ee_trail.append(np.array(snap.p_ee, dtype=np.float32))
        with self.server.atomic():
            self._vis.display(snap.q_pin)
            self.ghost_arm.draw(snap.ghost_q_pin)
            self._draw_push(snap, now)
            if trails:
                self.ee_trail.points = _segments(self._ee_trail)
            if snap.p_wrist is None:
                self.wrist_ball.visible = self.force_arrow.visible = self.force_label.visible = False
                return
            self.wrist_ball.visible = True
            self.wrist_ball.position = tuple(snap.p_wrist)
            if trails:
                self._wrist_trail.append(np.array(snap.p_wrist, dtype=np.float32))
                self.wrist_trail.points = _segments(self._wrist_trail)
            self._draw_force(snap)

    def _draw_push(self, snap, now: float) -> None:
        """The push under way: an arrow pointing into the end effector along the force, on screen for at
        least ``PUSH_SHOWN_S`` of wall time (a 0.2 s pulse at ×8 lasts 25 ms); a Ctrl-drag's pull: an
        arrow from the grabbed point along its force (length ∝ |F|); each labelled."""
        if snap.push is not None and snap.pull is None:
            self.pushes_shown += not self.push_arrow.visible
            self._push_until = now + PUSH_SHOWN_S
        elif snap.pull is None and now < self._push_until:
            return  # the arrow of a push that just ended stays as it was drawn
        shown = snap.push is not None or snap.pull is not None
        if self.push_arrow.visible != shown:
            self.push_arrow.visible = self.push_label.visible = shown
        if not shown:
            return
        if snap.pull is not None:
            p, f = (np.asarray(a, dtype=float) for a in snap.pull)
            size = float(np.linalg.norm(f))
            tail, tip = p, p + (f / size if size > FORCE_SHOWN_N else 0.0 * f) * max(
                0.03, PUSH_LENGTH * size / PUSH_N_SHOWN) * self.reach
            text = f"pull {size:.1f} N"
        else:
            f = np.asarray(snap.push, dtype=float)
            tail, tip = np.asarray(snap.p_ee) - f / np.linalg.norm(f) * PUSH_LENGTH * self.reach, np.asarray(snap.p_ee)
            text = f"push {np.linalg.norm(f):.0f} N"
        self.push_arrow.points = np.array([[tail, tip]], dtype=np.float32)
        self.push_label.position = tuple(tail)
        if self.push_label.text != text:
            self.push_label.text = text

    def _draw_force(self, snap) -> None:
        f = np.asarray(snap.force, dtype=float)
        size = float(np.linalg.norm(f))
        shown = snap.attached and size > FORCE_SHOWN_N
        self.force_arrow.visible = self.force_label.visible = shown
        if not shown:
            return
        length = self.reach * FORCE_M_PER_N * size
        tip = np.asarray(snap.p_ee) + f / size * max(length, 0.03 * self.reach)
        self.force_arrow.points = np.array([[snap.p_ee, tip]], dtype=np.float32)
        self.force_label.position = tuple(tip)
        self.force_label.text = f"|F| = {size:.3f} N"


def _segments(points: deque) -> np.ndarray:
    p = np.array(points, dtype=np.float32)
    if len(p) < 2:
        return np.zeros((1, 2, 3), dtype=np.float32)
    return np.stack([p[:-1], p[1:]], axis=1)
