"""End-effector kinematics through Pinocchio, in the robot's public joint order.

Positions are in the world frame [m]; Jacobians are the linear rows of the end-effector frame's
Jacobian in LOCAL_WORLD_ALIGNED (world axes at the frame origin), shape (3, nv).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .model import Robot


class Kinematics:
    """FK, Jacobian and Jᵀ F of a robot's end-effector frame; owns its own ``pin.Data``."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self._model = robot.model
        self._data = robot.model.createData()
        self._frame = robot.ee_frame_id

    def ee_position(self, q: np.ndarray) -> np.ndarray:
        """p_world_ee [m] at the public joint vector q."""
        pin.forwardKinematics(self._model, self._data, self.robot.to_pin(q))
        return pin.updateFramePlacement(self._model, self._data, self._frame).translation.copy()

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        """d p_world_ee / d q, shape (3, nv), columns in public order."""
        J = pin.computeFrameJacobian(self._model, self._data, self.robot.to_pin(q), self._frame,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return self.robot.matrix_to_public(J[:3, :])

    def ee_position_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both at once (one kinematics pass)."""
        q_pin = self.robot.to_pin(q)
        J = pin.computeFrameJacobian(self._model, self._data, q_pin, self._frame,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        placement = pin.updateFramePlacement(self._model, self._data, self._frame)  # (not data.oMf[i]: slow to index)
        return placement.translation.copy(), self.robot.matrix_to_public(J[:3, :])

    def joint_torque_from_force(self, q: np.ndarray, F_world: np.ndarray) -> np.ndarray:
        """τ = J(q)ᵀ F [N m] for a force F_world [N] applied at the end-effector frame origin."""
        return self.ee_jacobian(q).T @ np.asarray(F_world, dtype=float)

