"""RigidBodyDynamics: the model a model-based controller is given (inverse dynamics and its regressor).

The plant integrates M(q) q̈ + C(q, q̇) q̇ + g(q) + D q̇ = τ with M including the rotor armature and
D the viscous joint friction (``BatchPlant``). This class gives the same left-hand side for B
states through Pinocchio, in the robot's public joint order:

- ``inverse_dynamics(q, v, a)`` = ``pin.rnea`` (armature included) + D v;
- ``regressor(q, v, a)`` Y with Y θ = the same, from ``pin.computeJointTorqueRegressor`` (10
  inertial parameters per body, Pinocchio's order m, m c, I) and two columns per joint for the
  armature (diag a) and the friction (diag v): θ = [bodies…, armature, friction];
- ``passivity_regressor(q, v, v_r, a_r)`` Y with Y θ = M a_r + C(q, v) v_r + g + D v_r, the
  regressor of Slotine–Li's law, where C is the Christoffel-symbol Coriolis matrix (the one with
  Ṁ − 2C skew-symmetric). C(q, v) w is symmetric and bilinear in (v, w), so it is the polarisation
  of the Coriolis vector h(x) = C(q, x) x: C(q, v) w = ¼ (h(v + w) − h(v − w)), which takes two
  regressor evaluations at zero acceleration (gravity cancels in the difference).

``payload_scale`` builds a deliberately wrong model: the payload's inertial parameters scaled
(1.2: the model believes a 20 % heavier payload). Only robots with a payload (the paper's arm)
accept a scale other than 1.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .errors import DimensionError, RobotError
from .model import Robot

BODY_PARAMETERS = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")  # Pinocchio's order


class RigidBodyDynamics:
    """Inverse dynamics and regressors of one robot model for B states (arrays (B, n), public order)."""

    def __init__(self, robot: Robot, payload_scale: float = 1.0):
        scale = float(payload_scale)
        if not (math.isfinite(scale) and scale >= 0.0):
            raise RobotError(f"payload_scale: expected a finite number >= 0, got {payload_scale!r}")
        self.robot = robot
        self.payload_scale = scale
        self.model = pin.Model(robot.model)  # a copy: the scaled payload must not reach the plant
        if scale != 1.0:
            if robot.payload is None:
                raise RobotError(f"payload_scale: robot {robot.name!r} has no payload to scale "
                                 f"(only the paper arm has one); expected 1, got {payload_scale!r}")
            joint, inertia = robot.payload
            theta = self.model.inertias[joint].toDynamicParameters() + (scale - 1.0) * inertia.toDynamicParameters()
            self.model.inertias[joint] = pin.Inertia.FromDynamicParameters(theta)
        self.data = self.model.createData()
        self.nv = robot.nv
        self.n_bodies = self.model.njoints - 1
        self.n_parameters = 10 * self.n_bodies + 2 * self.nv
        body = np.concatenate([self.model.inertias[j].toDynamicParameters() for j in range(1, self.model.njoints)])
        armature = robot.to_public(self.model.armature)
        self.friction = np.array(robot.friction, dtype=float)  # [N m s/rad] public order
        self._parameters = np.concatenate((body, armature, self.friction))
        self._parameters.setflags(write=False)

    @property
    def parameters(self) -> np.ndarray:
        """θ of this model (read-only): bodies' inertial parameters, armature, friction (see module doc)."""
        return self._parameters

    def parameter_names(self) -> list[str]:
        names = [f"{self.model.names[j]}.{p}" for j in range(1, self.model.njoints) for p in BODY_PARAMETERS]
        return names + [f"{j}.armature" for j in self.robot.joint_names] + [f"{j}.friction" for j in self.robot.joint_names]

    def _states(self, *arrays) -> list[np.ndarray]:
        out = []
        for x in arrays:
            x = np.asarray(x, dtype=float)
            if x.ndim != 2 or x.shape[1] != self.nv:
                raise DimensionError(f"{self.robot.name}: joint batch", self.nv, x.shape)
            out.append(self.robot.to_pin(x))
        if len({x.shape[0] for x in out}) != 1:
            raise RobotError(f"{self.robot.name}: joint batches of different lengths {[x.shape for x in out]}")
        return out

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """τ = M(q) a + C(q, v) v + g(q) + D v [N m], (B, n) public order."""
        qp, vp, ap = self._states(q, v, a)
        tau = np.empty_like(qp)
        for k in range(qp.shape[0]):
            tau[k] = pin.rnea(self.model, self.data, qp[k], vp[k], ap[k])
        return self.robot.to_public(tau) + self.friction * np.asarray(v, dtype=float)

    def _body_regressor(self, q, v, a) -> np.ndarray:
        """(B, n, 10 n_bodies), rows in public order, from Pinocchio-ordered q, v, a."""
        Y = np.empty((q.shape[0], self.nv, 10 * self.n_bodies))
        for k in range(q.shape[0]):
            Y[k] = pin.computeJointTorqueRegressor(self.model, self.data, q[k], v[k], a[k])
        return Y[:, self.robot.pin_index] if not np.array_equal(self.robot.pin_index, np.arange(self.nv)) else Y

    def _joint_columns(self, a, v) -> np.ndarray:
        """The armature (diag a) and friction (diag v) columns, (B, n, 2n), public order."""
        eye = np.eye(self.nv)
        return np.concatenate((eye * np.asarray(a)[:, :, None], eye * np.asarray(v)[:, :, None]), axis=2)

    def regressor(self, q, v, a) -> np.ndarray:
        """Y(q, v, a) (B, n, p) with Y θ = ``inverse_dynamics(q, v, a)``."""
        qp, vp, ap = self._states(q, v, a)
        return np.concatenate((self._body_regressor(qp, vp, ap), self._joint_columns(a, v)), axis=2)

    def passivity_regressor(self, q, v, v_r, a_r) -> np.ndarray:
        """Y(q, v, v_r, a_r) (B, n, p) with Y θ = M(q) a_r + C(q, v) v_r + g(q) + D v_r (module doc)."""
        qp, vp, wp, ap = self._states(q, v, v_r, a_r)
        zero = np.zeros_like(qp)
        body = (self._body_regressor(qp, zero, ap)
                + 0.25 * (self._body_regressor(qp, vp + wp, zero) - self._body_regressor(qp, vp - wp, zero)))
        return np.concatenate((body, self._joint_columns(a_r, v_r)), axis=2)
