"""The per-run parts of a batched simulation that are not plant or controller: the delay line,
velocity noise with one seeded stream per run and base motion (eq. 30).

Each works on arrays with a leading run axis; a single run is a batch of one.
"""

from __future__ import annotations

import numpy as np

from app.config import Scenario
from app.errors import AppError, quoted


class BatchDelayLine:
    """B ring buffers of past commands, one delay (in periods) per run, one shared write index.

    ``push(x)`` stores x (B, width) and returns, per run, the value pushed ``steps[k]`` calls ago
    (x itself where steps = 0; zeros before the start: no command was sent before t = 0).
    ``capacity`` periods of history are kept (at least the longest delay), so a delay raised live
    reads commands that were really sent, never zeros inserted at the change.
    """

    def __init__(self, steps, width: int, capacity: int = 0):
        self.steps = np.array(steps, dtype=int).reshape(-1)
        if np.any(self.steps < 0):
            raise AppError(f"delay steps: expected >= 0, got {quoted(self.steps.tolist())}")
        self.B, self.width = len(self.steps), int(width)
        self.capacity = max(int(self.steps.max()), int(capacity))
        self._buf = np.zeros((max(self.capacity, 1), self.B, self.width))
        self._i = 0  # where the next push writes
        self._rows = np.arange(self.B)

    @property
    def keeps_history(self) -> bool:
        return self.capacity > 0

    def peek(self) -> np.ndarray:
        """What the next ``push`` returns for runs with steps > 0 (the command reaching the plant now)."""
        return self._buf[(self._i - self.steps) % max(self.capacity, 1), self._rows]

    def push(self, x: np.ndarray) -> np.ndarray:
        if self.capacity == 0:
            return np.array(x, dtype=float)
        out = self.peek()
        self._buf[self._i] = x
        self._i = (self._i + 1) % self.capacity
        return np.where((self.steps == 0)[:, None], x, out)

    def set_steps(self, k: int, steps: int) -> None:
        """Change run k's delay live (within the capacity); the history it reads continues."""
        steps = int(steps)
        if not 0 <= steps <= self.capacity:
            raise AppError(f"delay steps: expected 0..{self.capacity} (the history kept), got {steps}")
        self.steps[k] = steps


class BatchNoise:
    """Uniform velocity noise ±a_k per run, redrawn every ``hold_k`` s from run k's own seeded stream."""

    def __init__(self, scenarios: list[Scenario], n: int):
        self.B, self.n = len(scenarios), n
        self.amplitude = np.array([sc.noise.velocity for sc in scenarios], dtype=float)
        self.hold = np.array([sc.noise.hold for sc in scenarios], dtype=float)
        self.rngs = [np.random.default_rng(sc.seed) for sc in scenarios]
        self.value = np.zeros((self.B, n))
        self.next = np.zeros(self.B)
        self.any_active = bool(np.any(self.amplitude > 0.0))

    def set_amplitude(self, k: int, amplitude: float) -> None:
        self.amplitude[k] = max(0.0, float(amplitude))
        if self.amplitude[k] == 0.0:
            self.value[k] = 0.0
        self.any_active = bool(np.any(self.amplitude > 0.0))

    def sample(self, t: float) -> np.ndarray:
        """The noise of this period (B, n): runs that are due draw from their streams, the others hold."""
        due = np.flatnonzero((self.amplitude > 0.0) & (t >= self.next - 1e-9))
        for k in due:
            a = self.amplitude[k]
            self.value[k] = self.rngs[k].uniform(-a, a, self.n)
            self.next[k] = t + self.hold[k]
        return self.value


class BatchBaseMotion:
    """Eq. 30 per run: a_world_base = A (sin ωt, cos ωt, cos ωt) [m/s²] where enabled, else 0."""

    def __init__(self, scenarios: list[Scenario]):
        self.enabled = np.array([sc.base_motion.enabled for sc in scenarios], dtype=bool)
        self.amplitude = np.array([sc.base_motion.amplitude for sc in scenarios], dtype=float)
        self.omega = np.array([sc.base_motion.omega for sc in scenarios], dtype=float)
        self.any_enabled = bool(self.enabled.any())

    def set_enabled(self, k: int, enabled: bool) -> None:
        self.enabled[k] = bool(enabled)
        self.any_enabled = bool(self.enabled.any())

    def acceleration(self, t: float) -> np.ndarray:
        s, c = np.sin(self.omega * t), np.cos(self.omega * t)
        a = self.amplitude[:, None] * np.stack([s, c, c], axis=1)
        return np.where(self.enabled[:, None], a, 0.0)
