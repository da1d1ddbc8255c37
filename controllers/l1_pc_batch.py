"""L1 with the piecewise-constant adaptation law (``l1-pc``), for B runs in lockstep.

The law the public L1 codes run on real flight controllers: instead of the gradient law with
projection [13–14], the estimate is recomputed once per sample T from the prediction error,

    η̂(kT) = Φ(T)⁻¹ e^{A_s T} r̃(kT),   Φ(T) = A_s⁻¹ (e^{A_s T} − I),

held over the sample, with the state predictor d r̂/dt = A_s r̂ + u − η̂ + (A_m − A_s) r (so that
r̃ = r̂ − r obeys d r̃/dt = A_s r̃ − η̂ + f against ṙ = A_m r + u − f) and the same C(s) as l1.
With η̂ so chosen, the part of r̃((k+1)T) that the last sample's r̃ would leave is cancelled: the
adaptation rate is set by the control period T, not by Γ (Γ is not used).

A_s = pc_pole I. For a constant f the law gives η̂ = e^{A_s T} f one sample after the error
appears, so |A_s| T ≪ 1 is what makes it recover f: the default −10 1/s gives e^{A_s T} = 0.990 at
T = 1 ms. (At the gradient law's predictor pole, −1902 1/s, it would be e^{−1.9} = 0.15: the
estimate would recover 15 % of f; measured on the paper's sinusoid: max RMS 1.18 rad against
0.096 at −10 1/s and 0.112 at −50 1/s.) Φ⁻¹ e^{A_s T} ≈ 1/T: a high-gain estimator, so l1-pc
comes close to the reference system (the Γ → ∞ limit) and leans on C(s) to filter its noise.
"""

from __future__ import annotations

import math

import numpy as np

from .batch_controller import check_rows
from .l1_batch import R, SG, U, UD, L1Batch
from .controller_config import ControllerConfig


class L1PCBatch(L1Batch):
    """The state rows of ``L1Batch`` with θ̂ ≡ 0 and σ̂ the held η̂; ρ is not used."""

    kind = "l1-pc"

    def _derive(self, k: int, c: ControllerConfig) -> None:
        super()._derive(k, c)
        if not hasattr(self, "_pc"):
            self._pc = np.zeros((self.B, 4))  # per run: e^{αT}, φ = (e^{αT} − 1)/α, Φ⁻¹ e^{αT}, a_m − α
        alpha = float(c.pc_pole)
        e = math.exp(alpha * self.dt)
        phi = math.expm1(alpha * self.dt) / alpha
        self._pc[k] = (e, phi, e / phi, c.a_m - alpha)

    def step(self, r: np.ndarray, *, u_pred: np.ndarray | None = None, f_true: np.ndarray | None = None,
             active: np.ndarray | None = None, joint=None):
        """One sample (see module doc); the same signature and outputs as ``L1Batch.step``."""
        check_rows("r", r, self._shape)
        x = self.x
        e, phi, gain, k_r = (self._pc[:, i, None] for i in range(4))
        r_tilde = x[:, R] - r
        u, u_dot = x[:, U].copy(), x[:, UD].copy()
        eta = gain * r_tilde  # the piecewise-constant law
        up = u if u_pred is None else u_pred
        new = np.empty_like(x)
        new[:, R] = e * x[:, R] + phi * (up - eta + k_r * r)
        new[:, 1] = 0.0
        new[:, SG] = eta
        new[:, U:] = np.matmul(self._Ad, x[:, U:]) + self._Bd[:, :, None] * eta[:, None, :]
        if active is None:
            self.x, self.r_tilde = new, r_tilde
        else:
            x[active] = new[active]
            self.r_tilde = np.where(active[:, None], r_tilde, self.r_tilde)
        return u, u_dot

