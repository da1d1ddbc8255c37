"""The simulation wing: one ``Simulation`` composed with a task, the delay line, typed results."""

from .delay_line import DelayLine
from .results import COMMAND_FIELDS, MODE_CODES, TRAJECTORY_FIELDS, CommandLog, CommandSample, RunResult, StepRecord
from .simulation import Simulation, make_simulation

__all__ = ["COMMAND_FIELDS", "MODE_CODES", "TRAJECTORY_FIELDS", "CommandLog", "CommandSample", "DelayLine",
           "RunResult", "Simulation", "StepRecord", "make_simulation"]
