"""Experiments composed of runs: a named scenario's run, and the critical delay (batched bracket search)."""

from __future__ import annotations

from app.config import Scenario, load_scenario
from app.sim import RunResult, run_scenario

from .critical_search import bracket_search, with_delay
from .delay_search_args import DelaySearchArgs
from .metrics import CriticalDelay, critical_delay

__all__ = ["DelaySearchArgs", "find_critical_delay", "run_named", "with_delay"]


def run_named(name: str, overrides: list[str] | tuple[str, ...] = ()) -> RunResult:
    """The run of a built-in scenario (or YAML path) with ``--set``-style overrides."""
    return run_scenario(load_scenario(name, list(overrides)))


def find_critical_delay(scenario: Scenario, args: DelaySearchArgs = DelaySearchArgs()) -> CriticalDelay:
    """The largest bounded ``delay.seconds`` to ``resolution``: 16 delays per batch and round
    (``critical_search``); bounded = the run ends with status ok (no divergence). The bisection of
    ``metrics.critical_delay`` gives the same bracket (tests/test_critical_search.py).

    Command following (drag, switching) stays single-run (docs/architecture.md): there the
    bisection runs one ``Simulation`` per delay, on the same grid (multiples of the resolution,
    never finer than dt), which takes far fewer runs than 16 per round."""
    if scenario.reference.type == "switching-task":
        horizon = args.horizon_for(scenario)
        res = max(args.resolution, scenario.sim.dt)
        return critical_delay(lambda d: run_scenario(with_delay(scenario, d, horizon)).status == "ok",
                              0.0, args.high, res)
    return bracket_search(scenario, args).found
