"""The simulation wing: one ``Simulation`` composed with a task, the delay line, typed results."""

from .batch_parts import BatchDelayLine
from .batch_run import group_batches, run_batch
from .engine import BatchSimulation
from .results import COMMAND_FIELDS, MODE_CODES, TRAJECTORY_FIELDS, CommandLog, CommandSample, RunResult, StepRecord
from .scenario_run import run_scenario
from .simulation import Simulation, make_simulation

__all__ = ["COMMAND_FIELDS", "MODE_CODES", "TRAJECTORY_FIELDS", "BatchDelayLine", "BatchSimulation", "CommandLog",
           "CommandSample", "RunResult", "Simulation", "StepRecord", "group_batches", "make_simulation", "run_batch",
           "run_scenario"]
