"""Ctrl-drag perturbation (MuJoCo's ``simulate``: Ctrl + drag on a body): a spring from a point grabbed
on a link to the mouse, acting on the plant while the drag lasts.

Holding Ctrl (⌘ on a Mac) and dragging a link of the main arm with the left button (viser 1.1.1's
``on_drag("left", modifier="cmd/ctrl")`` on the arm's meshes) grabs the point under the cursor; the
plant then feels the force

    F = k (p_target − p_grab(q)),  |F| capped at ``PULL_CAP`` × the robot's push force,

at that point of the link, with k = ``PUSH_N[robot]`` / (``PULL_STRETCH`` × reach): pulling a tenth
of the reach away gives the push's force. It acts as the joint torque J_point(q)ᵀ F (the point's
linear Jacobian through Pinocchio: the joint's LOCAL_WORLD_ALIGNED Jacobian moved to the point),
added to the task's external torque by ``PushSource``. As with the push, the controller is not told.
A drag is state of the run (forks carry it) and each move is an input logged through the loop's
``_act``, so a rewind replays it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from app.errors import AppError

PULL_STRETCH = 0.1  # × reach: the stretch that gives the robot's push force
PULL_CAP = 3.0  # × the push force: the most a drag pulls with [N]


@dataclass(frozen=True)
class LinkDrag:
    """A spring from ``point_local`` [m] (in the frame of Pinocchio joint ``joint``) to ``target`` [m]
    (world), of stiffness ``stiffness`` [N/m], its force capped at ``cap`` [N]."""

    joint: int
    point_local: np.ndarray
    target: np.ndarray
    stiffness: float
    cap: float

    def __post_init__(self):
        for name in ("point_local", "target"):
            v = np.array(getattr(self, name), dtype=float).reshape(-1)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise AppError(f"link drag: expected {name} as 3 finite numbers [m], got {getattr(self, name)!r}")
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        if not (self.stiffness > 0 and self.cap > 0):
            raise AppError(f"link drag: expected a positive stiffness and cap, got {self.stiffness!r}, {self.cap!r}")


def grab(robot, data, q_pin: np.ndarray, joint: int, point_world, target_world, push_n: float,
         reach: float) -> LinkDrag:
    """The drag of the point ``point_world`` [m] of joint ``joint``'s link, as the arm is at ``q_pin``."""
    if not 1 <= int(joint) < robot.model.njoints:
        raise AppError(f"link drag: expected a joint of {robot.name} (1…{robot.model.njoints - 1}), got {joint!r}")
    pin.forwardKinematics(robot.model, data, q_pin)
    local = data.oMi[int(joint)].actInv(np.asarray(point_world, dtype=float))
    return LinkDrag(int(joint), local, target_world, push_n / (PULL_STRETCH * reach), PULL_CAP * push_n)


def point_and_force(robot, data, q_pin: np.ndarray, drag: LinkDrag) -> tuple[np.ndarray, np.ndarray]:
    """(p_grab [m], F [N]) world frame, at ``q_pin`` (forward kinematics in ``data``)."""
    pin.forwardKinematics(robot.model, data, q_pin)
    p = data.oMi[drag.joint].act(drag.point_local)
    f = drag.stiffness * (drag.target - p)
    size = float(np.linalg.norm(f))
    return p, f if size <= drag.cap else f * (drag.cap / size)


def drag_torque(robot, data, q_pin: np.ndarray, drag: LinkDrag) -> np.ndarray:
    """τ = J_point(q)ᵀ F [N m] in public joint order."""
    p, f = point_and_force(robot, data, q_pin, drag)
    J = pin.computeJointJacobian(robot.model, data, q_pin, drag.joint)  # LOCAL: rows in the joint's frame
    R = data.oMi[drag.joint].rotation
    r = R @ drag.point_local  # [m] joint origin → point, world axes
    J_lin = R @ J[:3, :] - np.cross(r, (R @ J[3:, :]).T).T  # v_point = v_origin + ω × r
    return robot.matrix_to_public(J_lin).T @ f
