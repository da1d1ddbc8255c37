"""Configuration: scenario dataclasses, the strict YAML loader and the built-in scenarios."""

from .scenario import SCENARIO_DIR, Scenario, builtin_names, load_scenario, scenario_from_dict
from .sections import (DELAY_TARGETS, REFERENCE_TYPES, BaseMotionSpec, CommandSpec, ControllerSpec, DelaySpec,
                       InitialState, InteractionSpec, NoiseSpec, ReferenceSpec, SimSpec, SwitchingSpec, WristSpec)
from .task_on_robot import for_robot

__all__ = [
    "DELAY_TARGETS", "REFERENCE_TYPES", "SCENARIO_DIR", "BaseMotionSpec", "CommandSpec", "ControllerSpec",
    "DelaySpec", "InitialState", "InteractionSpec", "NoiseSpec", "ReferenceSpec", "Scenario", "SimSpec",
    "SwitchingSpec", "WristSpec", "builtin_names", "for_robot", "load_scenario", "scenario_from_dict",
]
