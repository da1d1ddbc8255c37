"""Cheap margin searches for dashboard tests, and search stand-ins for the service's process tests (importable by a
spawned child)."""

from __future__ import annotations

import os
import time

from app.dashboard.margin.job import MarginJob
from app.dashboard.settings import Settings

#: cheap searches through the dashboard's own code path: 3 s horizon, coarse resolution (a real boundary inside)
CHEAP = {"sinusoid": dict(horizon_s=3.0, resolution_s=0.005, high_s=0.4),
         "drag": dict(horizon_s=3.0, resolution_s=0.01, high_s=0.4)}


def cheap_job(settings: Settings) -> MarginJob:
    """The dashboard's margin job with a 3 s horizon: a few seconds of one core instead of ~20 s per search."""
    return MarginJob.for_settings(settings, **CHEAP.get(settings.mode, CHEAP["sinusoid"]), linear=False)


def never_ends(scenario, horizon_s, resolution_s, high_s):
    """A search that runs until it is terminated."""
    time.sleep(600)


def raises(scenario, horizon_s, resolution_s, high_s):
    raise RuntimeError("boom: the search broke")


def dies(scenario, horizon_s, resolution_s, high_s):
    os._exit(3)
