"""The loop broken at the delayed signal, in the frequency domain: eigen-loops and delay crossings.

With the broken loop's transfer L (from the signal the plant receives to the one the controller
sends) and the same delay on every channel, the closed loop has a root on the stability boundary
at frequency ω exactly when an eigenvalue λ_i of L there has |λ_i| = 1 and the delay turns its
phase to 1: e^{−jωτ} λ_i = 1, τ = mod(arg λ_i, 2π) / ω (det(I − e^{−jωτ} L) = Π (1 − e^{−jωτ} λ_i)).
The delay margin is the smallest such τ over the gain crossings of every eigen-loop. The same
code serves the sampled loop (z = e^{jω dt}, L(z) = C (zI − A)⁻¹ B + D) and the continuous one
(s = jω, L(s) = C (sI − A)⁻¹ B + D).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class Crossing:
    """One gain crossing |λ_i(L(jω))| = 1: the delay that destabilises through it and its eigen-loop."""

    delay: float  # [s]
    omega: float  # [rad/s] the crossover frequency
    phase: float  # [rad] arg λ_i in [0, 2π)
    direction: np.ndarray  # the eigen-loop's eigenvector over the delayed signal's channels

    @property
    def joint(self) -> int:
        """The joint (0-based) whose u channel the eigen-loop's direction weighs most."""
        n = self.direction.size // 2 if self.direction.size % 2 == 0 else self.direction.size
        return int(np.argmax(np.abs(self.direction[:n])))


def frequency_response(A, B, C, D, points: np.ndarray) -> np.ndarray:
    """L at each complex point (the s or z of the loop), (P, m, m), by A's eigen-decomposition
    (a least-squares solve per point where A is defective)."""
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e10:
        CV, VB = C @ V, np.linalg.solve(V, B)
        return np.einsum("ik,pk,kj->pij", CV, 1.0 / (points[:, None] - lam[None, :]), VB) + D
    N = A.shape[0]
    return np.array([C @ np.linalg.solve(p * np.eye(N) - A, B) + D for p in points])


def _crossings_on(omegas: np.ndarray, L: np.ndarray, to_delay) -> list[Crossing]:
    """Gain crossings between grid points (each eigen-loop tracked by nearest eigenvalue), refined linearly.

    The tracking is local: eigenvalue j at one point is matched to its nearest at the next, so every
    interval is matched at once (the same pairs as following the loops point by point)."""
    lam_all, vec_all = np.linalg.eig(L)  # (P, m), (P, m, m): one batched call
    prev = lam_all[:-1]
    order = np.argmin(np.abs(prev[:, :, None] - lam_all[1:, None, :]), axis=2)  # (P − 1, m)
    nxt = np.take_along_axis(lam_all[1:], order, axis=1)
    a, b = np.abs(prev) - 1.0, np.abs(nxt) - 1.0
    found = []
    for i, j in zip(*np.nonzero((a == 0.0) | (a * b < 0.0))):
        s = a[i, j] / (a[i, j] - b[i, j]) if a[i, j] != b[i, j] else 0.0
        w = omegas[i] + s * (omegas[i + 1] - omegas[i])
        ph = np.angle(prev[i, j]) + s * np.angle(nxt[i, j] / prev[i, j])
        ph = math.fmod(ph, 2.0 * math.pi) % (2.0 * math.pi)
        found.append(Crossing(to_delay(ph, w), float(w), float(ph), vec_all[i + 1][:, order[i, j]].copy()))
    return found


def crossings(A, B, C, D, omegas: np.ndarray, dt: float | None) -> list[Crossing]:
    """Every gain crossing on the grid ``omegas`` [rad/s] (sampled loop: dt [s]; continuous: None)."""
    if dt is None:
        points = 1j * omegas
        to_delay = lambda ph, w: ph / w  # noqa: E731
    else:
        points = np.exp(1j * omegas * dt)
        to_delay = lambda ph, w: ph / w  # noqa: E731 - d dt with d = ph / (w dt)
    return _crossings_on(omegas, frequency_response(A, B, C, D, points), to_delay)


def grid(dt: float | None, low: float = 1e-2, high: float = 1e4, points: int = 4000) -> np.ndarray:
    """A log grid of frequencies [rad/s], up to the Nyquist frequency π/dt for a sampled loop."""
    top = high if dt is None else min(high, math.pi / dt * (1 - 1e-9))
    return np.geomspace(low, top, points)


def first_crossing(found: list[Crossing]) -> Crossing | None:
    """The crossing with the smallest delay (the one a growing delay reaches first)."""
    return min(found, key=lambda c: c.delay) if found else None
