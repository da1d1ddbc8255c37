"""Experiments composed of runs: the critical delay of a scenario."""

from __future__ import annotations

import dataclasses

from .metrics import CriticalDelay, critical_delay
from .scenario import Scenario
from .sim import make_simulation


def with_delay(scenario: Scenario, seconds: float, horizon: float | None = None) -> Scenario:
    changes = {"delay": dataclasses.replace(scenario.delay, seconds=float(seconds))}
    if horizon is not None:
        changes["duration"] = float(horizon)
    return dataclasses.replace(scenario, **changes)


def find_critical_delay(scenario: Scenario, horizon: float | None = None, resolution: float = 0.001,
                        high: float = 0.5) -> CriticalDelay:
    """Bisection on ``delay.seconds``: bounded = the run ends with status ok (no divergence)."""
    resolution = max(resolution, scenario.sim.dt)  # the delay line counts whole control periods

    def bounded(d: float) -> bool:
        return make_simulation(with_delay(scenario, d, horizon)).run().status == "ok"

    return critical_delay(bounded, 0.0, high, resolution)
