"""The real-time factor the status shows: simulated seconds per wall second over the last second,
relative to the chosen speed (1.0: keeping up)."""

from __future__ import annotations

from collections import deque

from app.errors import AppError, quoted

RTF_WINDOW_S = 1.0  # [s] the real-time factor is measured over this much wall time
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
