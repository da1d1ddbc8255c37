"""The error a BatchPlant argument of the wrong shape, type or value raises."""

from __future__ import annotations

import numpy as np

from .errors import RobotError


class BatchPlantError(RobotError):
    """A BatchPlant argument of the wrong shape, type or value; carries ``what``, ``expected``, ``got``."""

    def __init__(self, what: str, expected: str, got):
        self.what = what
        self.expected = expected
        self.got = got
        text = repr(got)
        if len(text) > 80:
            text = text[:77] + "..."
        super().__init__(f"batch plant {what}: expected {expected}, got {text}")


def shape_of(x) -> str:
    return f"shape {np.shape(x)}"
