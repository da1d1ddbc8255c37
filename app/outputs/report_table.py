"""The rows of the reproduction report and how their numbers are printed."""

from __future__ import annotations

#: the critical delay is reported at the last horizon, where it has settled (docs/measurements.md)
CRITICAL_DELAY_HORIZONS_S = (20.0, 30.0, 45.0, 60.0)
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Row:
    experiment: str
    metric: str
    ours: str
    paper: str
    note: str = ""


def fmt(x, digits: int = 4) -> str:
    """A metric with ``digits`` decimals; — for a missing or non-finite one."""
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def ms(seconds: float) -> str:
    """Seconds as whole milliseconds; ∞ for none found."""
    return "∞" if math.isinf(seconds) else ("—" if math.isnan(seconds) else f"{seconds * 1e3:.0f}")


def switch_text(switches) -> str:
    return "; ".join(f"{s['t']:.3f} s {s['from']}→{s['to']}" for s in switches)
