"""B runs of the sampled L1 controller in lockstep (eqs. 12–15 of ``docs/model.md``).

The one implementation of the closed-form sampled law (a ``BatchController``; a single run is a
batch of one). Each
run has its own parameters (Γ, a_m, K_sp, ωc, ζ, Λ, bounds, regressor) and its own state
x = [r̂; θ̂; σ̂; u; u̇] (rows of a (B, 5, n) array) and ρ (B,).

Inside the projection's free region, and for r, u, ρ held over the sample, one sample is affine
in the stacked state: x⁺ = A(ρ) x + b(ρ) r (+ w(ρ) u_pred when the predictor is fed another u).
Each run's (A, b, w) is rebuilt only when its ρ changes (the running maximum changes rarely) and
kept as one matrix [A | b] ([A | b | w]) applied to [x; r] ([x; r; u_pred]): one stacked product.
Where the projection acts, the same closed form runs per joint with the projection's scale
factors π held over the sample. P solves A_mᵀ P + P A_m = −I, i.e. P = −1 / (2 a_m).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .batch_controller import check_rows
from .errors import InvalidParameter
from .filters import SecondOrderLowPass
from .controller_config import ControllerConfig
from .projection import projection

_max = np.maximum.reduce  # ndarray.max without its Python wrapper (the hot path's reductions)

# rows of the stacked state x = [r̂; θ̂; σ̂; u; u̇] that the closed-form map acts on
R, TH, SG, U, UD = range(5)


def transition(alpha, kappa, dt: float):
    """exp([[α, −1], [κ, 0]] dt) as (a11, a12, a21, a22), elementwise over arrays that broadcast.

    Sylvester's formula exp(M dt) = c0 I + c1 M over the eigenvalues λ = (α ± √(α² − 4κ)) / 2
    (complex when 4κ > α²), with the repeated-root limit where they coincide.
    """
    alpha, kappa = np.broadcast_arrays(np.asarray(alpha, dtype=float), np.asarray(kappa, dtype=float))
    disc = np.sqrt((alpha * alpha - 4.0 * kappa).astype(complex))
    l1, l2 = 0.5 * (alpha + disc), 0.5 * (alpha - disc)
    repeated = np.abs(l1 - l2) < 1e-9 * np.maximum(1.0, np.abs(alpha))
    with np.errstate(divide="ignore", invalid="ignore"):
        e1, e2 = np.exp(l1 * dt), np.exp(l2 * dt)
        c0 = ((l1 * e2 - l2 * e1) / (l1 - l2)).real
        c1 = ((e1 - e2) / (l1 - l2)).real
    if np.any(repeated):
        e = np.exp(0.5 * alpha * dt)
        c0 = np.where(repeated, e * (1.0 - 0.5 * alpha * dt), c0)
        c1 = np.where(repeated, e * dt, c1)
    return c0 + c1 * alpha, -c1, c1 * kappa, c0


def _scale(projected: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Proj(θ, y) / y, with 1 where y = 0."""
    nonzero = y != 0.0
    return np.where(nonzero, projected / np.where(nonzero, y, 1.0), 1.0)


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
        self._Ab = np.zeros((self.B, 5, 6))  # [A | b]: x⁺ = [A | b] [x; r] (u_pred folded into A)
        self._Abw = np.zeros((self.B, 5, 7))  # [A | b | w]: x⁺ = [A | b | w] [x; r; u_pred]
        self._rho_built = np.full(self.B, np.nan)  # ρ each run's (A, b, w) was built for
        self._folded_built = True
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
        self._all_running_max = bool(self._running_max.all())
        self._Ad[k], self._Bd[k] = SecondOrderLowPass(c.omega_c, c.zeta, self.dt, 1).transition
        self._rho_built[k] = np.nan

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
        return self.x[:, TH] * self.rho[:, None] + self.x[:, SG]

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
        x = self.x
        r_norm = _max(np.abs(r), axis=1)
        if self._all_running_max:
            rho = np.maximum(self.rho, r_norm)
        else:
            rho = np.where(self._running_max, np.maximum(self.rho, r_norm), r_norm)
        r_tilde = x[:, R] - r
        u, u_dot = x[:, U], x[:, UD]  # views of the state before this sample, which no one writes again
        free = _max(np.abs(x[:, TH:U]), axis=(1, 2)) < self._inner
        if active is not None:
            rho = np.where(active, rho, self.rho)
            r_tilde = np.where(active[:, None], r_tilde, self.r_tilde)
            free &= active
        folded = u_pred is None
        if bool(free[0]) if self.B == 1 else bool(free.all()):  # every run free (indexing is faster for one)
            self._build(free, rho, folded)
            self.x = self._affine(x, r, u_pred)
        else:
            x = x.copy()  # a new state: u and u̇ stay views of the old one
            if free.any():
                self._build(free, rho, folded)
                x[free] = self._affine(x, r, u_pred)[free]
            projected = ~free if active is None else active & ~free
            if projected.any():
                idx = np.flatnonzero(projected)
                up = (u if folded else u_pred)[idx]
                x[idx] = self._projected_step(idx, x[idx], r[idx], r_tilde[idx], rho[idx], up)
            self.x = x
        self.rho = rho
        self.r_tilde = r_tilde
        return u, u_dot

    def _affine(self, x: np.ndarray, r: np.ndarray, u_pred: np.ndarray | None) -> np.ndarray:
        """x⁺ = A x + b r (+ w u_pred) of every run as one stacked product: [A | b] [x; r] (r a row
        of the operand, not a broadcast outer product: one numpy call instead of four)."""
        if u_pred is None:
            return np.matmul(self._Ab, np.concatenate((x, r[:, None]), axis=1))
        return np.matmul(self._Abw, np.concatenate((x, r[:, None], u_pred[:, None]), axis=1))

    def _build(self, free: np.ndarray, rho: np.ndarray, folded: bool) -> None:
        """(A, b, w) of x⁺ = A x + b r + w u_pred for the free runs whose ρ changed (see module doc).

        With x1 = r̂ − r, x2 = η̂ − (a_m r + u) and exp([[α, −1], [κ, 0]] dt) = [[a11, a12], [a21, a22]]:
        r̂⁺ = r + a11 x1 + a12 x2, Δη̂ = a21 x1 + (a22 − 1) x2, θ̂ and σ̂ take ρ g Δη̂ and g Δη̂
        (g = Γp / κ, so Δ(ρθ̂ + σ̂) = Δη̂), then C(s): (u, u̇)⁺ = Ad (u, u̇) + Bd η̂⁺.
        """
        if folded != self._folded_built:
            self._rho_built[:] = np.nan
            self._folded_built = folded
        if self.B == 1 and (rho[0] == self._rho_built[0] or not free[0]):
            return
        stale = free & (rho != self._rho_built)
        if not stale.any():
            return
        k = np.flatnonzero(stale)  # (a new ρ, a new config, or the first sample)
        rh, a_m, gp = rho[k], self._a_m[k], self._gp[k]
        kappa = gp * (rh * rh + 1.0)
        a11, a12, a21, a22 = transition(self._alpha[k], kappa, self.dt)
        g = gp / kappa
        m = len(k)
        A, b, w = np.zeros((m, 5, 5)), np.zeros((m, 5)), np.zeros((m, 5))
        A[:, R, R], A[:, R, TH], A[:, R, SG] = a11, a12 * rh, a12  # r̂⁺
        b[:, R], w[:, R] = 1.0 - a11 - a12 * a_m, -a12
        d_row = np.zeros((m, 5))  # Δη̂ as a row over (x, r, u_pred)
        d_row[:, R], d_row[:, TH], d_row[:, SG] = a21, (a22 - 1.0) * rh, a22 - 1.0
        d_r, d_w = -a21 - (a22 - 1.0) * a_m, -(a22 - 1.0)
        A[:, TH] = d_row * (rh * g)[:, None]
        A[:, TH, TH] += 1.0
        b[:, TH], w[:, TH] = d_r * rh * g, d_w * rh * g
        A[:, SG] = d_row * g[:, None]
        A[:, SG, SG] += 1.0
        b[:, SG], w[:, SG] = d_r * g, d_w * g
        eta_row = d_row.copy()  # η̂⁺ = ρ θ̂ + σ̂ + Δη̂
        eta_row[:, TH] += rh
        eta_row[:, SG] += 1.0
        Ad, Bd = self._Ad[k], self._Bd[k]
        for i, zi in enumerate((U, UD)):
            A[:, zi] = Bd[:, i, None] * eta_row
            A[:, zi, U] += Ad[:, i, 0]
            A[:, zi, UD] += Ad[:, i, 1]
            b[:, zi], w[:, zi] = Bd[:, i] * d_r, Bd[:, i] * d_w
        if folded:  # the predictor's u is C(s)'s own output u
            A[:, :, U] += w
            self._Ab[k] = np.concatenate((A, b[..., None]), axis=2)
        else:
            self._Abw[k] = np.concatenate((A, b[..., None], w[..., None]), axis=2)
        self._rho_built[k] = rh

    def _projected_step(self, k, x, r, r_tilde, rho, u_pred) -> np.ndarray:
        """The same closed form per joint, with the projection's scale factors π held over the sample.

        With η̂ = θ̂ ρ + σ̂, (r̂, η̂) obeys r̂' = α r̂ − η̂ + u + k r, η̂' = κ (r̂ − r),
        α = a_m − k, κ = Γ p (π_θ ρ² + π_σ); θ̂ and σ̂ take their shares of ∫ r̃ dt = Δη̂ / κ.
        ``x`` is the stacked state (m, 5, n) of runs ``k``; returns the state after the sample.
        """
        gp, rh = self._gp[k][:, None], rho[:, None]
        tb, sb, eps = self._theta_bound[k][:, None], self._sigma_bound[k][:, None], self._epsilon[k][:, None]
        theta, sigma = x[:, TH], x[:, SG]
        y_theta = r_tilde * rh
        pi_theta = _scale(projection(theta, y_theta, tb, eps), y_theta)
        pi_sigma = _scale(projection(sigma, r_tilde, sb, eps), r_tilde)
        kappa = gp * (pi_theta * rh * rh + pi_sigma)
        a11, a12, a21, a22 = transition(self._alpha[k][:, None], kappa, self.dt)
        x2 = (theta * rh + sigma) - (self._a_m[k][:, None] * r + u_pred)
        d_eta = a21 * r_tilde + (a22 - 1.0) * x2
        integral = d_eta / np.where(kappa > 0.0, kappa, np.inf)
        new = np.empty_like(x)
        new[:, R] = r + (a11 * r_tilde + a12 * x2)
        new[:, TH] = np.clip(theta + (gp * rh) * pi_theta * integral, -tb, tb)
        new[:, SG] = np.clip(sigma + gp * pi_sigma * integral, -sb, sb)
        eta_new = new[:, TH] * rh + new[:, SG]
        new[:, U:] = np.matmul(self._Ad[k], x[:, U:]) + self._Bd[k][:, :, None] * eta_new[:, None, :]
        return new
