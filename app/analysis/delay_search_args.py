"""The critical-delay search's arguments, validated once: horizon, resolution and upper end.

``DelaySearchArgs`` is built from `l1arm critical-delay`'s options, from a sweep spec's
``critical_delay`` section and from the dashboard's margin job, and passed to the search as it
is; nothing downstream checks these numbers again. Its constructor checks each number (finite,
> 0) and resolution < max; ``horizon_for(scenario)`` checks what depends on the horizon, which a
scenario may supply (at least one control period, an upper end no longer than the horizon) and
gives the horizon the search runs [s]. Every search calls it before its first run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from app.config import Scenario
from app.errors import UsageError, quoted

DEFAULT_RESOLUTION_S = 0.001
DEFAULT_HIGH_S = 0.5


class DelaySearchArgumentError(UsageError):
    """A search argument outside what is allowed; ``field`` is horizon, resolution or max."""

    def __init__(self, field: str, message: str):
        self.field, self.message = field, message
        super().__init__(f"{field}: {message}")


def _positive(field: str, x) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or x <= 0:
        raise DelaySearchArgumentError(field, f"expected a finite number > 0, got {quoted(x)}")
    return float(x)


@dataclass(frozen=True)
class DelaySearchArgs:
    """horizon [s] (None: each scenario's duration), resolution [s], high [s]: the bracket's upper end."""

    horizon: float | None = None
    resolution: float = DEFAULT_RESOLUTION_S
    high: float = DEFAULT_HIGH_S

    def __post_init__(self):
        if self.horizon is not None:
            object.__setattr__(self, "horizon", _positive("horizon", self.horizon))
        object.__setattr__(self, "resolution", _positive("resolution", self.resolution))
        object.__setattr__(self, "high", _positive("max", self.high))
        if not self.resolution < self.high:
            raise DelaySearchArgumentError("resolution", f"expected a value below max ({self.high:g} s), "
                                                         f"got {self.resolution!r} s")

    def horizon_for(self, scenario: Scenario) -> float:
        """The horizon searched on ``scenario`` [s], checked against its control period."""
        horizon = scenario.duration if self.horizon is None else self.horizon
        dt = scenario.sim.dt
        if int(round(horizon / dt)) < 1:
            raise DelaySearchArgumentError("horizon", f"expected at least one control period (dt = {dt:g} s), "
                                                      f"got {horizon!r} s")
        if self.high > horizon:
            raise DelaySearchArgumentError("max", f"expected a delay no longer than the horizon ({horizon:g} s), "
                                                  f"got {self.high!r} s")
        return horizon
