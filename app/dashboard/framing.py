"""The camera's framing of a robot, by the robot's own size and the client's view.

The arm at home is bounded by the box of its joint origins and end-effector frame (Pinocchio's
placements at the home pose); the framing sphere is centred on that box with ``MOTION_RADII`` ×
its half-diagonal as radius: the tasks' motions stay in it (measured over 10 s of every task on
every robot, the farthest joint or end effector from the box's centre, in half-diagonals: paper
arm 1.0–2.5 (the sinusoid), ur5 1.8–2.0, panda 1.0–1.6 and 3.0 for the step task's large target).
The camera stands at the distance where that sphere just fits the narrower of the view's two
fields of view (the vertical fov the browser reports, the horizontal one from its aspect), so a
tall narrow view (1280×720 with both panels) and a wide one frame the same arm alike.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

MOTION_RADII = 2.4  # the framing sphere's radius in half-diagonals of the home box (see above)
DEFAULT_FOV = 1.3089969389957472  # [rad] viser's default vertical fov (75°), until a client reports its own
DEFAULT_ASPECT = 0.76  # width / height of the 3D view between the two side panels at 1440×900


def reach_of(robot) -> float:
    """[m] a length scale of the robot: 1.2 × the end effector's distance from the base at home."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.to_pin(robot.home))
    return max(0.3, float(np.linalg.norm(data.oMf[robot.ee_frame_id].translation)) * 1.2)


def home_points(robot) -> np.ndarray:
    """(n, 3) [m] world positions of the joint origins and the end-effector frame at the home pose."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.to_pin(robot.home))
    joints = [data.oMi[j].translation for j in range(1, robot.model.njoints)]
    return np.array(joints + [data.oMf[robot.ee_frame_id].translation])


def framing_sphere(robot) -> tuple[np.ndarray, float]:
    """(centre [m], radius [m]) of the sphere the camera frames for ``robot``."""
    p = home_points(robot)
    lo, hi = p.min(axis=0), p.max(axis=0)
    return 0.5 * (lo + hi), MOTION_RADII * max(0.05, 0.5 * float(np.linalg.norm(hi - lo)))


def camera_pose(robot, fov: float = DEFAULT_FOV, aspect: float = DEFAULT_ASPECT
                ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(position, look_at) [m]: from the arm's right-hand side, slightly in front and above, at the
    distance where the framing sphere fills the narrower field of view of a view of vertical fov
    ``fov`` [rad] and width / height ``aspect``."""
    centre, radius = framing_sphere(robot)
    p_ee = home_points(robot)[-1]
    d = np.array([p_ee[0], p_ee[1], 0.0])
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-6 else np.array([1.0, 0.0, 0.0])
    side = np.array([d[1], -d[0], 0.0])  # the arm's right-hand side
    direction = side + 0.45 * d + np.array([0.0, 0.0, 0.6])
    half = min(0.5 * fov, math.atan(aspect * math.tan(0.5 * fov)))  # [rad] the narrower half field of view
    pos = centre + radius / math.sin(half) * direction / np.linalg.norm(direction)
    return tuple(pos.tolist()), tuple(centre.tolist())
