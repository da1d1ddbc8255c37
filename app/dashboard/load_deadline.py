"""A wait's deadline counted in the CPU a process can expect, not in wall seconds.

A test or a bench that waits for the dashboard ("until the loop has run 2 s", "until the page shows
the margin") needs a timeout to fail a hang, but a fixed wall-clock one fails a healthy dashboard on a
busy machine: with two busy loops and a test suite on 2 cores a thread gets a tenth of a core, and a
30 s wait needs 300 s. ``LoadScaledDeadline`` counts each elapsed wall second as the share of a core a
runnable thread can expect at that moment, ``min(1, cores / load)`` from the 1-minute load average, so
the budget is unchanged on a quiet machine and stretches with the load, at most ``max_stretch`` times.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from app.errors import AppError


def cpu_share(load_1min: float, cores: int) -> float:
    """The share of a core a runnable thread can expect: ``cores / load``, at most 1 (load ≤ cores is quiet)."""
    if cores < 1:
        raise AppError(f"cpu_share: expected at least one core, got {cores}")
    return 1.0 if load_1min <= cores else cores / load_1min


def _machine_share() -> float:
    try:
        return cpu_share(os.getloadavg()[0], os.cpu_count() or 1)
    except OSError:  # no load average on this platform: count wall time
        return 1.0


MAX_STRETCH = 16.0  # a wait is stretched at most this many times (a hang still fails)


def _counted(share: float, max_stretch: float) -> float:
    """The share a wall second counts for: the machine's, within [1 / max_stretch, 1]."""
    return max(1.0 / max_stretch, min(1.0, share))


def load_stretch(max_stretch: float = MAX_STRETCH) -> float:
    """How many wall seconds one second of expected CPU takes on this machine now (1 when quiet, ≤ ``max_stretch``)."""
    return 1.0 / _counted(_machine_share(), max_stretch)


class LoadScaledDeadline:
    """``budget_s`` seconds of expected CPU, spent as wall time passes × the machine's share at each check."""

    def __init__(self, budget_s: float, max_stretch: float = MAX_STRETCH, clock: Callable[[], float] = time.monotonic,
                 share: Callable[[], float] = _machine_share):
        if not budget_s >= 0.0:
            raise AppError(f"LoadScaledDeadline: expected a budget ≥ 0 s, got {budget_s!r}")
        if not max_stretch >= 1.0:
            raise AppError(f"LoadScaledDeadline: expected max_stretch ≥ 1, got {max_stretch!r}")
        self.budget_s = float(budget_s)
        self._clock, self._share = clock, share
        self._max_stretch = float(max_stretch)
        self._last = clock()
        self.spent_s = 0.0  # [s] of expected CPU
        self.wall_s = 0.0  # [s] of wall time since the start

    def expired(self) -> bool:
        """Advance by the wall time since the last check, weighted by the share now; True once the budget is spent."""
        now = self._clock()
        step = max(0.0, now - self._last)
        self._last = now
        self.wall_s += step
        self.spent_s += step * _counted(self._share(), self._max_stretch)
        return self.spent_s >= self.budget_s


def wait_until(predicate: Callable[[], bool], timeout: float = 10.0, interval: float = 0.05) -> bool:
    """Poll ``predicate`` every ``interval`` s until it holds (True) or ``timeout`` s of expected CPU pass (its last value)."""
    deadline = LoadScaledDeadline(timeout)
    while not deadline.expired():
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())
