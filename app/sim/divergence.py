"""When a run has diverged: the state grew past a bound, not the reference jumped.

The rule of the CLI runs (and the paper's experiments): a run diverges at the start of the first
period whose state is not finite or whose |q − qd|∞ exceeds ``sim.divergence_bound``. A live
reference jump (the dashboard's Step α moved from 1 to −2 rad) opens an error of the jump's size
in one period without anything having grown, so ``reference_jumped`` widens the bound by the
jump's size for ``JUMP_GRACE_S`` of simulated time: an unstable loop keeps growing past the
widened bound (or to a non-finite state), a stable one closes the error long before the grace
ends. Without a live jump the rule is exactly the CLI's (the golden runs check it bit for bit).
"""

from __future__ import annotations

import math

from app.errors import AppError

JUMP_GRACE_S = 5.0  # [s] of simulated time a commanded jump widens the bound


class DivergenceMonitor:
    """Explicit state: the bound [rad], and the widening of a recent reference jump [rad]."""

    def __init__(self, bound: float):
        if not (math.isfinite(bound) and bound > 0.0):
            raise AppError(f"divergence bound: expected a positive finite number of radians, got {bound!r}")
        self.bound = float(bound)  # [rad] the scenario's |q − qd|∞ bound
        self.slack = 0.0  # [rad] added by a live reference jump
        self.slack_until = -math.inf  # [s] simulated time the widening lasts to
        self.limit = self.bound  # [rad] bound + slack: what the per-period check compares with

    def reference_jumped(self, t: float, size: float) -> None:
        """A live change of the reference at t [s] moved qd by ``size`` [rad] (∞-norm) at once."""
        size = abs(float(size))
        if not math.isfinite(size):
            raise AppError(f"reference jump: expected a finite size in rad, got {size!r}")
        still = self.slack if t < self.slack_until else 0.0
        self.slack = still + size
        self.slack_until = float(t) + JUMP_GRACE_S
        self.limit = self.bound + self.slack

    def exceeded(self, t: float, err: float) -> bool:
        """True if |q − qd|∞ = ``err`` [rad] at t [s] is past the bound (NaN is past every bound).

        ``BatchSimulation._check_divergence`` calls this only when ``err`` is past the scenario's bound."""
        if self.slack and t >= self.slack_until:  # the grace is over: back to the scenario's bound
            self.slack, self.limit = 0.0, self.bound
        return not err <= self.limit
