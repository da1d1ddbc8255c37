"""Experiments composed of runs: a named scenario's run, and the critical delay by bisection."""

from __future__ import annotations

import dataclasses

from app.config import Scenario, load_scenario
from app.sim import RunResult, run_scenario

from .metrics import CriticalDelay, critical_delay


def run_named(name: str, overrides: list[str] | tuple[str, ...] = ()) -> RunResult:
    """The run of a built-in scenario (or YAML path) with ``--set``-style overrides."""
    return run_scenario(load_scenario(name, list(overrides)))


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
        return run_scenario(with_delay(scenario, d, horizon), record_trajectory=False).status == "ok"

    return critical_delay(bounded, 0.0, high, resolution)
