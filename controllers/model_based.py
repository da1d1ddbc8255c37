"""What the model-based controllers share: a model source, the joint state, the hold of their torque.

``computed-torque`` and ``slotine-li`` compute their torque each period from the model; the part
that is a torque-level gain on r is closed continuously by the plant's joint servo, as L1's A_m r
is (``servo_gains``: −K_D for Slotine–Li — its K_D s, sampled at 1 kHz, would be unstable on the
paper arm's yaw joint, whose inertia is 5e-4 kg m² with the arm upright: K_D / M = 1e4 1/s — and 0
for computed torque, whose feedback M̂ (A_m r − Λ ė) is an acceleration). The sampled torque is
ramped over the period at the rate of its last two samples, (τ_k − τ_{k−1}) / T: a first-order
hold by extrapolation. Measured on the paper's sinusoid with computed torque and the exact model
(q(0) = qd(0), T = 1 ms): max RMS error 1.53e-3 rad with a zero-order hold, 1.51e-3 with this ramp
at the default 2 plant sub-steps and 3.8e-4 at 8 — the residual is the plant integrator's O(h),
which a hold cannot remove; the zero-order hold's error is O(T) and stays (docs/model.md#baselines).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .batch_baselines import BaselineBatch
from .dynamics_model import DynamicsSource, JointState
from .errors import InvalidParameter
from .controller_config import ControllerConfig


class ModelBasedBatch(BaselineBatch):
    """A batched law given ``dynamics`` (payload_scale → ``DynamicsModel``) that reads a ``JointState``."""

    needs_model = True

    def __init__(self, configs: Sequence[ControllerConfig], n: int, dt: float, dynamics: DynamicsSource):
        self._dynamics = dynamics
        self._u = np.zeros((len(configs), int(n)))  # the torque last returned, per run
        self._held = np.zeros(len(configs), dtype=bool)  # runs with a previous sample to ramp from
        super().__init__(configs, n, dt)

    def reset(self, r0, runs=slice(None)) -> None:
        super().reset(r0, runs)
        self._u[runs] = 0.0
        self._held[runs] = False

    def u_now(self) -> np.ndarray:
        return self._u.copy()

    def _joint(self, joint: JointState | None) -> JointState:
        if joint is None:
            raise InvalidParameter("joint", None, f"the JointState: {self.kind} needs_model (the engine supplies it)")
        return joint

    def _hold(self, tau: np.ndarray, rows) -> tuple[np.ndarray, np.ndarray]:
        """(u, u̇) for the engine: ``tau`` for ``rows`` (the others keep their last torque), ramped
        at the rate of the last two samples (0 at a run's first sample)."""
        u = self._u.copy()
        u[rows] = tau
        rate = np.where(self._held[:, None], (u - self._u) / self.dt, 0.0)
        self._held[rows] = True
        self._u = u
        return u.copy(), rate
