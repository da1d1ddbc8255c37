"""Metrics of a run: RMS error, 2 % settling time, overshoot, max |u|; critical delay by bisection."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from app.errors import UsageError


def rms(x: np.ndarray, axis: int = 0) -> np.ndarray:
    """Root mean square along ``axis`` (per joint for a (steps, n) array)."""
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.mean(x * x, axis=axis))


def settling_time(t: np.ndarray, q: np.ndarray, target: np.ndarray, start: np.ndarray,
                  tolerance: float = 0.02) -> np.ndarray:
    """Per joint: the time after which |q − target| stays within tolerance × |target − start|.

    0 if it never leaves the band; inf if it is outside the band at the last sample.
    """
    t = np.asarray(t, dtype=float)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    target = np.asarray(target, dtype=float)
    band = tolerance * np.abs(target - np.asarray(start, dtype=float))
    out = np.zeros(q.shape[1])
    for j in range(q.shape[1]):
        outside = np.nonzero(np.abs(q[:, j] - target[j]) > band[j])[0]
        if outside.size == 0:
            out[j] = 0.0
        elif outside[-1] == q.shape[0] - 1:
            out[j] = math.inf
        else:
            out[j] = t[outside[-1] + 1]
    return out


def overshoot(q: np.ndarray, target: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Per joint: the largest excursion past the target, as a fraction of |target − start| (≥ 0)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    target = np.asarray(target, dtype=float)
    step = target - np.asarray(start, dtype=float)
    direction = np.sign(step)
    past = (q - target) * direction
    size = np.where(np.abs(step) > 0, np.abs(step), np.nan)
    return np.maximum(0.0, np.max(past, axis=0)) / size


@dataclass(frozen=True)
class CriticalDelay:
    critical_delay: float  # [s] the largest delay found bounded (= bounded_max)
    bounded_max: float  # [s]
    unbounded_min: float  # [s] inf if nothing up to the upper limit diverged
    runs: int


def critical_delay(bounded: Callable[[float], bool], low: float = 0.0, high: float = 0.5,
                   resolution: float = 0.001) -> CriticalDelay:
    """Bisection on the delay: ``bounded(d)`` runs the scenario with delay d and says if it stayed bounded.

    Assumes one boundary in [low, high]: bounded at low. Returns the bracket to ``resolution``.
    """
    if not resolution > 0.0:
        raise UsageError(f"resolution: expected a number > 0, got {resolution!r}")
    if not 0.0 <= low < high:
        raise UsageError(f"delay bracket: expected 0 <= low < high, got [{low!r}, {high!r}]")
    runs = 1
    if not bounded(low):
        return CriticalDelay(math.nan, math.nan, low, runs)
    runs += 1
    if bounded(high):
        return CriticalDelay(high, high, math.inf, runs)
    lo, hi = low, high
    while hi - lo > resolution * (1.0 + 1e-9):
        mid = 0.5 * (lo + hi)
        mid = round(mid / resolution) * resolution
        if mid <= lo or mid >= hi:
            break
        runs += 1
        if bounded(mid):
            lo = mid
        else:
            hi = mid
    return CriticalDelay(lo, lo, hi, runs)
