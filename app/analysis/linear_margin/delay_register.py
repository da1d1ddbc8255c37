"""The sampled loop with a delay of d periods: the delayed signal's shift register appended.

State (x_k, s_{k−1}, …, s_{k−d}); the plant receives w_k = s_{k−d}:
x_{k+1} = A x_k + B s_{k−d},  s_k = C x_k + D s_{k−d}, the register shifting by one. Its size is
N + d m, mostly the register, so the matrix is built sparse. ``spectral_radius`` is exact (dense
eigenvalues) up to ``DENSE_MAX`` states; ``roots_near`` finds the roots nearest a point (shift-invert
on the sparse matrix: the root that crossed the unit circle, at any size).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import eigs

from app.errors import AppError

from .jacobian import PeriodMap

DENSE_MAX = 300  # states up to which the full spectrum is computed (dense eigenvalues are slow past that)


def register_matrix(pm: PeriodMap, d: int) -> sp.csr_matrix:
    """The (N + d m)-square map of the loop with a delay of d ≥ 0 whole periods."""
    A, B, C, D = pm.A, pm.B, pm.C, pm.D
    N, m = A.shape[0], B.shape[1]
    if d == 0:
        return sp.csr_matrix(pm.closed())
    size = N + d * m
    last = N + (d - 1) * m
    rows, cols, vals = [], [], []

    def put(block, r0, c0):
        r, c = np.nonzero(block)
        rows.append(r + r0), cols.append(c + c0), vals.append(block[r, c])

    put(A, 0, 0)
    put(B, 0, last)
    put(C, N, 0)  # s_k enters the register's first slot
    put(D, N, last)
    shift = np.arange((d - 1) * m)
    rows.append(N + m + shift), cols.append(N + shift), vals.append(np.ones(shift.size))
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size))


def spectral_radius(pm: PeriodMap, d: int) -> float:
    """max |z| over the loop's roots at a delay of d periods (dense eigenvalues; up to DENSE_MAX states)."""
    M = register_matrix(pm, d)
    if M.shape[0] > DENSE_MAX:
        raise AppError(f"spectral radius: expected at most {DENSE_MAX} states (use roots_near), got {M.shape[0]}")
    return float(np.max(np.abs(np.linalg.eigvals(M.toarray()))))


def roots_near(pm: PeriodMap, d: int, z0: complex, k: int = 4) -> np.ndarray:
    """The k roots of the loop with a delay of d periods nearest z0 (shift-invert)."""
    M = register_matrix(pm, d)
    if M.shape[0] <= max(k + 2, 60):
        lam = np.linalg.eigvals(M.toarray())
        return lam[np.argsort(np.abs(lam - z0))[:k]]
    return eigs(M.astype(complex), k=k, sigma=z0, return_eigenvectors=False)


def growth_rate(z: complex, dt: float) -> float:
    """[1/s] of a root z of the sampled loop: ln|z| / dt."""
    return math.log(abs(z)) / dt
