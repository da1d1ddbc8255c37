"""The continuous-time limit of the same loop (dt → 0): the linearized ODE, the delay as e^{−sτ}.

About a static hold (q*, q̇ = 0) the plant is M δq̈ = δτ − ∂ID/∂q δq − ∂ID/∂q̇ δq̇, with ID the
robot's inverse dynamics (Pinocchio's RNEA through ``RigidBodyDynamics``, differentiated by
central differences). The controller's continuous laws, with ρ held and the projection inactive
(docs/model.md): r = δq̇ + Λ δq;

- ``l1``: r̂' = α r̂ − η̂ + u_p + k r, η̂' = κ (r̂ − r), κ = Γ p (ρ² + 1), α = a_m − k; u = C(s) η̂;
- ``mrac``: the same predictor and adaptation with u = η̂;
- ``reference-system``: u = C(s) f, f = a_m r + u − ṙ (ṙ from the plant, which receives the delayed u).

u_p is u, or the delayed u with ``delay.in_predictor``. The plant receives u delayed (τ = u_delayed +
a_m r), or the whole u_T delayed with the servo off (``delay.applies_to: total``). ``l1-pc`` has no
continuous limit: its adaptation law is defined by the control period.
"""

from __future__ import annotations

import numpy as np

from app.errors import AppError

FD_STEP = 1e-6


def plant_terms(dynamics, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, ∂ID/∂q, ∂ID/∂q̇) at (q, q̇ = 0, q̈ = 0), public order."""
    n = q.size
    eye = np.eye(n)
    zeros = np.zeros((2 * n, n))

    def diff(which):
        X = np.concatenate((eye * FD_STEP, -eye * FD_STEP))
        args = [np.tile(q, (2 * n, 1)), zeros.copy(), zeros.copy()]
        args[which] = args[which] + X
        tau = dynamics.inverse_dynamics(*args)
        return ((tau[:n] - tau[n:]) / (2 * FD_STEP)).T

    return diff(2), diff(0), diff(1)


def continuous_loop(kind: str, config, dynamics, q: np.ndarray, rho: float, total: bool = False,
                    in_predictor: bool = False):
    """(A, B, C, D) of the continuous loop broken at the delayed signal (n channels: u, or u_T)."""
    n = q.size
    if kind not in ("l1", "mrac", "reference-system"):
        raise AppError(f"continuous limit: expected l1, mrac or reference-system, got {kind!r}"
                       + (" (its law is defined by the control period)" if kind == "l1-pc" else ""))
    M, Kq, Kv = plant_terms(dynamics, q)
    Minv = np.linalg.inv(M)
    I, Z = np.eye(n), np.zeros((n, n))
    lam, a_m = config.lam, config.a_m
    k = config.predictor_gain
    alpha, kappa = a_m - k, config.gamma * config.p * (rho * rho + 1.0)
    w, z = config.omega_c, config.zeta
    # plant rows over (δq, δv) and the delayed input; r = R_x x
    servo = Z if total else a_m * I
    Aq = Minv @ (servo * lam - Kq)
    Av = Minv @ (servo - Kv)
    Bp = Minv
    R_plant = np.hstack((lam * I, I))
    if kind == "reference-system":  # x = (δq, δv, u, u̇)
        N = 4 * n
        A, B = np.zeros((N, N)), np.zeros((N, n))
        A[:n, n:2 * n] = I
        A[n:2 * n, :n], A[n:2 * n, n:2 * n], B[n:2 * n] = Aq, Av, Bp
        r_row = np.hstack((R_plant, np.zeros((n, 2 * n))))
        rdot_row = np.hstack((Aq, Av + lam * I, np.zeros((n, 2 * n))))  # δq̈ + Λ δq̇, less the input part
        f_row = a_m * r_row - rdot_row
        f_row[:, 2 * n:3 * n] += I
        A[2 * n:3 * n, 3 * n:] = I
        A[3 * n:] = w * w * f_row
        A[3 * n:, 2 * n:3 * n] -= w * w * I
        A[3 * n:, 3 * n:] -= 2 * z * w * I
        B[3 * n:] = -w * w * Bp
        u_row = np.zeros((n, N))
        u_row[:, 2 * n:3 * n] = I
    else:  # x = (δq, δv, r̂, η̂[, u, u̇])
        filtered = kind == "l1"
        N = (6 if filtered else 4) * n
        A, B = np.zeros((N, N)), np.zeros((N, n))
        A[:n, n:2 * n] = I
        A[n:2 * n, :n], A[n:2 * n, n:2 * n], B[n:2 * n] = Aq, Av, Bp
        r_row = np.hstack((R_plant, np.zeros((n, N - 2 * n))))
        u_row = np.zeros((n, N))
        if filtered:
            u_row[:, 4 * n:5 * n] = I
        else:
            u_row[:, 3 * n:4 * n] = I
        A[2 * n:3 * n] = k * r_row
        A[2 * n:3 * n, 2 * n:3 * n] += alpha * I
        A[2 * n:3 * n, 3 * n:4 * n] -= I
        if in_predictor:
            B[2 * n:3 * n] += I
        else:
            A[2 * n:3 * n] += u_row
        A[3 * n:4 * n] = -kappa * r_row
        A[3 * n:4 * n, 2 * n:3 * n] += kappa * I
        if filtered:
            A[4 * n:5 * n, 5 * n:] = I
            A[5 * n:, 3 * n:4 * n] = w * w * I
            A[5 * n:, 4 * n:5 * n] = -w * w * I
            A[5 * n:, 5 * n:] = -2 * z * w * I
    if total:  # the delayed signal is u_T = u + a_m r; the servo is off (Aq, Av above)
        C = u_row + a_m * r_row
    else:
        C = u_row
    return A, B, C, np.zeros((n, n))
