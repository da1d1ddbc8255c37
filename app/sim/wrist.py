"""The paper's scripted wrist path (eq. 37) and the inverse kinematics that finds its start pose."""

from __future__ import annotations

import math

import numpy as np

from controllers import damped_pseudoinverse


def eq37(t: float) -> np.ndarray:
    """The paper's wrist path p_world_wrist(t) = (0.0625 + 0.05 cos t, 0.125 + 0.0625 sin t, 0.0125 t) [m]."""
    return np.array([0.0625 + 0.05 * math.cos(t), 0.125 + 0.0625 * math.sin(t), 0.0125 * t])


def solve_ik(kinematics, p_target: np.ndarray, q0: np.ndarray, iterations: int = 200, damping: float = 1e-3) -> np.ndarray:
    """Damped-least-squares IK for the end-effector position, from q0 (Pinocchio FK and Jacobian)."""
    q = np.array(q0, dtype=float)
    for _ in range(iterations):
        p, J = kinematics.ee_position_and_jacobian(q)
        err = p_target - p
        if float(np.linalg.norm(err)) < 1e-10:
            break
        q = q + damped_pseudoinverse(J, damping) @ err
    return q
