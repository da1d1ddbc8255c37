"""``slotine-li``: adaptive computed torque with the arm's real regressor, for B runs in lockstep.

Slotine & Li (1987): with q̇_r = q̇d − Λ e, q̈_r = q̈d − Λ ė and s = q̇ − q̇_r = ė + Λ e (L1's r),

    τ = Y(q, q̇, q̇_r, q̈_r) â − K_D s,   dâ/dt = −Γ_a Yᵀ s,

where Y θ = M(q) q̈_r + C(q, q̇) q̇_r + g(q) + D q̇_r is linear in the inertial parameters θ of
every link (the payload is part of the link carrying it), the rotor armatures and the joint
frictions (``DynamicsModel.passivity_regressor``; Pinocchio's joint-torque regressor in
``robots``). With C the Christoffel matrix, V = ½ sᵀ M s + ½ θ̃ᵀ Γ_a⁻¹ θ̃ gives V̇ = −sᵀ K_D s: s → 0
whatever â(0) (``controller.slotine_li.initial_fraction`` × the true θ; default 0, nothing known).
The estimate is integrated once per sample (explicit Euler). The step returns u = Y â; the −K_D s
part is the plant's continuous joint servo (``servo_gains`` = −K_D; ``ModelBasedBatch`` says why).

Γ_a = gamma_a I. Measured on the paper's sinusoid from â(0) = 0 (30 s, dt = 1 ms): see
``model_gains.SlotineLiGains`` for the default and docs/model.md#baselines for the numbers.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .batch_controller import check_rows
from .dynamics_model import DynamicsSource, JointState
from .controller_config import ControllerConfig
from .model_based import ModelBasedBatch


class SlotineLiBatch(ModelBasedBatch):
    kind = "slotine-li"

    def __init__(self, configs: Sequence[ControllerConfig], n: int, dt: float, dynamics: DynamicsSource):
        self.model = dynamics(1.0)  # the exact regressor structure; θ_true only for â(0)
        self.theta_true = np.array(self.model.parameters, dtype=float)
        self.theta_hat = np.zeros((len(configs), self.model.n_parameters))
        self._gains = np.zeros((len(configs), 3))  # per run: gamma_a, k_d, lam
        super().__init__(configs, n, dt, dynamics)
        for k, c in enumerate(configs):
            self.set_config(k, c)

    def reset(self, r0, runs=slice(None)) -> None:
        """â = initial_fraction × θ_true for ``runs``."""
        super().reset(r0, runs)
        fraction = np.array([c.slotine_li.initial_fraction for c in self.configs])[runs]
        self.theta_hat[runs] = np.multiply.outer(fraction, self.theta_true)

    def set_config(self, k: int, config: ControllerConfig) -> None:
        """New gains for run k; the estimate â carries over."""
        super().set_config(k, config)
        g = config.slotine_li
        self._gains[k] = (g.gamma_a, g.k_d, config.lam)

    def servo_gains(self) -> np.ndarray:
        """−K_D per run: the plant closes −K_D s continuously."""
        return -self._gains[:, 1].copy()

    def step(self, r, *, u_pred=None, f_true=None, active=None, joint: JointState | None = None):
        check_rows("r", r, self._shape)
        joint = self._joint(joint)
        rows = slice(None) if active is None else np.flatnonzero(active)
        gamma_a, lam = self._gains[rows, 0, None], self._gains[rows, 2, None]
        q, v, s = joint.q[rows], joint.v[rows], r[rows]
        v_r = joint.qd_dot[rows] - lam * (q - joint.qd[rows])
        a_r = joint.qd_ddot[rows] - lam * (v - joint.qd_dot[rows])
        Y = self.model.passivity_regressor(q, v, v_r, a_r)
        theta = self.theta_hat[rows]
        tau = np.einsum("bij,bj->bi", Y, theta)  # + the servo's −K_D s (servo_gains)
        self.theta_hat[rows] = theta - self.dt * gamma_a * np.einsum("bij,bi->bj", Y, s)
        return self._hold(tau, rows)
