"""Per-robot variants of the built-in tasks: the paper's tasks moved to where another arm can do them.

The paper's sinusoid and steps start at the paper arm's upright pose (q = 0). Another catalog
robot tracks the sinusoid about its home pose with a smaller amplitude, and starts the step and
switching tasks from home. This is the one place that says so: the bench and the dashboard both
call ``for_robot``.
"""

from __future__ import annotations

import dataclasses

from .scenario import Scenario

PAPER_ROBOT = "paper-arm"
SINUSOID_ABOUT_HOME_AMPLITUDE = 0.3  # [rad]


def for_robot(scenario: Scenario, robot: str) -> Scenario:
    """``scenario`` on ``robot``: unchanged for the paper arm; about home for the others."""
    sc = dataclasses.replace(scenario, robot=robot)
    if robot == PAPER_ROBOT:
        return sc
    kind = sc.reference.type
    if kind == "sinusoid":
        return dataclasses.replace(
            sc, reference=dataclasses.replace(sc.reference, offset="home", amplitude=SINUSOID_ABOUT_HOME_AMPLITUDE),
            initial=dataclasses.replace(sc.initial, q="reference"))
    return dataclasses.replace(sc, initial=dataclasses.replace(sc.initial, q="home"))
