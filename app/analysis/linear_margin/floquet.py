"""Floquet multipliers of the sampled loop along a periodic orbit, with the delay's register, and
the delay margin where the largest one crosses 1.

The monodromy is the map of the whole state (x, s_{k−1}, …, s_{k−d}) over one period of the
linearized sampled loop (``orbit.orbit_maps``); it is propagated as a block of columns, one per
state, through every period's (A_k, B_k, C_k, D_k), and its largest multipliers found by ARPACK on
the formed matrix (few of them matter: the register's own multipliers are tiny over a period much
longer than the delay); from 32 periods of delay on, the monodromy is ARPACK's operator over
the orbit lifted to blocks (``lifted``), formed once for every delay the search tries. The margin:
the largest multiplier's modulus μ(d) at whole delays d, bracketed and then
regula falsi on ln μ(d) (Illinois), interpolated between the last two delays.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.sparse.linalg import eigs

from .lifted import BLOCK, Lifted, lift, operator
from .orbit import OrbitMaps

MAX_DELAY_S = 0.5  # [s] the search's upper end, as the simulated search's


def monodromy(maps: OrbitMaps, d: int) -> np.ndarray:
    """The one-period map of the loop with a delay of d ≥ 0 periods, (N + d m)-square."""
    P, N, m = maps.A.shape[0], maps.A.shape[1], maps.B.shape[2]
    size = N + d * m
    X = np.zeros((N, size))
    X[:, :N] = np.eye(N)
    if d == 0:
        for k in range(P):
            closed = maps.A[k] + maps.B[k] @ np.linalg.solve(np.eye(m) - maps.D[k], maps.C[k])
            X = closed @ X
        return X
    ring = np.zeros((d, m, size))  # slot k mod d holds s_{k−d} at period k
    for k in range(d):
        j = d - k  # s_{k−d} = s_{−j}: the register's j-th block of the initial state
        ring[k, :, N + (j - 1) * m:N + j * m] = np.eye(m)
    for k in range(P):
        slot = k % d
        w = ring[slot]
        s = maps.C[k] @ X + maps.D[k] @ w
        X = maps.A[k] @ X + maps.B[k] @ w
        ring[slot] = s
    out = np.empty((size, size))
    out[:N] = X
    for j in range(1, d + 1):
        out[N + (j - 1) * m:N + j * m] = ring[(P - j) % d]
    return out


def multipliers(M: np.ndarray, k: int = 6) -> np.ndarray:
    """The k largest Floquet multipliers (all of them for a small monodromy)."""
    if M.shape[0] <= max(3 * k, 200):
        lam = np.linalg.eigvals(M)
    else:
        lam = eigs(M, k=k, which="LM", return_eigenvectors=False, tol=1e-10)
    return lam[np.argsort(-np.abs(lam))][:k]


def largest(maps: OrbitMaps, d: int, lifted: Lifted | None = None) -> complex:
    """The largest Floquet multiplier at a delay of d periods: ARPACK on the lifted monodromy
    (``lifted``) from its block length on, else on the formed monodromy."""
    if lifted is None or d < lifted.block:
        return complex(multipliers(monodromy(maps, d), 3)[0])
    lam = eigs(operator(lifted, d), k=3, ncv=20, which="LM", return_eigenvectors=False, tol=1e-10)
    return complex(lam[np.argmax(np.abs(lam))])


@dataclasses.dataclass(frozen=True)
class FloquetMargin:
    margin: float  # [s] interpolated (inf: bounded up to MAX_DELAY_S; 0: unstable undelayed)
    bounded: float  # [s] the largest whole delay found stable
    multiplier: complex  # the largest multiplier just past the margin
    undelayed_multiplier: complex
    evaluations: int


def floquet_margin(maps: OrbitMaps, guess_s: float = 0.2, max_s: float = MAX_DELAY_S) -> FloquetMargin:
    dt = maps.dt
    evals, lifted = {}, []

    def ln_mu(d: int) -> float:
        if d not in evals:
            if d >= BLOCK and not lifted:
                lifted.append(lift(maps))
            evals[d] = largest(maps, d, lifted[0] if lifted else None)
        return math.log(abs(evals[d]))

    if ln_mu(0) >= 0.0:
        return FloquetMargin(0.0, math.nan, evals[0], evals[0], 1)
    lo, hi = 0, max(1, int(round(guess_s / dt)))
    top = int(round(max_s / dt))
    while ln_mu(hi) < 0.0:
        lo, hi = hi, min(top, int(math.ceil(hi * 1.5)) + 1)
        if lo == top:
            return FloquetMargin(math.inf, lo * dt, evals[lo], evals[0], len(evals))
    side = 0
    while hi - lo > 1:
        f_lo, f_hi = ln_mu(lo), ln_mu(hi)
        wl, wh = (0.5 if side == 1 else 1.0), (0.5 if side == -1 else 1.0)  # Illinois
        guess = lo + (hi - lo) * (wl * -f_lo) / (wl * -f_lo + wh * f_hi)
        mid = min(hi - 1, max(lo + 1, int(round(guess))))
        if ln_mu(mid) < 0.0:
            lo, side = mid, -1
        else:
            hi, side = mid, 1
    f_lo, f_hi = ln_mu(lo), ln_mu(hi)
    frac = -f_lo / (f_hi - f_lo)
    return FloquetMargin((lo + frac) * dt, lo * dt, evals[hi], evals[0], len(evals))
