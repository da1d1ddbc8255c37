"""Search stand-ins for the margin service's process tests (importable by a spawned child)."""

from __future__ import annotations

import os
import time


def never_ends(scenario, horizon_s, resolution_s, high_s):
    """A search that runs until it is terminated."""
    time.sleep(600)


def raises(scenario, horizon_s, resolution_s, high_s):
    raise RuntimeError("boom: the search broke")


def dies(scenario, horizon_s, resolution_s, high_s):
    os._exit(3)
