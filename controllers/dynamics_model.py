"""What a model-based controller is given: a robot's dynamics (``DynamicsModel``) and the joint state.

The controllers package imports no robot library: a model-based controller (``computed-torque``,
``slotine-li``) receives at construction a *source* of models, ``dynamics(payload_scale)`` →
``DynamicsModel``, which ``robots.RigidBodyDynamics`` implements with Pinocchio. So the control laws
stay numpy code testable against any model with these methods, and Pinocchio stays in ``robots/``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np


class DynamicsModel(Protocol):
    """A robot's inverse dynamics and regressors for B states (arrays (B, n), public joint order)."""

    nv: int
    n_parameters: int

    @property
    def parameters(self) -> np.ndarray:
        """θ (p,) of this model: Y θ = the model's torque."""

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """τ = M(q) a + C(q, v) v + g(q) + D v [N m]."""

    def passivity_regressor(self, q: np.ndarray, v: np.ndarray, v_r: np.ndarray, a_r: np.ndarray) -> np.ndarray:
        """Y (B, n, p) with Y θ = M(q) a_r + C(q, v) v_r + g(q) + D v_r (Christoffel C)."""


DynamicsSource = Callable[[float], DynamicsModel]  # payload_scale -> the model (1.0: the exact one)


@dataclass(frozen=True, eq=False)
class JointState:
    """The measured joint state and the reference at one sample, each (B, n): q [rad], v [rad/s]
    (with the velocity noise), qd [rad], qd_dot [rad/s], qd_ddot [rad/s²]."""

    q: np.ndarray
    v: np.ndarray
    qd: np.ndarray
    qd_dot: np.ndarray
    qd_ddot: np.ndarray
