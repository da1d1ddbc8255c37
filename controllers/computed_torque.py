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

from .batch_controller import check_rows
from .dynamics_model import DynamicsSource, JointState
from .controller_config import ControllerConfig
from .model_based import ModelBasedBatch


class ComputedTorqueBatch(ModelBasedBatch):
    kind = "computed-torque"

    def __init__(self, configs: Sequence[ControllerConfig], n: int, dt: float, dynamics: DynamicsSource):
        self._models: list = [None] * len(configs)
        self._gains = np.zeros((len(configs), 2))  # per run: lam, a_m (read every step: kept, not rebuilt)
        super().__init__(configs, n, dt, dynamics)
        for k, c in enumerate(configs):
            self.set_config(k, c)

    def servo_gains(self) -> np.ndarray:
        """No torque-level gain on r: the law computes the whole torque (u_T = u)."""
        return np.zeros(self.B)

    def set_config(self, k: int, config: ControllerConfig) -> None:
        super().set_config(k, config)
        self._models[k] = self._dynamics(config.computed_torque.payload_scale)
        self._gains[k] = (config.lam, config.a_m)
        groups: dict[int, list] = {}
        for run, model in enumerate(self._models):
            if model is not None:
                groups.setdefault(id(model), [model, []])[1].append(run)
        self._groups = [(model, np.array(runs)) for model, runs in groups.values()]  # runs sharing one model

    def step(self, r, *, u_pred=None, f_true=None, active=None, joint: JointState | None = None):
        check_rows("r", r, self._shape)
        joint = self._joint(joint)
        lam, a_m = self._gains[:, :1], self._gains[:, 1:]
        a_ref = joint.qd_ddot - lam * (joint.v - joint.qd_dot) + a_m * r
        tau = np.zeros((self.B, self.n))
        for model, runs in self._groups:  # runs that share a model: one call
            sel = runs if active is None else runs[active[runs]]
            if sel.size:
                tau[sel] = model.inverse_dynamics(joint.q[sel], joint.v[sel], a_ref[sel])
        rows = np.arange(self.B) if active is None else np.flatnonzero(active)
        return self._hold(tau[rows], rows)
