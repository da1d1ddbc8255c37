"""What one delay-margin computation stands for: the panel's settings that change it, and its search.

The margin is the critical delay of the scenario the panel stands for (``scenario_for``) over a
finite horizon, whatever the delay slider says. ``margin_key`` names the settings it depends on:
everything ``scenario_for`` reads except the delay itself (speed and the plot window are not in
the scenario at all); a result is shown only while the current settings have its key.
"""

from __future__ import annotations

from dataclasses import dataclass

from app.analysis.critical_search import with_delay
from app.analysis.delay_search_args import DelaySearchArgs
from app.config import Scenario

from ..live_scenario import scenario_for
from ..allowed_values import RANGES
from ..settings import Settings

#: the settings every mode's margin depends on
MARGIN_FIELDS = ("robot", "mode", "controller", "noise", "base_motion", "applies_to")
#: and those a mode's scenario also reads (the step's target; the switching thresholds)
MODE_FIELDS = {"step": ("alpha",), "drag": ("f_cr", "v_cr", "paper_rule"), "switching": ("f_cr", "v_cr", "paper_rule")}
#: [s] the run length searched: tracking runs go 16 delays to a batch (30 s take ~13 s of one core);
#: command following is one run per delay (bisection), so its horizon is shorter (20 s take ~20 s)
HORIZON_S = {"tracking": 30.0, "command following": 20.0}
RESOLUTION_S = 0.001  # [s] as `l1arm critical-delay`'s default
HIGH_S = RANGES["delay_ms"].high / 1000.0  # [s] the search's upper end: the delay slider's


def margin_key(settings: Settings) -> tuple:
    """The values of the settings the margin depends on, in ``MARGIN_FIELDS`` + ``MODE_FIELDS`` order."""
    names = MARGIN_FIELDS + MODE_FIELDS.get(settings.mode, ())
    return tuple((name, getattr(settings, name)) for name in names)


def task_kind(mode: str) -> str:
    return "command following" if mode in ("drag", "switching") else "tracking"


@dataclass(frozen=True)
class MarginJob:
    """One search: the settings it was asked for, its horizon [s], resolution [s] and upper end [s]."""

    settings: Settings
    horizon_s: float
    resolution_s: float = RESOLUTION_S
    high_s: float = HIGH_S
    linear: bool = True  # first the horizon-free margin (linearized or Floquet), then the search

    def __post_init__(self):
        _ = self.search_args  # validated by the one validator of a search's numbers (a UsageError)

    @property
    def search_args(self) -> DelaySearchArgs:
        return DelaySearchArgs(self.horizon_s, self.resolution_s, self.high_s)

    @classmethod
    def for_settings(cls, settings: Settings, horizon_s: float | None = None, resolution_s: float = RESOLUTION_S,
                     high_s: float = HIGH_S, linear: bool = True) -> "MarginJob":
        """The job of a panel state (horizon: ``HORIZON_S`` of its task kind unless given)."""
        horizon = HORIZON_S[task_kind(settings.mode)] if horizon_s is None else horizon_s
        return cls(settings, float(horizon), float(resolution_s), float(high_s), bool(linear))

    @property
    def key(self) -> tuple:
        """Equal keys, equal margins: the settings that matter and the search's numbers."""
        return margin_key(self.settings) + (("search", self.horizon_s, self.resolution_s, self.high_s, self.linear),)

    def scenario(self) -> Scenario:
        """The scenario searched: the panel's (``scenario_for``), no delay, ``horizon_s`` long."""
        return with_delay(scenario_for(self.settings), 0.0, self.horizon_s)
