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

The equations live in ``BatchPlant`` (robots/batch_plant.py); a Plant is one run of it (B = 1,
the per-run ``pin.aba`` path), with vectors instead of (1, nv) rows at its interface.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .batch_plant import BatchPlant
from .model import Robot


class Plant:
    """State (q, v) of a robot in its public joint order (Pinocchio's only inside the dynamics)."""

    def __init__(self, robot: Robot, q0=None, v0=None, gravity_world=None):
        self.robot = robot
        self.data = robot.model.createData()  # for forward_dynamics on the robot's own model
        q0 = robot.check_vector(robot.home if q0 is None else q0, "q0")
        v0 = None if v0 is None else robot.check_vector(v0, "v0")
        self._batch = BatchPlant(robot, q0[None, :], None if v0 is None else v0[None, :],
                                 gravity_world=gravity_world, method="loop")

    # -- state -------------------------------------------------------------------------------
    def reset(self, q0, v0=None, t: float = 0.0) -> None:
        q0 = self.robot.check_vector(q0, "q0")
        v0 = None if v0 is None else self.robot.check_vector(v0, "v0")
        self._batch.reset(q0[None, :], None if v0 is None else v0[None, :], t)

    @property
    def t(self) -> float:
        """Time [s] since the last reset."""
        return float(self._batch.t[0])

    @property
    def q(self) -> np.ndarray:
        """Joint positions [rad], public order (a copy)."""
        return self._batch.q[0]

    @property
    def v(self) -> np.ndarray:
        """Joint velocities [rad/s], public order (a copy)."""
        return self._batch.v[0]

    @property
    def a(self) -> np.ndarray:
        """Joint accelerations [rad/s²] of the last sub-step, public order (a copy)."""
        return self._batch.a[0]

    @property
    def q_pin(self) -> np.ndarray:
        return self._batch.q_pin[0]

    # -- inputs ------------------------------------------------------------------------------
    def set_base_acceleration(self, a_world_base: np.ndarray) -> None:
        """Acceleration of the (translating) base [m/s²]: the dynamics see g − a_base."""
        self._batch.set_base_acceleration(a_world_base)

    def set_external_torque(self, tau_public: np.ndarray) -> None:
        """External joint torque [N m] (e.g. Jᵀ F of an interaction force), held until changed."""
        self._batch.set_external_torque(tau_public)

    # -- dynamics ----------------------------------------------------------------------------
    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """q̈ = ABA(q, v, τ) for the robot's own model (no servo damping), public order."""
        r = self.robot
        a = pin.aba(r.model, self.data, r.to_pin(q), r.to_pin(v), r.to_pin(tau))
        return r.to_public(a)

    def set_servo(self, stiffness=0.0, damping=0.0) -> None:
        """Continuous joint servo τ = … − K q − D q̇ (public order, or one number for all joints)."""
        self._batch.set_servo(stiffness, damping)

    def step(self, dt: float, tau_ff, tau_ff_rate=None, substeps: int = 1) -> None:
        """Advance by dt [s] in ``substeps`` equal sub-steps (public-order torques, see module doc)."""
        self._batch.step(dt, tau_ff, tau_ff_rate, substeps)

    def is_finite(self) -> bool:
        return bool(self._batch.is_finite()[0])
