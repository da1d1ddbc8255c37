"""Plant: the rigid-body dynamics of a robot, advanced with Pinocchio's ABA.

    M(q) q̈ + C(q, q̇) q̇ + G(q) = τ_servo + τ_ext − B q̇

Base motion enters as apparent gravity g_eff = g − a_base (exact for a translating base).
The joint torque during one call of ``step`` is

    τ_servo(s) = τ_ff + s τ_ff_rate − K q − D q̇       (s ∈ [0, dt) the time into the call)

i.e. a feed-forward held (or ramped) over the control period plus a continuous joint-space
stiffness K and damping D, as a fast joint servo closes them. The damping of the servo and of
the viscous friction B makes the loop stiff where the inertia is small (the paper arm's yaw
joint at the upright pose: |pole| ≈ D / I ≈ 1e4 rad/s), so the velocity is advanced linearly
implicitly in the damping: (M + h (D + B)) Δv = h (τ(q, v) − nle(q, v)). ABA solves
(M + diag(armature)) exactly, so the step is one ``pin.aba`` call on a model copy whose armature
is the robot's plus h (D + B); positions follow by the semi-implicit update q ← q + h v⁺.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import RobotError
from .model import Robot


class Plant:
    """State (q, v) of a robot, in Pinocchio order inside; public order at the interface."""

    def __init__(self, robot: Robot, q0=None, v0=None, gravity_world=None):
        self.robot = robot
        self.model = pin.Model(robot.model)  # own copy: gravity and armature are set per step
        self.data = self.model.createData()
        self._armature0 = np.array(robot.model.armature, dtype=float)
        self._friction_pin = robot.to_pin(robot.friction)
        self._gravity0 = np.array(robot.model.gravity.linear if gravity_world is None else gravity_world, dtype=float)
        self._tau_ext = np.zeros(robot.nv)
        self._a_pin = np.zeros(robot.nv)
        self.t = 0.0  # [s]
        self.set_servo(0.0, 0.0)
        self.reset(robot.home if q0 is None else q0, v0)

    # -- state -------------------------------------------------------------------------------
    def reset(self, q0, v0=None, t: float = 0.0) -> None:
        self._q = self.robot.to_pin(self.robot.check_vector(q0, "q0"))
        self._v = self.robot.to_pin(np.zeros(self.robot.nv) if v0 is None else self.robot.check_vector(v0, "v0"))
        self._a_pin = np.zeros(self.robot.nv)
        self.t = float(t)

    @property
    def q(self) -> np.ndarray:
        """Joint positions [rad], public order (a copy)."""
        return self.robot.to_public(self._q)

    @property
    def v(self) -> np.ndarray:
        """Joint velocities [rad/s], public order (a copy)."""
        return self.robot.to_public(self._v)

    @property
    def a(self) -> np.ndarray:
        """Joint accelerations [rad/s²] of the last sub-step, public order (a copy)."""
        return self.robot.to_public(self._a_pin)

    @property
    def q_pin(self) -> np.ndarray:
        return self._q.copy()

    # -- inputs ------------------------------------------------------------------------------
    def set_base_acceleration(self, a_world_base: np.ndarray) -> None:
        """Acceleration of the (translating) base [m/s²]: the dynamics see g − a_base."""
        self.model.gravity.linear = self._gravity0 - np.asarray(a_world_base, dtype=float)

    def set_external_torque(self, tau_public: np.ndarray) -> None:
        """External joint torque [N m] (e.g. Jᵀ F of an interaction force), held until changed."""
        self._tau_ext = self.robot.to_pin(tau_public)

    # -- dynamics ----------------------------------------------------------------------------
    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """q̈ = ABA(q, v, τ) for the robot's own model (no servo damping), public order."""
        r = self.robot
        a = pin.aba(r.model, self.data, r.to_pin(q), r.to_pin(v), r.to_pin(tau))
        return r.to_public(a)

    def set_servo(self, stiffness=0.0, damping=0.0) -> None:
        """Continuous joint servo τ = … − K q − D q̇ (public order, or one number for all joints)."""
        nv = self.robot.nv
        K = self.robot.to_pin(np.broadcast_to(np.asarray(stiffness, dtype=float), (nv,)))
        D = self.robot.to_pin(np.broadcast_to(np.asarray(damping, dtype=float), (nv,)))
        if np.any(~np.isfinite(K)) or np.any(~np.isfinite(D)) or np.any(D < 0):
            raise RobotError(f"plant servo: expected finite stiffness and damping >= 0, got {stiffness!r}, {damping!r}")
        self._K = K
        self._D = D + self._friction_pin
        self._has_K = bool(np.any(K))
        self._has_D = bool(np.any(self._D))
        self._armature_key = None

    def step(self, dt: float, tau_ff, tau_ff_rate=None, substeps: int = 1) -> None:
        """Advance by dt [s] in ``substeps`` equal sub-steps (public-order torques, see module doc)."""
        if substeps < 1 or not dt > 0.0:
            raise RobotError(f"plant step: expected dt > 0 and substeps >= 1, got dt={dt!r}, substeps={substeps!r}")
        r = self.robot
        h = dt / substeps
        if h != self._armature_key:
            self.model.armature = self._armature0 + h * self._D
            self._armature_key = h
        ff = r.to_pin(tau_ff)
        ff += self._tau_ext
        rate = None if tau_ff_rate is None else r.to_pin(tau_ff_rate) * h
        model, data, q, v = self.model, self.data, self._q, self._v
        K, D, has_K, has_D = self._K, self._D, self._has_K, self._has_D
        for k in range(substeps):
            tau = ff if rate is None else ff + (k + 0.5) * rate
            if has_K:
                tau = tau - K * q
            if has_D:
                tau = tau - D * v
            a = pin.aba(model, data, q, v, tau)
            v = v + h * a
            q = q + h * v
        self._q, self._v, self._a_pin = q, v, a
        self.t += dt

    def is_finite(self) -> bool:
        return bool(np.all(np.isfinite(self._q)) and np.all(np.isfinite(self._v)))
