"""What a user takes home: the live settings as a scenario YAML that ``l1arm run`` reproduces."""

from __future__ import annotations

import dataclasses

import yaml

from app.config import Scenario
from app.config.robot_variant import joined

from .live_scenario import scenario_for
from .settings import Settings

SAVED_DURATION_S = 30.0  # [s] a saved live scenario's duration when its built-in one is open-ended
OPEN_ENDED_S = 600.0  # [s] built-in durations above this (the drag demo's hour) count as open-ended


def _plain(value):
    """Dataclass values as YAML-safe plain types (tuples as lists)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def saved_scenario(settings: Settings, builtin_duration: float) -> Scenario:
    """The scenario a panel state stands for, with a finite duration: the built-in one's, or
    ``SAVED_DURATION_S`` when that one is open-ended."""
    duration = builtin_duration if builtin_duration <= OPEN_ENDED_S else SAVED_DURATION_S
    sc = scenario_for(settings)
    return dataclasses.replace(sc, name=f"dashboard-{settings.mode}-{settings.robot}", duration=duration,
                               description=(f"saved from the l1arm dashboard (sim.dt = {sc.sim.dt * 1e3:g} ms, the "
                                            f"dashboard's; the built-in {settings.mode} scenario: {sc.description})")[:400])


def scenario_yaml(scenario: Scenario) -> str:
    """YAML written from the Scenario dataclass, every key spelled out (the strict loader reads it back)."""
    header = ("# l1arm scenario saved from the dashboard; reproduce with:  l1arm run THIS_FILE.yaml --json\n"
              "# (a drag run's live wrist path is not in the file: the wrist stays where it attaches)\n")
    return header + yaml.safe_dump(_plain(joined(dataclasses.asdict(scenario))), sort_keys=False,
                                   allow_unicode=True)
