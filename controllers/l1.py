"""The L1 adaptive controller of Nguyen & Dankowicz (2014), Sections 2–3, for n joints.

With r = ė + Λ e (e = q − qd) the design sees ṙ = A_m r + u − f, the torque is
u_T = u + A_m r [5], and

    predictor   d r̂/dt = A_m r̂ + u − (θ̂ ρ + σ̂) − K_sp r̃,   r̃ = r̂ − r          [12]
    adaptation  dθ̂/dt = Γ Proj(θ̂, P r̃ ρ),  dσ̂/dt = Γ Proj(σ̂, P r̃)               [13–14]
    control     u = C(s) η̂,  η̂ = θ̂ ρ + σ̂                                         [15]

ρ is ‖r_t‖_L∞ (running maximum of ‖r‖∞, the paper's) or ‖r(t)‖∞ (instantaneous). P solves
A_mᵀ P + P A_m = −I, i.e. P = −1 / (2 a_m). One ``step`` per sample dt: the predictor and
the adaptation are advanced together in closed form for r, u and ρ held over the sample (their
fast pole a_m − K_sp ≈ −1897 rad/s for Γ = 1e5 never constrains dt), C(s) exactly.

The controller sees only r: it knows nothing of the plant (no Pinocchio here).
"""

from __future__ import annotations

import cmath
import math
import dataclasses
from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameter, check_positive
from .filters import SecondOrderLowPass
from .projection import projection

REGRESSORS = ("running-max", "instantaneous")
CONTROLLER_TYPES = ("l1", "pd", "reference-system")


@dataclass(frozen=True)
class L1Config:
    """Parameters of the L1 controller (and of the pd / reference-system baselines)."""

    gamma: float = 1.0e5  # adaptation gain Γ
    omega_c: float = 12.0  # [rad/s] C(s) bandwidth
    zeta: float = 0.7  # C(s) damping
    a_m: float = -5.0  # A_m = a_m I [1/s]
    lam: float = 1.0  # Λ = lam I [1/s]
    theta_bound: float = 1000.0
    sigma_bound: float = 1000.0
    projection_epsilon: float = 0.1  # boundary width of the smooth projection
    regressor: str = "running-max"
    k_sp: float | None = None  # predictor gain; None: 6 √Γ + a_m (the paper's)

    def __post_init__(self):
        check_positive("controller.gamma", self.gamma, allow_zero=True)
        check_positive("controller.omega_c", self.omega_c)
        check_positive("controller.zeta", self.zeta)
        check_positive("controller.lam", self.lam)
        check_positive("controller.theta_bound", self.theta_bound)
        check_positive("controller.sigma_bound", self.sigma_bound)
        check_positive("controller.projection_epsilon", self.projection_epsilon)
        try:
            a_m = float(self.a_m)
        except (TypeError, ValueError):
            raise InvalidParameter("controller.a_m", self.a_m, "a negative number (A_m = a_m I Hurwitz)") from None
        if not (math.isfinite(a_m) and a_m < 0.0):
            raise InvalidParameter("controller.a_m", self.a_m, "a negative number (A_m = a_m I Hurwitz)")
        if self.regressor not in REGRESSORS:
            raise InvalidParameter("controller.regressor", self.regressor, " | ".join(REGRESSORS))
        if self.k_sp is not None:
            k = check_positive("controller.k_sp", self.k_sp, allow_zero=True)
            if not a_m - k < 0.0:
                raise InvalidParameter("controller.k_sp", self.k_sp, "a value making a_m - k_sp < 0")

    @property
    def predictor_gain(self) -> float:
        """K_sp (scalar, K_sp = k I): the paper's 6 √Γ I + A_m unless set."""
        return float(self.k_sp) if self.k_sp is not None else 6.0 * math.sqrt(self.gamma) + self.a_m

    @property
    def p(self) -> float:
        """P = p I solving A_mᵀ P + P A_m = −I."""
        return -1.0 / (2.0 * self.a_m)

    def replace(self, **changes) -> "L1Config":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


