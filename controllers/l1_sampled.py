"""The L1 controller of ``l1_law`` (eqs. 12–15 of ``docs/model.md``) advanced one sample dt at a time.

One ``step`` per sample: the predictor [12] and the adaptation [13–14] are advanced together in
closed form for r, u and ρ held over the sample (their fast pole a_m − K_sp ≈ −1897 rad/s for
Γ = 1e5 never constrains dt), and C(s) [15] exactly for η̂ held at its new value. P solves
A_mᵀ P + P A_m = −I, i.e. P = −1 / (2 a_m). The controller sees only r: no plant model here.
"""

from __future__ import annotations

import cmath
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidParameter
from .filters import SecondOrderLowPass
from .interface import ControlInput, JointController, frozen
from .l1_config import L1Config
from .l1_law import estimate, regressor
from .projection import projection

# rows of the stacked state x = [r̂; θ̂; σ̂; u; u̇] (5, n) that the closed-form map acts on
_R, _TH, _SG, _U, _UD = range(5)


_FIELDS = ("r_hat", "theta_hat", "sigma_hat", "u", "u_dot")  # in the order of _R .. _UD


@dataclass(frozen=True, eq=False)  # eq on arrays would be ambiguous
class L1State:
    """The L1 controller's state; arrays of shape (n,), copied and read-only.

    C(s)'s state is (u, u̇): its output and that output's rate. ρ is the regressor of the last
    sample (the running maximum's memory). The five arrays are rows of one read-only (5, n) array,
    ``stacked()``, which the closed-form map multiplies without copying.
    """

    r_hat: np.ndarray  # r̂, the predicted r [rad/s]
    theta_hat: np.ndarray  # θ̂, the gain on ρ in η̂ = θ̂ ρ + σ̂
    sigma_hat: np.ndarray  # σ̂, the offset in η̂ [N·m]
    u: np.ndarray  # C(s)'s output, the adaptive torque u [N·m]
    u_dot: np.ndarray  # du/dt [N·m/s]
    rho: float = 0.0  # ρ [rad/s]
    _x: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        rows = [np.asarray(getattr(self, name), dtype=float) for name in _FIELDS]
        shape = rows[0].shape
        for name, row in zip(_FIELDS, rows):
            if row.ndim != 1 or row.shape != shape:
                raise InvalidParameter(f"L1State.{name}", getattr(self, name), f"a 1-D array of shape {shape}")
        self._set_rows(np.array(rows), float(self.rho))  # np.array copies

    def _set_rows(self, x: np.ndarray, rho: float) -> None:
        object.__setattr__(self, "_x", frozen(x))
        for i, name in enumerate(_FIELDS):
            object.__setattr__(self, name, x[i])
        object.__setattr__(self, "rho", rho)

    @classmethod
    def initial(cls, r0: np.ndarray) -> "L1State":
        """r̂(0) = r(0), θ̂ = σ̂ = 0, C(s) at rest, ρ = 0."""
        r0 = np.asarray(r0, dtype=float)
        z = np.zeros(r0.shape)
        return cls(r0, z, z, z, z, 0.0)

    def stacked(self) -> np.ndarray:
        """x = [r̂; θ̂; σ̂; u; u̇], (5, n), read-only."""
        return self._x

    @classmethod
    def _from_stacked(cls, x: np.ndarray, rho: float) -> "L1State":
        """The state whose rows are x's, for a fresh x nobody else holds (frozen here, not copied)."""
        state = object.__new__(cls)
        state._set_rows(x, rho)
        return state


