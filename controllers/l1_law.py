"""The L1 law in continuous time, eqs. 12–15 of ``docs/model.md``, as pure rate functions.

With r = ė + Λ e the design sees ṙ = A_m r + u − f, and the controller is

    predictor   d r̂/dt = A_m r̂ + u − η̂ − K_sp r̃,   r̃ = r̂ − r,  η̂ = θ̂ ρ + σ̂        [12]
    adaptation  dθ̂/dt = Γ Proj(θ̂, P r̃ ρ),  dσ̂/dt = Γ Proj(σ̂, P r̃)               [13–14]
    control     u = C(s) η̂,  C(s) = ωc² / (s² + 2ζ ωc s + ωc²)                  [15]

ρ is the regressor (``regressor``). A_m = a_m I, K_sp = k_sp I and P = p I are scalar multiples
of I, so every function works componentwise on arrays of one shape (one entry per joint). These
functions are what the tests integrate; ``l1_batch.L1Batch`` advances the same law one
sample at a time in closed form.
"""

from __future__ import annotations

import numpy as np

from .projection import projection


def regressor(rho_prev: float, r: np.ndarray, running_max: bool) -> float:
    """ρ at this sample: max(ρ_prev, ‖r‖∞) (‖r_t‖_L∞, the paper's) or ‖r‖∞ (instantaneous)."""
    r_norm = float(np.abs(r).max())
    return max(rho_prev, r_norm) if running_max else r_norm


def estimate(theta_hat: np.ndarray, sigma_hat: np.ndarray, rho: float) -> np.ndarray:
    """η̂ = θ̂ ρ + σ̂, the estimate of f."""
    return theta_hat * rho + sigma_hat


def predictor_rate(r_hat: np.ndarray, r_tilde: np.ndarray, eta_hat: np.ndarray, u: np.ndarray,
                   a_m: float, k_sp: float) -> np.ndarray:
    """d r̂/dt = A_m r̂ + u − η̂ − K_sp r̃ [12]; r̃ = r̂ − r [rad/s], u the u the predictor sees."""
    return a_m * r_hat + u - eta_hat - k_sp * r_tilde


def adaptation_rates(theta_hat: np.ndarray, sigma_hat: np.ndarray, r_tilde: np.ndarray, rho: float, *,
                     gamma: float, p: float, theta_bound: float, sigma_bound: float,
                     epsilon: float) -> tuple[np.ndarray, np.ndarray]:
    """(dθ̂/dt, dσ̂/dt) = (Γ Proj(θ̂, P r̃ ρ), Γ Proj(σ̂, P r̃)) [13–14], smooth projection of width ε."""
    y_sigma = p * r_tilde
    theta_dot = gamma * projection(theta_hat, y_sigma * rho, theta_bound, epsilon)
    sigma_dot = gamma * projection(sigma_hat, y_sigma, sigma_bound, epsilon)
    return theta_dot, sigma_dot


def filter_rate(u: np.ndarray, u_dot: np.ndarray, eta_hat: np.ndarray, omega_c: float,
                zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """(du/dt, d²u/dt²) of u = C(s) η̂ [15]: ü = ωc² (η̂ − u) − 2ζ ωc u̇, states (u, u̇)."""
    return u_dot, omega_c * omega_c * (eta_hat - u) - 2.0 * zeta * omega_c * u_dot