class JointController:
    """Common interface: ``step(r)`` returns the adaptive part u; u_T = u + A_m r."""

    kind = "base"

    def __init__(self, config: L1Config, n: int, dt: float):
        if int(n) < 1:
            raise InvalidParameter("n", n, "at least one joint")
        self.config = config
        self.n = int(n)
        self.dt = check_positive("dt", dt)
        self.reset(np.zeros(self.n))

    # state every controller exposes (copies)
    def reset(self, r0) -> None:
        self._u = np.zeros(self.n)
        self._u_rate = np.zeros(self.n)
        self._eta = np.zeros(self.n)
        self._r_tilde = np.zeros(self.n)

    def reinit_predictor(self, r) -> None:
        """Set r̂ = r (a switch to static positioning makes r jump; r̃ must not)."""

    def set_config(self, config: L1Config) -> None:
        """Change parameters live, keeping the estimates and filter state."""
        self.config = config

    def total_torque(self, u: np.ndarray, r: np.ndarray) -> np.ndarray:
        """u_T = u + A_m r [5]."""
        return u + self.config.a_m * np.asarray(r, dtype=float)

    @property
    def u(self) -> np.ndarray:
        return self._u.copy()

    @property
    def u_rate(self) -> np.ndarray:
        """du/dt at the sample (C(s)'s output is continuous: the plant may ramp u over the sample)."""
        return self._u_rate.copy()

    @property
    def eta_hat(self) -> np.ndarray:
        return self._eta.copy()

    @property
    def r_tilde(self) -> np.ndarray:
        return self._r_tilde.copy()

    def step(self, r, *, f_true=None, predictor_u=None) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