class L1Controller(JointController):
    """State predictor, projection-based adaptation of θ̂, σ̂ and C(s) (see module doc).

    Inside the projection's free region, and for r, u, ρ held over the sample, one sample is
    affine in the stacked state: x⁺ = A(ρ) x + b(ρ) r (+ c(ρ) u_pred when the predictor is fed
    another u), with A, b, c built once per ρ and cached. Where the projection acts, the same
    closed form runs per joint with the projection's scale factors held over the sample.
    """

    kind = "l1"

    def __init__(self, config: L1Config, n: int, dt: float):
        self._filter = SecondOrderLowPass(config.omega_c, config.zeta, dt, n)  # only its (Ad, Bd)
        self._coef_cache: dict[tuple[float, float], tuple[float, float, float, float]] = {}
        self._matrix_cache: dict[tuple[float, bool], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        super().__init__(config, n, dt)
        self._derive_constants()

    def _derive_constants(self) -> None:
        c = self.config
        self._gp = c.gamma * c.p
        self._alpha = c.a_m - c.predictor_gain  # the prediction error's pole [1/s]
        # |θ̂|, |σ̂| below this: the projection is the identity (f ≤ 0 for both bounds)
        self._inner = min(c.theta_bound, c.sigma_bound) / math.sqrt(1.0 + c.projection_epsilon)
        self._running_max = c.regressor == "running-max"
        self._Ad, self._Bd = self._filter.transition
        self._matrix_cache.clear()
        self._coef_cache.clear()

    # -- state ---------------------------------------------------------------------------------
    def reset(self, r0) -> None:
        super().reset(r0)
        self._state = L1State.initial(np.asarray(r0, dtype=float).reshape(self.n))

    def reinit_predictor(self, r) -> None:
        self._state = dataclasses.replace(self._state, r_hat=np.asarray(r, dtype=float).reshape(self.n))
        self._r_tilde = frozen(np.zeros(self.n))

    @property
    def state(self) -> L1State:
        """The whole state (immutable)."""
        return self._state

    @state.setter
    def state(self, state: L1State) -> None:
        if not isinstance(state, L1State) or state.r_hat.shape != (self.n,):
            raise InvalidParameter("L1Controller.state", state, f"an L1State of {self.n} joints")
        self._state = state

    def set_config(self, config: L1Config) -> None:
        old = self.config
        super().set_config(config)
        if (config.omega_c, config.zeta) != (old.omega_c, old.zeta):
            # C(s)'s state (u, u̇) lives in the L1State and carries over: only the dynamics change
            self._filter = self._filter.retuned(config.omega_c, config.zeta)
        self._derive_constants()

    @property
    def r_hat(self) -> np.ndarray:
        return self._state.r_hat

    @property
    def theta_hat(self) -> np.ndarray:
        return self._state.theta_hat

    @property
    def sigma_hat(self) -> np.ndarray:
        return self._state.sigma_hat

    @property
    def eta_hat(self) -> np.ndarray:
        s = self._state
        return frozen(estimate(s.theta_hat, s.sigma_hat, s.rho))

    @property
    def rho(self) -> float:
        return self._state.rho

    # -- one sample ----------------------------------------------------------------------------
    def step(self, inp: ControlInput) -> np.ndarray:
        """One sample: r [rad/s] measured now; returns u (read-only) to hold over [t, t + dt)."""
        r = self._check_input(inp)
        s = self._state
        rho = regressor(s.rho, r, self._running_max)
        r_tilde = self._r_tilde = frozen(s.r_hat - r)
        # control [15]: u is C(s)'s output now (strictly proper: it does not see this sample's η̂)
        u = self._u = s.u
        self._u_rate = s.u_dot
        x = s.stacked()
        if float(np.abs(x[_TH:_U]).max()) < self._inner:
            folded = inp.predictor_u is None
            A, b, c = self._matrices(rho, folded)
            x = A @ x + b[:, None] * r
            if not folded:
                x += c[:, None] * np.asarray(inp.predictor_u, dtype=float)
            self._state = L1State._from_stacked(x, rho)
        else:
            u_pred = u if inp.predictor_u is None else np.asarray(inp.predictor_u, dtype=float)
            self._state = self._projected_step(x, r, r_tilde, rho, u_pred)
        return u

    def _matrices(self, rho: float, folded: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A, b, c of x⁺ = A x + b r + c u_pred for ρ held and no projection (cached).

        With x1 = r̂ − r, x2 = η̂ − (a_m r + u) and exp([[α, −1], [κ, 0]] dt) = [[a11, a12], [a21, a22]]:
        r̂⁺ = r + a11 x1 + a12 x2, Δη̂ = a21 x1 + (a22 − 1) x2, θ̂ and σ̂ take ρ g Δη̂ and g Δη̂
        (g = Γp / κ, so Δ(ρθ̂ + σ̂) = Δη̂), then C(s): (u, u̇)⁺ = Ad (u, u̇) + Bd η̂⁺.
        """
        key = (rho, folded)
        cached = self._matrix_cache.get(key)
        if cached is not None:
            return cached
        a_m = self.config.a_m
        kappa = self._gp * (rho * rho + 1.0)
        a11, a12, a21, a22 = self._transition(self._alpha, kappa)
        g = self._gp / kappa
        A = np.zeros((5, 5))
        b = np.zeros(5)
        w = np.zeros(5)  # coefficients of u_pred
        # r̂⁺
        A[_R, _R], A[_R, _TH], A[_R, _SG] = a11, a12 * rho, a12
        b[_R], w[_R] = 1.0 - a11 - a12 * a_m, -a12
        # Δη̂ as a row over (x, r, u_pred)
        d_row = np.zeros(5)
        d_row[_R], d_row[_TH], d_row[_SG] = a21, (a22 - 1.0) * rho, a22 - 1.0
        d_r, d_w = -a21 - (a22 - 1.0) * a_m, -(a22 - 1.0)
        A[_TH] = d_row * (rho * g)
        A[_TH, _TH] += 1.0
        b[_TH], w[_TH] = d_r * rho * g, d_w * rho * g
        A[_SG] = d_row * g
        A[_SG, _SG] += 1.0
        b[_SG], w[_SG] = d_r * g, d_w * g
        # η̂⁺ = ρ θ̂ + σ̂ + Δη̂
        eta_row = d_row.copy()
        eta_row[_TH] += rho
        eta_row[_SG] += 1.0
        Ad, Bd = self._Ad, self._Bd
        for i, zi in enumerate((_U, _UD)):
            A[zi] = Bd[i] * eta_row
            A[zi, _U] += Ad[i, 0]
            A[zi, _UD] += Ad[i, 1]
            b[zi], w[zi] = Bd[i] * d_r, Bd[i] * d_w
        if folded:  # the predictor's u is C(s)'s own output u
            A[:, _U] += w
            w = np.zeros(5)
        if len(self._matrix_cache) > 256:
            self._matrix_cache.clear()
        out = (A, b, w)
        self._matrix_cache[key] = out
        return out

    def _projected_step(self, x: np.ndarray, r, r_tilde, rho, u_pred) -> L1State:
        """The same closed form per joint, with the projection's scale factors π held over the sample.

        With η̂ = θ̂ ρ + σ̂, (r̂, η̂) obeys r̂' = α r̂ − η̂ + u + k r, η̂' = κ (r̂ − r),
        α = a_m − k, κ = Γ p (π_θ ρ² + π_σ); θ̂ and σ̂ take their shares of ∫ r̃ dt = Δη̂ / κ.
        ``x`` is the stacked state (5, n); the result is the state after the sample.
        """
        c = self.config
        gp = self._gp
        theta, sigma = x[_TH], x[_SG]
        y_theta = r_tilde * rho
        pi_theta = _scale(projection(theta, y_theta, c.theta_bound, c.projection_epsilon), y_theta)
        pi_sigma = _scale(projection(sigma, r_tilde, c.sigma_bound, c.projection_epsilon), r_tilde)
        kappa = gp * (pi_theta * rho * rho + pi_sigma)
        a11, a12, a21, a22 = (np.array(col) for col in zip(*(self._transition(self._alpha, float(kj))
                                                              for kj in kappa)))
        x2 = estimate(theta, sigma, rho) - (c.a_m * r + u_pred)
        d_eta = a21 * r_tilde + (a22 - 1.0) * x2
        integral = d_eta / np.where(kappa > 0.0, kappa, np.inf)
        new = np.empty_like(x)
        new[_R] = r + (a11 * r_tilde + a12 * x2)
        new[_TH] = np.clip(theta + (gp * rho) * pi_theta * integral, -c.theta_bound, c.theta_bound)
        new[_SG] = np.clip(sigma + gp * pi_sigma * integral, -c.sigma_bound, c.sigma_bound)
        eta_new = estimate(new[_TH], new[_SG], rho)
        new[_U:] = self._Ad @ x[_U:] + self._Bd[:, None] * eta_new
        return L1State._from_stacked(new, rho)

    def _transition(self, alpha: float, kappa: float) -> tuple[float, float, float, float]:
        """exp([[α, −1], [κ, 0]] dt) as (a11, a12, a21, a22), cached by (α, κ)."""
        key = (alpha, kappa)
        cached = self._coef_cache.get(key)
        if cached is not None:
            return cached
        c0, c1 = self._coefficients(alpha, kappa)
        out = (c0 + c1 * alpha, -c1, c1 * kappa, c0)
        if len(self._coef_cache) > 4096:
            self._coef_cache.clear()
        self._coef_cache[key] = out
        return out

    def _coefficients(self, alpha: float, kappa: float) -> tuple[float, float]:
        """(c0, c1) with exp(A dt) = c0 I + c1 A, A = [[α, −1], [κ, 0]] (Sylvester's formula)."""
        dt = self.dt
        disc = cmath.sqrt(alpha * alpha - 4.0 * kappa)
        l1, l2 = 0.5 * (alpha + disc), 0.5 * (alpha - disc)
        if abs(l1 - l2) < 1e-9 * max(1.0, abs(alpha)):  # repeated root λ = α/2
            e = math.exp(0.5 * alpha * dt)
            return e * (1.0 - 0.5 * alpha * dt), e * dt
        e1, e2 = cmath.exp(l1 * dt), cmath.exp(l2 * dt)
        return ((l1 * e2 - l2 * e1) / (l1 - l2)).real, ((e1 - e2) / (l1 - l2)).real


def _scale(projected: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Proj(θ, y) / y, with 1 where y = 0."""
    nonzero = y != 0.0
    return np.where(nonzero, projected / np.where(nonzero, y, 1.0), 1.0)
