"""One scenario to its end, whichever engine path it takes."""

from __future__ import annotations

from app.config import Scenario

from .batch_run import run_batch
from .build import load_scenario_robot
from .results import RunResult
from .simulation import Simulation


def run_scenario(scenario: Scenario, record_trajectory: bool = True) -> RunResult:
    """A batch of one for trajectory tracking; the single-run ``Simulation`` for command following
    (which stays single-run: docs/architecture.md)."""
    if scenario.reference.type == "switching-task":
        return Simulation(scenario, load_scenario_robot(scenario)).run(record_trajectory=record_trajectory)
    return run_batch([scenario], record_trajectory)[0]
