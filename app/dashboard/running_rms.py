"""Running figures since the last Reset: the RMS of the tracking error q − qd per joint, accumulated
every control period (as ``l1arm run`` reports it over a whole run)."""

from __future__ import annotations

import numpy as np


class RunningRms:
    """Explicit state: the sum of squares per joint and the number of periods added."""

    def __init__(self, n: int):
        self.sum_sq = np.zeros(n)
        self.count = 0

    def add(self, record) -> None:
        """Add one period's record (its ``q`` and ``qd``; None is skipped)."""
        if record is not None:
            e = record.q - record.qd
            self.sum_sq += e * e
            self.count += 1

    @property
    def value(self) -> np.ndarray | None:
        """[rad] per joint, None before the first period."""
        return np.sqrt(self.sum_sq / self.count) if self.count else None


def rms_text(main: RunningRms, ghost: RunningRms | None) -> str:
    """One line per run: "RMS of q − qd since Reset [mrad]: 12.1, 8.0, 3.2"."""
    def row(name: str, rms: RunningRms) -> str:
        v = rms.value
        return f"{name} " + ("—" if v is None else ", ".join(f"{1e3 * x:.3g}" for x in v))
    rows = [row("main", main)] + ([row("ghost", ghost)] if ghost is not None else [])
    return "**RMS of q − qd since Reset** [mrad, per joint]: " + " · ".join(rows)
