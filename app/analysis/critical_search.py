"""The critical delay by a batched bracket search: many delays of one scenario in one batch per round.

Delays are tested on the grid of multiples of the resolution (never finer than dt: the delay
line counts whole periods), plus the bracket's upper end, as the bisection of ``metrics`` does.
Round one tests 0, ``high`` and delays spread between them; each later round tests up to
``points`` delays spread strictly inside the bracket (the largest bounded delay below the
smallest unbounded one), until no grid delay is left inside. With one boundary in [0, high] this
is the bisection's answer at the same resolution, in about log_(points+1) of its rounds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from app.config import Scenario
from app.sim import run_batch

from .delay_search_args import DelaySearchArgs
from .metrics import CriticalDelay

POINTS = 16  # delays per round


def with_delay(scenario: Scenario, seconds: float, horizon: float | None = None) -> Scenario:
    changes = {"delay": dataclasses.replace(scenario.delay, seconds=float(seconds))}
    if horizon is not None:
        changes["duration"] = float(horizon)
    return dataclasses.replace(scenario, **changes)


def _spread(lo: int, hi: float, points: int) -> list[int]:
    """Up to ``points`` grid indices strictly between lo and hi, evenly spread (all when few)."""
    first, last = lo + 1, math.ceil(hi) - 1
    if last < first:
        return []
    if last - first + 1 <= points:
        return list(range(first, last + 1))
    picks = np.rint(np.linspace(lo, hi, points + 2)[1:-1]).astype(int)
    return sorted({int(k) for k in picks if first <= k <= last})


@dataclasses.dataclass(frozen=True)
class DelaySearch:
    found: CriticalDelay
    rounds: int
    simulated_seconds: float  # [s] summed over every run of the search


def _search(scenario: Scenario, args: DelaySearchArgs, points: int):
    """One search as a generator: yields each round's scenarios, is sent their results, returns the
    ``DelaySearch`` (so that many searches can share each round's batch: ``bracket_searches``)."""
    horizon, high = args.horizon_for(scenario), args.high
    res = max(args.resolution, scenario.sim.dt)
    top = high / res  # the bracket's upper end in grid units (not always a grid point)
    runs, rounds, simulated = 0, 0, 0.0

    def test(units: list[float]):
        nonlocal runs, rounds, simulated
        delays = [high if u == top else u * res for u in units]
        results = yield [with_delay(scenario, d, horizon) for d in delays]
        runs, rounds = runs + len(units), rounds + 1
        simulated += sum(r.sim_time for r in results)
        return {u: r.status == "ok" for u, r in zip(units, results)}

    seen = yield from test([0, top] + _spread(0, top, points - 2))
    if not seen[0]:
        return DelaySearch(CriticalDelay(math.nan, math.nan, 0.0, runs), rounds, simulated)
    if seen[top]:
        return DelaySearch(CriticalDelay(high, high, math.inf, runs), rounds, simulated)
    while True:
        hi = min(u for u, ok in seen.items() if not ok)
        lo = max(u for u, ok in seen.items() if ok and u < hi)
        inside = _spread(lo, hi, points)
        if not inside:
            break
        seen = {u: ok for u, ok in seen.items() if lo <= u <= hi}
        seen.update((yield from test(inside)))
    lo_s = lo * res
    return DelaySearch(CriticalDelay(lo_s, lo_s, high if hi == top else hi * res, runs), rounds, simulated)


def bracket_searches(scenarios: list[Scenario], args: DelaySearchArgs, points: int = POINTS) -> list[DelaySearch]:
    """The searches of many scenarios in lockstep: each round's delays of every search still going
    run in one ``run_batch`` (which groups them by what a batch must share), so a table of searches
    costs the rounds of its longest search, each in batches of many runs; results in order."""
    searches = [_search(sc, args, points) for sc in scenarios]
    asked = {i: next(g) for i, g in enumerate(searches)}
    out: list[DelaySearch | None] = [None] * len(scenarios)
    while asked:
        order = list(asked)
        results = run_batch([sc for i in order for sc in asked[i]], record_trajectory=False)
        start = 0
        for i in order:
            mine, start = results[start:start + len(asked[i])], start + len(asked[i])
            try:
                asked[i] = searches[i].send(mine)
            except StopIteration as stop:
                out[i] = stop.value
                del asked[i]
    return out


def bracket_search(scenario: Scenario, args: DelaySearchArgs, points: int = POINTS) -> DelaySearch:
    """Bounded = the run ends with status ok; one ``run_batch`` (no trajectories) per round."""
    return bracket_searches([scenario], args, points)[0]