class L1Controller(JointController):
    """State predictor, projection-based adaptation of θ̂, σ̂ and C(s) (see module doc).

    The state is one (5, n) array S = [r̂; θ̂; σ̂; z1; z2] (z: C(s)'s states, u = z1). Inside the
    projection's free region, and for r, u, ρ held over the sample, one sample is affine:
    S⁺ = A(ρ) S + b(ρ) r (+ c(ρ) u_pred when the predictor is fed another u), with A, b built once
    per ρ and cached; where the projection acts, the same closed form runs per joint.
    """

    kind = "l1"
    _R, _TH, _SG, _Z1, _Z2 = range(5)

    def __init__(self, config: L1Config, n: int, dt: float):
        self._filter = SecondOrderLowPass(config.omega_c, config.zeta, dt, n)
        self._coef_cache: dict[tuple[float, float], tuple[float, float, float, float]] = {}
        self._matrix_cache: dict[tuple[float, bool], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        super().__init__(config, n, dt)
        self._derive_constants()

    def _derive_constants(self) -> None:
        c = self.config
        self._gp = c.gamma * c.p
        self._alpha = c.a_m - c.predictor_gain
        inner = min(c.theta_bound, c.sigma_bound) / math.sqrt(1.0 + c.projection_epsilon)
        self._inner = inner
        self._running_max = c.regressor == "running-max"
        self._Ad, self._Bd = self._filter.transition
        self._matrix_cache.clear()
        self._coef_cache.clear()

    def reset(self, r0) -> None:
        super().reset(r0)
        self._S = np.zeros((5, self.n))
        self._S[self._R] = np.asarray(r0, dtype=float).reshape(self.n)
        self._rho = 0.0

    def reinit_predictor(self, r) -> None:
        self._S = self._S.copy()
        self._S[self._R] = np.asarray(r, dtype=float).reshape(self.n)
        self._r_tilde = np.zeros(self.n)

    def set_config(self, config: L1Config) -> None:
        old = self.config
        super().set_config(config)
        if (config.omega_c, config.zeta) != (old.omega_c, old.zeta):
            # the filter's states live in S and carry over: only the dynamics change
            self._filter = self._filter.retuned(config.omega_c, config.zeta)
        self._derive_constants()

    @property
    def r_hat(self) -> np.ndarray:
        return self._S[self._R].copy()

    @property
    def theta_hat(self) -> np.ndarray:
        return self._S[self._TH].copy()

    @property
    def sigma_hat(self) -> np.ndarray:
        return self._S[self._SG].copy()

    @property
    def eta_hat(self) -> np.ndarray:
        return self._rho * self._S[self._TH] + self._S[self._SG]

    @property
    def rho(self) -> float:
        return self._rho

    def step(self, r, *, f_true=None, predictor_u=None) -> np.ndarray:
        """One sample: r [rad/s] measured now; returns u to hold over [t, t + dt)."""
        r = np.asarray(r, dtype=float)
        r_norm = float(np.abs(r).max())
        rho = self._rho = max(self._rho, r_norm) if self._running_max else r_norm
        S = self._S
        self._r_tilde = S[self._R] - r
        # control [15]: u is C(s)'s output now (strictly proper: it does not see this sample's η̂)
        u = S[self._Z1].copy()
        self._u = u
        self._u_rate = S[self._Z2].copy()
        if float(np.abs(S[self._TH:self._Z1]).max()) < self._inner:
            folded = predictor_u is None
            A, b, c = self._matrices(rho, folded)
            S = A @ S + b[:, None] * r
            if not folded:
                S += c[:, None] * np.asarray(predictor_u, dtype=float)
            self._S = S
        else:
            u_pred = u if predictor_u is None else np.asarray(predictor_u, dtype=float)
            self._projected_step(r, self._r_tilde, rho, u_pred)
        return u

    def _matrices(self, rho: float, folded: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A, b, c of S⁺ = A S + b r + c u_pred for ρ held and no projection (cached).

        With x1 = r̂ − r, x2 = η̂ − (a_m r + u) and exp([[α, −1], [κ, 0]] dt) = [[a11, a12], [a21, a22]]:
        r̂⁺ = r + a11 x1 + a12 x2, Δη̂ = a21 x1 + (a22 − 1) x2, θ̂ and σ̂ take ρ g Δη̂ and g Δη̂
        (g = Γp / κ, so Δ(ρθ̂ + σ̂) = Δη̂), then C(s): z⁺ = Ad z + Bd η̂⁺.
        """
        key = (rho, folded)
        cached = self._matrix_cache.get(key)
        if cached is not None:
            return cached
        c = self.config
        a_m = c.a_m
        kappa = self._gp * (rho * rho + 1.0)
        a11, a12, a21, a22 = self._transition(self._alpha, kappa)
        g = self._gp / kappa
        R, TH, SG, Z1, Z2 = self._R, self._TH, self._SG, self._Z1, self._Z2
        A = np.zeros((5, 5))
        b = np.zeros(5)
        w = np.zeros(5)  # coefficients of u_pred
        # r̂⁺
        A[R, R], A[R, TH], A[R, SG] = a11, a12 * rho, a12
        b[R], w[R] = 1.0 - a11 - a12 * a_m, -a12
        # Δη̂ as a row over (S, r, u_pred)
        d_row = np.zeros(5)
        d_row[R], d_row[TH], d_row[SG] = a21, (a22 - 1.0) * rho, a22 - 1.0
        d_r, d_w = -a21 - (a22 - 1.0) * a_m, -(a22 - 1.0)
        A[TH] = d_row * (rho * g)
        A[TH, TH] += 1.0
        b[TH], w[TH] = d_r * rho * g, d_w * rho * g
        A[SG] = d_row * g
        A[SG, SG] += 1.0
        b[SG], w[SG] = d_r * g, d_w * g
        # η̂⁺ = ρ θ̂ + σ̂ + Δη̂
        eta_row = d_row.copy()
        eta_row[TH] += rho
        eta_row[SG] += 1.0
        Ad, Bd = self._Ad, self._Bd
        for i, zi in enumerate((Z1, Z2)):
            A[zi] = Bd[i] * eta_row
            A[zi, Z1] += Ad[i, 0]
            A[zi, Z2] += Ad[i, 1]
            b[zi], w[zi] = Bd[i] * d_r, Bd[i] * d_w
        if folded:  # the predictor's u is C(s)'s own output z1
            A[:, Z1] += w
            w = np.zeros(5)
        if len(self._matrix_cache) > 256:
            self._matrix_cache.clear()
        out = (A, b, w)
        self._matrix_cache[key] = out
        return out

    def _projected_step(self, r, r_tilde, rho, u_pred) -> None:
        """The same closed form per joint, with the projection's scale factors π held over the sample.

        With η̂ = θ̂ ρ + σ̂, x = (r̂, η̂) obeys r̂' = α r̂ − η̂ + u + k r, η̂' = κ (r̂ − r),
        α = a_m − k, κ = Γ p (π_θ ρ² + π_σ); θ̂ and σ̂ take their shares of ∫ r̃ dt = Δη̂ / κ.
        """
        c = self.config
        gp = self._gp
        S = self._S
        theta, sigma = S[self._TH], S[self._SG]
        y_theta = r_tilde * rho
        pi_theta = _scale(projection(theta, y_theta, c.theta_bound, c.projection_epsilon), y_theta)
        pi_sigma = _scale(projection(sigma, r_tilde, c.sigma_bound, c.projection_epsilon), r_tilde)
        kappa = gp * (pi_theta * rho * rho + pi_sigma)
        a11, a12, a21, a22 = (np.array(col) for col in zip(*(self._transition(self._alpha, float(kj))
                                                              for kj in kappa)))
        x2 = (theta * rho + sigma) - (c.a_m * r + u_pred)
        d_eta = a21 * r_tilde + (a22 - 1.0) * x2
        integral = d_eta / np.where(kappa > 0.0, kappa, np.inf)
        new = np.empty_like(S)
        new[self._R] = r + (a11 * r_tilde + a12 * x2)
        new[self._TH] = np.clip(theta + (gp * rho) * pi_theta * integral, -c.theta_bound, c.theta_bound)
        new[self._SG] = np.clip(sigma + gp * pi_sigma * integral, -c.sigma_bound, c.sigma_bound)
        eta_new = new[self._TH] * rho + new[self._SG]
        new[self._Z1:] = self._Ad @ S[self._Z1:] + self._Bd[:, None] * eta_new
        self._S = new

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


class PDController(JointController):
    """u = 0: the torque is A_m r alone (the arm without the adaptive part)."""

    kind = "pd"

    def step(self, r, *, f_true=None, predictor_u=None) -> np.ndarray:
        return self._u.copy()


class ReferenceSystemController(JointController):
    """η = the true f, supplied by the simulation: u = C(s) f, the Γ → ∞ limit [17–19]."""

    kind = "reference-system"

    def __init__(self, config: L1Config, n: int, dt: float):
        self._filter = SecondOrderLowPass(config.omega_c, config.zeta, dt, n)
        super().__init__(config, n, dt)

    def reset(self, r0) -> None:
        super().reset(r0)
        self._filter.reset()

    def set_config(self, config: L1Config) -> None:
        super().set_config(config)
        self._filter = self._filter.retuned(config.omega_c, config.zeta)

    def step(self, r, *, f_true=None, predictor_u=None) -> np.ndarray:
        if f_true is None:
            raise InvalidParameter("f_true", None, "the true f (the simulation supplies it)")
        eta = np.asarray(f_true, dtype=float)
        self._eta = eta.copy()
        u = self._filter.output
        self._u_rate = self._filter.state[1]
        self._filter.update(eta)
        self._u = u
        return u.copy()


def make_controller(kind: str, config: L1Config, n: int, dt: float) -> JointController:
    """Controller by type name: l1 | pd | reference-system."""
    classes = {"l1": L1Controller, "pd": PDController, "reference-system": ReferenceSystemController}
    if kind not in classes:
        raise InvalidParameter("controller.type", kind, " | ".join(CONTROLLER_TYPES))
    return classes[kind](config, n, dt)
