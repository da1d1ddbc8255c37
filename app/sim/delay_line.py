"""Actuator delay line: a ring buffer of past commands, ``round(delay / dt)`` periods long.

The line remembers the last ``capacity`` commands (at least ``steps``), so changing the delay
live reads further back into a history that really happened: growing the delay replays commands
that were already sent, never zeros (docs/model.md, "Where the actuator delay acts").
"""

from __future__ import annotations

import numpy as np

from app.errors import AppError, quoted


class DelayLine:
    """``push(x)`` stores x and returns the value pushed ``steps`` calls ago (zeros before the start)."""

    def __init__(self, steps: int, width: int, capacity: int | None = None):
        steps = int(steps)
        if steps < 0:
            raise AppError(f"delay steps: expected >= 0, got {quoted(steps)}")
        self.steps = steps
        self.width = int(width)
        self.capacity = max(steps, int(capacity or 0))
        self._buf = np.zeros((max(self.capacity, 1), self.width))
        self._i = 0  # where the next push writes
        self._filled = 0  # how many pushes the buffer holds (up to capacity)

    def reset(self) -> None:
        self._buf[:] = 0.0
        self._i = 0
        self._filled = 0

    def push(self, x: np.ndarray) -> np.ndarray:
        if self.capacity == 0:
            return np.array(x, dtype=float)
        out = self.peek()
        self._buf[self._i] = x
        self._i = (self._i + 1) % self.capacity
        self._filled = min(self._filled + 1, self.capacity)
        if self.steps == 0:
            return np.array(x, dtype=float)
        return out

    def peek(self) -> np.ndarray:
        """What the next ``push`` returns (the command that reaches the plant now) if ``steps`` > 0."""
        return self._buf[(self._i - self.steps) % self.capacity].copy()

    def history(self) -> np.ndarray:
        """The commands held, oldest first ((filled, width))."""
        if self._filled == 0:
            return np.zeros((0, self.width))
        idx = (self._i - self._filled + np.arange(self._filled)) % self.capacity
        return self._buf[idx].copy()

    def resized(self, steps: int) -> "DelayLine":
        """A line of another length continuing the same history of commands.

        Where the new delay reaches further back than the history held, the oldest command held
        is repeated (the line never invents a zero command); before the first push it is zero.
        """
        new = DelayLine(steps, self.width, max(self.capacity, steps))
        hist = self.history()
        if len(hist):
            take = min(len(hist), new.capacity)
            pad = min(steps, new.capacity) - take
            rows = np.vstack([np.repeat(hist[:1], max(pad, 0), axis=0), hist[len(hist) - take:]])
            new._buf[: len(rows)] = rows
            new._filled = len(rows)
            new._i = len(rows) % new.capacity
        return new
