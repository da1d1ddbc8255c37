"""Simulated time against the wall clock: how many periods are due (``Pace``), and the real-time
factor the status shows: simulated seconds per wall second over the last second, relative to the
chosen speed (1.0: keeping up)."""

from __future__ import annotations

import time
from collections import deque

from app.errors import AppError, quoted

RTF_WINDOW_S = 1.0  # [s] the real-time factor is measured over this much wall time
MAX_LAG_S = 2.0  # behind the wall clock by more than this (× speed): drop the lost time and say so
RTF_WARN = 0.97  # measured / target below this raises the "cannot keep up" flag (3 %: one tick of jitter)


class RealTimeMeter:
    """Explicit state: the (wall [s], simulated [s]) samples of the last ``window_s`` of wall time."""

    def __init__(self, window_s: float = RTF_WINDOW_S):
        if not window_s > 0.0:
            raise AppError(f"real-time window: expected a duration > 0 s, got {quoted(window_s)}")
        self.window_s = float(window_s)
        self._samples: deque[tuple[float, float]] = deque()

    def restart(self) -> None:
        """Forget the samples (time was re-anchored)."""
        self._samples.clear()

    def add(self, wall_s: float, sim_s: float, speed: float) -> float | None:
        """Add a sample; the factor over the window once it spans half of it (None before)."""
        samples = self._samples
        samples.append((wall_s, sim_s))
        while len(samples) > 2 and wall_s - samples[1][0] >= self.window_s:
            samples.popleft()
        (w0, s0), (w1, s1) = samples[0], samples[-1]
        if w1 - w0 < 0.5 * self.window_s:
            return None
        return (s1 - s0) / (w1 - w0) / speed


class Pace:
    """Explicit state: where simulated time was anchored to the wall clock, the meter, the factor
    measured and whether the run is behind."""

    def __init__(self, clock=time.perf_counter):
        self.clock = clock  # [s] the wall clock (a test may pass a controllable one)
        self.meter = RealTimeMeter()
        self.real_time_factor = 1.0  # measured over the last second, relative to the speed
        self.behind = False
        self.anchor(0.0)

    def anchor(self, sim_t: float) -> None:
        """Simulated time follows the wall clock from now on, starting at ``sim_t`` [s]."""
        self.wall0, self.sim0 = self.clock(), sim_t
        self.meter.restart()
        self.real_time_factor = 1.0

    def target(self, now: float, speed: float) -> float:
        """[s] the simulated time the wall clock asks for at ``now``."""
        return self.sim0 + (now - self.wall0) * speed

    def due_steps(self, sim_t: float, dt: float, speed: float) -> int:
        """Periods due now; over ``MAX_LAG_S`` (× speed) behind, the lost time is dropped and said."""
        now = self.clock()
        lag = self.target(now, speed) - sim_t
        if lag > MAX_LAG_S * max(1.0, speed):
            self.behind = True
            self.sim0, self.wall0 = sim_t, now  # re-anchor
            return 0
        return int(lag / dt)

    def measure(self, sim_t: float, speed: float) -> None:
        factor = self.meter.add(self.clock(), sim_t, speed)
        if factor is not None:
            self.real_time_factor, self.behind = factor, factor < RTF_WARN
