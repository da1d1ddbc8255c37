"""``computed-torque``: the model-based ideal, for B runs in lockstep (``docs/model.md#baselines``).

With the model's inverse dynamics ID(q, q̇, a) = M̂ a + Ĉ q̇ + ĝ + D̂ q̇ (``DynamicsModel``),

    τ = ID(q, q̇, q̈_ref),   q̈_ref = q̈d − Λ (q̇ − q̇d) + A_m r,   r = ė + Λ e,

so with the exact model q̈ = q̈_ref, i.e. ṙ = A_m r: the same error dynamics as L1's target,
reached by cancelling the dynamics instead of estimating them. ``controller.computed_torque.
payload_scale`` gives the model a wrong payload (1.2: 20 % heavier), to see what a model error
costs. Note that A_m acts here on accelerations (a torque M̂ A_m r), where L1's u_T = u + A_m r
applies it as a torque: with the paper arm's small inertias the same A_m is a much softer servo,
so a model error shows strongly. The torque is computed whole and held as ``ModelBasedBatch`` says.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .dynamics_model import DynamicsSource, JointState
from .l1_config import L1Config
from .model_based import ModelBasedBatch


class ComputedTorqueBatch(ModelBasedBatch):
    kind = "computed-torque"

    def __init__(self, configs: Sequence[L1Config], n: int, dt: float, dynamics: DynamicsSource):
        self._models: list = [None] * len(configs)
        super().__init__(configs, n, dt, dynamics)
        for k, c in enumerate(configs):
            self.set_config(k, c)

    def servo_gains(self) -> np.ndarray:
        """No torque-level gain on r: the law computes the whole torque (u_T = u)."""
        return np.zeros(self.B)

    def set_config(self, k: int, config: L1Config) -> None:
        super().set_config(k, config)
        self._models[k] = self._dynamics(config.computed_torque.payload_scale)

    def step(self, r, *, u_pred=None, f_true=None, active=None, joint: JointState | None = None):
        joint = self._joint(joint)
        lam = np.array([c.lam for c in self.configs])[:, None]
        a_m = np.array([c.a_m for c in self.configs])[:, None]
        a_ref = joint.qd_ddot - lam * (joint.v - joint.qd_dot) + a_m * r
        rows = np.arange(self.B) if active is None else np.flatnonzero(active)
        tau = np.empty((rows.size, self.n))
        for model in {id(m): m for m in self._models}.values():  # runs that share a model: one call
            mine = np.array([self._models[k] is model for k in rows], dtype=bool)
            if mine.any():
                sel = rows[mine]
                tau[mine] = model.inverse_dynamics(joint.q[sel], joint.v[sel], a_ref[sel])
        return self._hold(tau, rows)
