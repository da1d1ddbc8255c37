"""The one-period map's Jacobian by central differences on the engine itself.

The map is the engine's whole control period (plant sub-steps with the u ramp, the sampled
controller, the servo), from the state x and the delayed signal w the plant receives to the next
state and the signal s the controller sends:

    x⁺ = A x + B w,   s = C x + D w      (about a point; the loop broken at the delay line)

ρ is held as a parameter. For the L1 family the estimates enter the map only through
η̂ = ρ θ̂ + σ̂, so the split between θ̂ and σ̂ is a neutral direction (eigenvalue exactly 1, no
effect on the loop); the matrices are given in reduced coordinates with η̂ in place of
(θ̂, σ̂) (``reduction``). Each perturbed state is one run of a batch (or one period of a single
run after another, ``step_columns``), stepped once.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from app.errors import AppError

from .engine_state import L1_FAMILY, get_states, read_sent, set_applied, set_rho, set_states, signal_size

STEP = 1e-6  # relative perturbation of each entry (scaled by 1 + |z|)


@dataclasses.dataclass(frozen=True, eq=False)
class PeriodMap:
    """x⁺ = A x + B w, s = C x + D w about one point, in reduced coordinates; dt [s] the period."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float

    def __post_init__(self):
        N, m = self.A.shape[0], self.B.shape[1]
        if self.A.shape != (N, N) or self.B.shape != (N, m) or self.C.shape != (m, N) or self.D.shape != (m, m):
            raise AppError(f"period map: expected A (N, N), B (N, m), C (m, N), D (m, m), got "
                           f"{self.A.shape}, {self.B.shape}, {self.C.shape}, {self.D.shape}")

    def closed(self) -> np.ndarray:
        """The undelayed loop's map (w = s)."""
        m = self.D.shape[0]
        return self.A + self.B @ np.linalg.solve(np.eye(m) - self.D, self.C)


def reduction(kind: str, n: int, rho: float) -> tuple[np.ndarray, np.ndarray]:
    """(E, R): full state = E y, y = R full; the L1 family's (θ̂, σ̂) become η̂ = ρ θ̂ + σ̂ (E: θ̂ = 0)."""
    N = {"reference-system": 6 * n, "pd": 2 * n}.get(kind, 7 * n)
    if kind not in L1_FAMILY:
        return np.eye(N), np.eye(N)
    E, R = np.zeros((N, 6 * n)), np.zeros((6 * n, N))
    eye = np.eye(n)
    for blk_full, blk_red in ((0, 0), (1, 1), (2, 2), (5, 4), (6, 5)):  # q, v, r̂, u, u̇
        E[blk_full * n:(blk_full + 1) * n, blk_red * n:(blk_red + 1) * n] = eye
        R[blk_red * n:(blk_red + 1) * n, blk_full * n:(blk_full + 1) * n] = eye
    E[4 * n:5 * n, 3 * n:4 * n] = eye  # σ̂ = η̂
    R[3 * n:4 * n, 3 * n:4 * n] = rho * eye
    R[3 * n:4 * n, 4 * n:5 * n] = eye
    return E, R


def step_columns(engine, Z: np.ndarray, W: np.ndarray, rho) -> tuple[np.ndarray, np.ndarray]:
    """Step the rows of (Z, W) one period each through ``engine`` (loop broken, B runs at a time);
    the next states and the sent signals. The engine's time is left as it was before."""
    B, rows = engine.B, Z.shape[0]
    k0 = engine.k
    out_z, out_s = np.empty_like(Z), np.empty((rows, W.shape[1]))
    for start in range(0, rows, B):
        stop = min(rows, start + B)
        chunk = np.arange(start, stop)
        take = np.resize(chunk, B)  # a short last chunk repeats rows (the engine steps all B)
        engine.k, engine.t = k0, k0 * engine.dt
        set_states(engine, Z[take])
        set_rho(engine, rho)
        set_applied(engine, W[take])
        if engine.step(estimates=False) is None or not engine.active.all():
            raise AppError(f"margin: a perturbed run left the divergence bound at t = {engine.t:.4g} s "
                           "(the point is not a bounded state of the loop)")
        out_z[chunk] = get_states(engine)[: len(chunk)]
        out_s[chunk] = read_sent(engine)[: len(chunk)]
    engine.k, engine.t = k0, k0 * engine.dt
    return out_z, out_s


def perturbations(z0: np.ndarray, w0: np.ndarray, step: float = STEP):
    """The 2 (N + m) central-difference points around (z0, w0) and their steps."""
    p0 = np.concatenate((z0, w0))
    h = step * (1.0 + np.abs(p0))
    P = np.concatenate((p0 + np.diag(h), p0 - np.diag(h)))
    return P, h


def jacobian_from(outputs: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The central-difference Jacobian from outputs at (p + h e_i) rows then (p − h e_i) rows."""
    M = h.size
    return ((outputs[:M] - outputs[M:]) / (2.0 * h[:, None])).T


def to_period_map(J: np.ndarray, kind: str, n: int, rho: float, dt: float) -> PeriodMap:
    """Split the full Jacobian of (x, w) → (x⁺, s) and reduce it (``reduction``)."""
    m = signal_size_n(n)
    N = J.shape[0] - m
    E, R = reduction(kind, n, rho)
    Jxx, Jxw, Jsx, Jsw = J[:N, :N], J[:N, N:], J[N:, :N], J[N:, N:]
    return PeriodMap(R @ Jxx @ E, R @ Jxw, Jsx @ E, Jsw, dt)


def signal_size_n(n: int) -> int:
    return 2 * n


def period_map(engine, z0: np.ndarray, w0: np.ndarray, rho: float, step: float = STEP) -> PeriodMap:
    """The map's Jacobian about (z0, w0) at ρ, by central differences through ``engine`` (loop broken)."""
    if signal_size(engine) != w0.size:
        raise AppError(f"margin: expected a delayed signal of {signal_size(engine)} entries, got {w0.size}")
    P, h = perturbations(z0, w0, step)
    N = z0.size
    Zn, Sn = step_columns(engine, P[:, :N], P[:, N:], rho)
    J = jacobian_from(np.concatenate((Zn, Sn), axis=1), h)
    return to_period_map(J, engine.kind, engine.n, rho, engine.dt)
