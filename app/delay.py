"""Actuator delay line: a ring buffer of past commands, ``round(delay / dt)`` periods long."""

from __future__ import annotations

import numpy as np


class DelayLine:
    """``push(x)`` stores x and returns the value pushed ``steps`` calls ago (zeros at first)."""

    def __init__(self, steps: int, width: int):
        if steps < 0:
            raise ValueError(f"delay steps: expected >= 0, got {steps!r}")
        self.steps = int(steps)
        self.width = int(width)
        self._buf = np.zeros((max(self.steps, 1), self.width))
        self._i = 0

    def reset(self) -> None:
        self._buf[:] = 0.0
        self._i = 0

    def push(self, x: np.ndarray) -> np.ndarray:
        if self.steps == 0:
            return np.array(x, dtype=float)
        out = self._buf[self._i].copy()
        self._buf[self._i] = x
        self._i = (self._i + 1) % self.steps
        return out

    def peek(self) -> np.ndarray:
        """What the next ``push`` returns (the command that reaches the plant now)."""
        return self._buf[self._i].copy()

    def resized(self, steps: int) -> "DelayLine":
        """A new line of another length that continues with the most recent commands."""
        new = DelayLine(steps, self.width)
        if self.steps and steps:
            # oldest-first history of this line
            hist = np.roll(self._buf, -self._i, axis=0)
            take = min(steps, self.steps)
            new._buf[steps - take:] = hist[self.steps - take:]
        return new
