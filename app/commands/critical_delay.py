"""``l1arm critical-delay SCENARIO``: the largest actuator delay that stays bounded.

``critical_delay_command`` is the library call (a ``CriticalDelayReport``); ``main`` prints it.
The options become one ``DelaySearchArgs`` (validated there, once) that the search takes as it is.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from app.analysis.delay_search_args import DEFAULT_HIGH_S, DEFAULT_RESOLUTION_S, DelaySearchArgs, \
    DelaySearchArgumentError
from app.analysis.experiments import find_critical_delay
from app.analysis.metrics import CriticalDelay
from app.config import Scenario, load_scenario
from app.errors import UsageError

from .options import add_overrides, finite_or_none, positive_float

NAME = "critical-delay"


@dataclass(frozen=True)
class CriticalDelayReport:
    scenario: Scenario
    horizon: float  # [s] the run length searched
    found: CriticalDelay

    def as_json(self) -> dict:
        sc, found = self.scenario, self.found
        return {"scenario": sc.name, "robot": sc.robot, "applies_to": sc.delay.applies_to,
                "omega_c": sc.controller.omega_c, "horizon": self.horizon,
                "critical_delay": finite_or_none(found.critical_delay), "bounded_max": finite_or_none(found.bounded_max),
                "unbounded_min": finite_or_none(found.unbounded_min), "runs": found.runs}


def search_args(horizon: float | None, resolution: float, high: float) -> DelaySearchArgs:
    """The options as the search's arguments; a refused one is named as its option (--horizon, --max, ...)."""
    try:
        return DelaySearchArgs(horizon, resolution, high)
    except DelaySearchArgumentError as exc:
        raise UsageError(f"--{exc.field}: {exc.message}") from None


def critical_delay_command(scenario: str, overrides=(), args: DelaySearchArgs = DelaySearchArgs()) \
        -> CriticalDelayReport:
    sc = load_scenario(scenario, list(overrides))
    try:
        horizon = args.horizon_for(sc)
    except DelaySearchArgumentError as exc:
        raise UsageError(f"--{exc.field}: {exc.message}") from None
    return CriticalDelayReport(sc, horizon, find_critical_delay(sc, args))


def register(sub) -> None:
    cd = sub.add_parser(NAME, help="largest actuator delay that stays bounded (batched bracket search; "
                                   "command following: bisection of single runs)")
    cd.add_argument("scenario")
    add_overrides(cd)
    cd.add_argument("--horizon", type=positive_float("--horizon"), help="[s] run length (default: the scenario's)")
    cd.add_argument("--resolution", type=positive_float("--resolution"), default=DEFAULT_RESOLUTION_S,
                    help=f"[s] (default {DEFAULT_RESOLUTION_S:g})")
    cd.add_argument("--max", dest="max_delay", type=positive_float("--max"), default=DEFAULT_HIGH_S,
                    help=f"[s] upper bracket (default {DEFAULT_HIGH_S:g})")
    cd.add_argument("--json", action="store_true")
    cd.add_argument("--floquet", action="store_true", help="also the Floquet margin of a periodic reference (a minute)")
    cd.set_defaults(handler=main)


def main(args) -> int:
    report = critical_delay_command(args.scenario, args.overrides,
                                    search_args(args.horizon, args.resolution, args.max_delay))
    out = report.as_json()
    from .margin import beside_search

    beside = beside_search(report.scenario, args.floquet)  # the horizon-free value, where the scenario allows it
    if beside is not None:
        out[f"{beside[0]}_margin"], out["margin_rho"] = finite_or_none(beside[1]), finite_or_none(beside[2])
    if args.json:
        print(json.dumps(out, allow_nan=False))
        return 0
    sc, found = report.scenario, report.found
    head = f"critical delay of {sc.name} ({sc.delay.applies_to} part, ωc = {sc.controller.omega_c:g})"
    if out["bounded_max"] is None:
        print(f"{head}: unbounded at every delay tried (already at 0 ms) ({found.runs} runs)")
    elif out["unbounded_min"] is None:
        print(f"{head}: bounded at every delay tried, up to {found.bounded_max * 1e3:.1f} ms ({found.runs} runs)")
    else:
        print(f"{head}: bounded up to {found.bounded_max * 1e3:.1f} ms, unbounded from "
              f"{found.unbounded_min * 1e3:.1f} ms ({found.runs} runs)")
    if beside is not None:
        at = f"at ρ = {beside[2]:.4g}" if out["margin_rho"] is not None else "no ρ"
        print(f"  {beside[0]} margin (no horizon, {at}): {beside[1] * 1e3:.1f} ms — the limit the "
              f"search approaches as the horizon ({report.horizon:g} s) grows")
    return 0
