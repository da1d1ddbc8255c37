"""Command following (Section 5): the wrist estimate and the reference generated on the fly (eq. 35).

The generator knows the arm's kinematics only through an object with
``ee_position_and_jacobian(q) -> (p [m], J (3, n))`` (forward kinematics is the controller's
model of the arm, as in the paper); no dynamics, no Pinocchio here.

- ``WristEstimator``: measured joint angles and force through first-order filters (bandwidth ω),
  p̂_wrist = FK(q_f) + F_f / k_s, and dp̂_wrist/dt by a filtered derivative.
- ``ReferenceGenerator``: J(qd) q̇d = dp̂/dt − Ψ (FK(qd) − p̂) by damped least squares, so qd stays
  finite at singular poses and for a target out of reach; for more than three joints a
  null-space term (I − J⁺J) k (q_home − qd) keeps the redundancy near the home pose.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from . import _dls_kernel
from .errors import InvalidParameter, check_positive
from .kernel_operands import operand
from .filters import FilteredDerivative, FirstOrderLowPass



class ArmKinematics(Protocol):
    def ee_position(self, q: np.ndarray) -> np.ndarray: ...
    def ee_position_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


def damped_pseudoinverse(J: np.ndarray, damping: float) -> np.ndarray:
    """J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹: J⁺ b minimises |J x − b|² + λ² |x|², finite at singular J and for
    any b (an unreachable target only stretches the arm). J is (m, n), m ≤ 8 task rows (csrc/dls_kernel.c:
    J Jᵀ + λ² I by Cholesky; a 3 × 3 ``np.linalg.solve`` costs more than the rest of a period's IK)."""
    return _dls_kernel.pinv(operand(J), float(damping))


class WristEstimator:
    """p̂_wrist and its velocity from measured q and F (world frame, SI)."""

    def __init__(self, kinematics: ArmKinematics, stiffness: float, bandwidth: float, dt: float,
                 q0: np.ndarray, force0: np.ndarray | None = None):
        self.kinematics = kinematics
        self.stiffness = check_positive("interaction.stiffness", stiffness)
        self.bandwidth = check_positive("command.sensor_bandwidth", bandwidth)
        self.dt = check_positive("dt", dt)
        self.reset(q0, force0)

    def reset(self, q0, force0=None) -> None:
        F0 = np.zeros(3) if force0 is None else np.asarray(force0, dtype=float)
        self._q_filter = FirstOrderLowPass(self.bandwidth, self.dt, q0)
        self._F_filter = FirstOrderLowPass(self.bandwidth, self.dt, F0)
        p0 = self._estimate(np.asarray(q0, dtype=float), F0)
        self._derivative = FilteredDerivative(self.bandwidth, self.dt, p0)
        self._p = p0
        self._p_dot = np.zeros(3)

    def _estimate(self, q_f, F_f) -> np.ndarray:
        return self.kinematics.ee_position(q_f) + F_f / self.stiffness

    def update(self, q_meas: np.ndarray, F_meas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One sample of measurements -> (p̂_wrist [m], dp̂_wrist/dt [m/s])."""
        q_f = self._q_filter.update(q_meas)
        F_f = self._F_filter.update(F_meas)
        self._p = self._estimate(q_f, F_f)
        self._p_dot = self._derivative.update(self._p)
        return self._p.copy(), self._p_dot.copy()

    @property
    def position(self) -> np.ndarray:
        return self._p.copy()

    @property
    def velocity(self) -> np.ndarray:
        return self._p_dot.copy()

    @property
    def filtered_force(self) -> np.ndarray:
        return self._F_filter.output


class ReferenceGenerator:
    """qd driven by eq. 35, integrated at the sample time dt."""

    def __init__(self, kinematics: ArmKinematics, n: int, dt: float, psi: float = 5.0, damping: float = 0.02,
                 q_home: np.ndarray | None = None, nullspace_gain: float = 1.0, max_joint_speed: float = 4.0):
        self.kinematics = kinematics
        self.n = int(n)
        self.dt = check_positive("dt", dt)
        self.psi = check_positive("command.psi", psi)
        self.damping = check_positive("command.ik_damping", damping)
        self.nullspace_gain = check_positive("command.nullspace_gain", nullspace_gain, allow_zero=True)
        self.max_joint_speed = check_positive("command.max_joint_speed", max_joint_speed)
        self.q_home = np.zeros(self.n) if q_home is None else np.array(q_home, dtype=float)
        if self.q_home.shape != (self.n,):
            raise InvalidParameter("q_home", self.q_home.tolist(), f"{self.n} joint angles")
        self.reset(self.q_home)

    def reset(self, qd0) -> None:
        self._qd = np.array(qd0, dtype=float).reshape(self.n)
        self._qd_dot = np.zeros(self.n)
        self._qd_ddot = np.zeros(self.n)
        self._fresh = True  # no previous q̇d since the reset: q̈d is not defined across it

    @property
    def qd(self) -> np.ndarray:
        return self._qd.copy()

    def velocity(self, qd: np.ndarray, p_target: np.ndarray, p_target_dot: np.ndarray) -> np.ndarray:
        """q̇d solving J(qd) q̇d = ṗ − Ψ h by damped least squares (+ null-space pull for n > 3)."""
        p, J = self.kinematics.ee_position_and_jacobian(qd)
        # J⁺ (ṗ − Ψ (p − p_target)) + (I − J⁺ J) k (q_home − qd), capped at max_joint_speed (csrc/dls_kernel.c)
        vectors = [J, p, p_target, p_target_dot, qd]
        gains = (self.q_home, self.psi, self.damping, self.nullspace_gain if self.n > 3 else 0.0, self.max_joint_speed)
        try:
            return _dls_kernel.velocity(*vectors, *gains)
        except (TypeError, ValueError):  # an argument not a float64 C-contiguous array (another kinematics'): made so
            return _dls_kernel.velocity(*map(operand, vectors), *gains)

    def update(self, p_target: np.ndarray, p_target_dot: np.ndarray):
        """Reference now -> (qd, q̇d, q̈d); then qd advances by dt (explicit Euler: Ψ dt = 0.005).

        q̈d is the backward difference of q̇d, and 0 at the first sample after a reset: q̇d starts
        there with a step (following starts from rest), whose difference would be an impulse of
        up to ~2500 rad/s² that the model-based laws would feed forward as torque."""
        qd = self._qd
        qd_dot = self.velocity(qd, p_target, p_target_dot)
        self._qd_ddot = np.zeros(self.n) if self._fresh else (qd_dot - self._qd_dot) / self.dt
        self._fresh = False
        self._qd_dot = qd_dot
        self._qd = qd + self.dt * qd_dot
        return qd.copy(), qd_dot.copy(), self._qd_ddot.copy()
