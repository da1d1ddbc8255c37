"""B runs of the sampled L1 controller in lockstep (eqs. 12–15 of ``docs/model.md``).

The one implementation of the closed-form sampled law (a ``BatchController``; a single run is a
batch of one): this class holds the parameters and the state, and each sample is one call of the
compiled kernel ``controllers._l1_kernel.step`` (csrc/l1_kernel.c; docs/measurements.md#single-run-speed
says why compiled), for every B. Each run has its own parameters (Γ, a_m, K_sp, ωc, ζ, Λ, bounds,
regressor) and its own state x = [r̂; θ̂; σ̂; u; u̇] (rows of a (B, 5, n) array) and ρ (B,).

For r, u, ρ held over the sample, (r̂, η̂ = θ̂ ρ + σ̂) obeys r̂' = α r̂ − η̂ + u + k r, η̂' = κ (r̂ − r)
with α = a_m − k and κ = Γ p (π_θ ρ² + π_σ), π the projection's scale factors held over the sample
(π = 1 inside the projection's free region, where |θ̂|, |σ̂| < bound / √(1 + ε)). With
exp([[α, −1], [κ, 0]] dt) = [[a11, a12], [a21, a22]], x1 = r̂ − r and x2 = η̂ − (a_m r + u):
r̂⁺ = r + a11 x1 + a12 x2, Δη̂ = a21 x1 + (a22 − 1) x2, θ̂ and σ̂ take their shares Γ p ρ π_θ Δη̂ / κ
and Γ p π_σ Δη̂ / κ (clipped to their bounds where the projection acts), then C(s):
(u, u̇)⁺ = Ad (u, u̇) + Bd η̂⁺. P solves A_mᵀ P + P A_m = −I, i.e. P = −1 / (2 a_m).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from . import _l1_kernel
from .batch_controller import check_rows
from .errors import InvalidParameter
from .filters import SecondOrderLowPass
from .controller_config import ControllerConfig
from .kernel_operands import operand

# rows of the stacked state x = [r̂; θ̂; σ̂; u; u̇] that the closed-form map acts on
R, TH, SG, U, UD = range(5)


class L1Batch:
    """The sampled L1 law for B runs of n joints; ``step(r, u_pred)`` advances every active run."""

    def __init__(self, configs: Sequence[ControllerConfig], n: int, dt: float):
        if not configs:
            raise InvalidParameter("configs", configs, "at least one ControllerConfig")
        self.B, self.n, self.dt = len(configs), int(n), float(dt)
        self.configs = list(configs)
        self._shape = (self.B, self.n)
        for name in ("gp", "alpha", "a_m", "inner", "theta_bound", "sigma_bound", "epsilon"):
            setattr(self, f"_{name}", np.zeros(self.B))
        self._running_max = np.zeros(self.B, dtype=bool)
        self._Ad = np.zeros((self.B, 2, 2))
        self._Bd = np.zeros((self.B, 2))
        self._par = np.zeros((self.B, 14))  # the kernel's row per run (csrc/l1_kernel.c), packed by _pack
        self._par_stale = True
        for k, c in enumerate(configs):
            self._derive(k, c)
        self.reset(np.zeros((self.B, self.n)))

    # -- parameters -----------------------------------------------------------------------------
    def _derive(self, k: int, c: ControllerConfig) -> None:
        self._gp[k] = c.gamma * c.p
        self._alpha[k] = c.a_m - c.predictor_gain  # the prediction error's pole [1/s]
        self._a_m[k] = c.a_m
        # |θ̂|, |σ̂| below this: the projection is the identity (f ≤ 0 for both bounds)
        self._inner[k] = min(c.theta_bound, c.sigma_bound) / math.sqrt(1.0 + c.projection_epsilon)
        self._theta_bound[k], self._sigma_bound[k] = c.theta_bound, c.sigma_bound
        self._epsilon[k] = c.projection_epsilon
        self._running_max[k] = c.regressor == "running-max"
        self._Ad[k], self._Bd[k] = SecondOrderLowPass(c.omega_c, c.zeta, self.dt, 1).transition
        self._par_stale = True  # packed at the next step (a subclass's _derive may still change Ad, Bd)

    def _pack(self) -> None:
        """The kernel's parameter rows: Γp, α, a_m, inner, θ and σ bounds, ε, running max, Ad, Bd."""
        cols = (self._gp, self._alpha, self._a_m, self._inner, self._theta_bound, self._sigma_bound, self._epsilon,
                self._running_max.astype(float))
        self._par = np.ascontiguousarray(np.column_stack(cols + (self._Ad.reshape(self.B, 4), self._Bd)))
        self._par_stale = False

    def set_config(self, k: int, config: ControllerConfig) -> None:
        """Change run k's parameters live; its estimates and C(s)'s state (u, u̇) carry over."""
        self.configs[k] = config
        self._derive(k, config)

    # -- state ----------------------------------------------------------------------------------
    def reset(self, r0: np.ndarray, runs=slice(None)) -> None:
        """r̂ = r0, θ̂ = σ̂ = 0, C(s) at rest, ρ = 0 for ``runs``."""
        if not hasattr(self, "x"):
            self.x = np.zeros((self.B, 5, self.n))
            self.rho = np.zeros(self.B)
            self.r_tilde = np.zeros((self.B, self.n))
        self.x[runs] = 0.0
        self.x[runs, R] = np.asarray(r0, dtype=float)[runs] if np.ndim(r0) == 2 else r0
        self.rho[runs] = 0.0
        self.r_tilde[runs] = 0.0

    def reinit_predictor(self, k: int, r: np.ndarray) -> None:
        """r̂ = r for run k (a switch to static positioning makes r jump; r̃ must not)."""
        self.x[k, R] = r
        self.r_tilde[k] = 0.0

    def u_now(self) -> np.ndarray:
        """C(s)'s output now, (B, n): the u the next step returns."""
        return self.x[:, U].copy()

    def eta_hat(self) -> np.ndarray:
        """η̂ = θ̂ ρ + σ̂ of the current state, (B, n)."""
        try:
            return _l1_kernel.eta(self.x, self.rho)
        except (TypeError, ValueError):  # a state not float64 C-contiguous (written from outside): made so
            return _l1_kernel.eta(operand(self.x), operand(self.rho))

    def servo_gains(self) -> np.ndarray:
        """A_m per run: u_T = u + A_m r, the A_m r part closed continuously by the plant."""
        return self._a_m.copy()

    # -- one sample -----------------------------------------------------------------------------
    kind = "l1"
    needs_true_f = False
    needs_model = False

    def step(self, r: np.ndarray, *, u_pred: np.ndarray | None = None, f_true: np.ndarray | None = None,
             active: np.ndarray | None = None, joint=None):
        """One sample of every active run: r (B, n) measured now; returns (u, u̇) (B, n) to hold
        over [t, t + dt) — C(s)'s output now, which does not see this sample's η̂ (strictly proper).

        ``u_pred`` (B, n): the u each predictor sees (None: its own u); ``f_true`` and ``joint`` are
        not read (the reference system's, the model-based laws'). Inactive runs keep their state.
        """
        if r.__class__ is not np.ndarray or r.shape != self._shape:
            check_rows("r", r, self._shape)
        if self._par_stale:
            self._pack()
        try:
            self.x, self.rho, self.r_tilde, u, u_dot = _l1_kernel.step(self._par, self.x, self.rho, self.r_tilde, r,
                                                                       u_pred, active, self.dt)
        except (TypeError, ValueError):  # an operand not float64 C-contiguous: made so, then checked by the kernel
            self.x, self.rho, self.r_tilde, u, u_dot = _l1_kernel.step(
                self._par, operand(self.x), operand(self.rho), operand(self.r_tilde), operand(r),
                None if u_pred is None else operand(u_pred),
                None if active is None else np.ascontiguousarray(active, dtype=bool), self.dt)
        return u, u_dot
