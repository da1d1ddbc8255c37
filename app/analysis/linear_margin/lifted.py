"""The orbit's sampled loop lifted over blocks of L control periods: the monodromy with a delay of
d ≥ L periods as a cheap operator, whatever d is.

Within a block of l ≤ d periods starting at period a, every delayed signal the plant receives,
w_{a+i} = s_{a+i−d}, was sent before the block began; so the block is one linear map, the same
for every delay d ≥ l:

    (x_a, w_a, …, w_{a+l−1})  →  (x_{a+l}, s_a, …, s_{a+l−1}),   an (N + l m)-square matrix T_a.

``lift`` forms the T_a once per orbit (one pass over the period, columns N + L m); ``operator``
is the monodromy at a delay of d as a ``LinearOperator``: one product with each T_a, the signals
kept in one array of d + P rows. One product costs P/L small matrix products instead of P, and
ARPACK needs some tens of them: a Floquet multiplier at d = 221 in 1.1–1.3 s against 8–9 s for the
per-period operator or the formed monodromy (``floquet.monodromy``, which serves below L), side by
side on the loaded 2-core machine.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.sparse.linalg import LinearOperator

from app.errors import AppError

from .orbit import OrbitMaps

BLOCK = 32  # periods per block: smaller blocks cost Python overhead, larger ones (N + L m)² flops each


@dataclasses.dataclass(frozen=True, eq=False)
class Lifted:
    """The block maps of one orbit: T[i] acts on periods starts[i] … starts[i] + lengths[i] − 1."""

    T: tuple
    starts: tuple
    lengths: tuple
    N: int
    m: int
    P: int
    block: int


def lift(maps: OrbitMaps, block: int = BLOCK) -> Lifted:
    """Every block's map T_a, by propagating the identity's columns through its periods."""
    P, N, m = maps.A.shape[0], maps.A.shape[1], maps.B.shape[2]
    T, starts, lengths = [], [], []
    for a in range(0, P, block):
        l = min(block, P - a)
        size = N + l * m
        X = np.zeros((N, size))
        X[:, :N] = np.eye(N)
        S = np.empty((l * m, size))
        for i in range(l):
            k, cols = a + i, slice(N + i * m, N + (i + 1) * m)  # w_{a+i}: the block's input column i
            s = maps.C[k] @ X
            s[:, cols] += maps.D[k]
            X = maps.A[k] @ X
            X[:, cols] += maps.B[k]
            S[i * m:(i + 1) * m] = s
        T.append(np.vstack((X, S)))
        starts.append(a)
        lengths.append(l)
    return Lifted(tuple(T), tuple(starts), tuple(lengths), N, m, P, block)


def operator(lifted: Lifted, d: int) -> LinearOperator:
    """The monodromy at a delay of d ≥ the block length, on (x, s_{−1}, …, s_{−d}) (``floquet``'s order)."""
    N, m, P = lifted.N, lifted.m, lifted.P
    if d < lifted.block:
        raise AppError(f"lifted monodromy: expected a delay of at least {lifted.block} periods, got {d}")
    size = N + d * m
    blocks = tuple(zip(lifted.starts, lifted.lengths, lifted.T))

    def matvec(v):
        v = np.asarray(v).reshape(-1)
        S = np.empty((d + P, m), dtype=v.dtype)  # S[t + d] = s_t, t = −d … P − 1
        S[:d] = v[N:].reshape(d, m)[::-1]  # the register's block j holds s_{−j}
        x = v[:N]
        for a, l, T in blocks:
            y = T @ np.concatenate((x, S[a:a + l].reshape(-1)))
            x = y[:N]
            S[a + d:a + d + l] = y[N:].reshape(l, m)
        out = np.empty(size, dtype=v.dtype)
        out[:N] = x
        out[N:] = S[P:P + d][::-1].reshape(-1)  # the new block j: s_{P−j}
        return out

    return LinearOperator((size, size), matvec=matvec, dtype=float)
