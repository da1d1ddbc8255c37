"""The headless viser client of the dashboard tests (app.dashboard.probe_client), a free port, and a poll."""

from __future__ import annotations

import time

from app.dashboard.probe_client import ProbeClient as ViserTestClient  # noqa: F401 - the tests' name for it
from app.dashboard.probe_client import free_port  # noqa: F401


def wait_for(predicate, timeout: float = 10.0, interval: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())
