"""The batched bracket search for the critical delay agrees with plain bisection to the resolution."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from app.analysis import critical_search
from app.analysis.critical_search import bracket_search, with_delay
from app.analysis.delay_search_args import DelaySearchArgs
from app.analysis.metrics import critical_delay
from app.config import load_scenario
from app.sim import run_scenario


def _fake_batch(threshold: float, dt: float):
    """run_batch stand-in: bounded iff the delay (in whole periods) is at most ``threshold``; counts batches."""
    calls = []

    def run_batch(scenarios, record_trajectory=True):
        calls.append(len(scenarios))
        return [SimpleNamespace(status="ok" if round(sc.delay.seconds / dt) * dt <= threshold + 1e-12 else "diverged",
                                sim_time=sc.duration) for sc in scenarios]

    return run_batch, calls


@pytest.mark.parametrize("threshold", [0.0, 0.0004, 0.001, 0.0137, 0.2031, 0.2335, 0.3999, 0.45, 0.6])
@pytest.mark.parametrize("resolution,high", [(0.001, 0.4), (0.001, 0.5), (0.005, 0.5), (0.0005, 0.2)])
def test_bracket_equals_bisection_on_a_known_boundary(monkeypatch, threshold, resolution, high):
    """With one boundary, the bracket (bounded_max, unbounded_min) is bisection's, in fewer rounds."""
    sc = load_scenario("sinusoid", ["duration=1"])
    fake, calls = _fake_batch(threshold, sc.sim.dt)
    monkeypatch.setattr(critical_search, "run_batch", fake)
    found = bracket_search(sc, DelaySearchArgs(None, resolution, high)).found
    batches = list(calls)
    ref = critical_delay(lambda d: fake([with_delay(sc, d)])[0].status == "ok", 0.0, high, max(resolution, sc.sim.dt))
    assert (found.bounded_max, found.unbounded_min) == (ref.bounded_max, ref.unbounded_min) or (
        math.isnan(found.bounded_max) and math.isnan(ref.bounded_max))
    assert max(batches) <= 16 and len(batches) <= 4


def test_bracket_equals_bisection_on_the_simulation():
    """On the paper's sinusoid over 3 s both give the same 5 ms bracket."""
    sc = load_scenario("sinusoid")
    found = bracket_search(sc, DelaySearchArgs(3.0, 0.005, 0.4))
    ref = critical_delay(lambda d: run_scenario(with_delay(sc, d, 3.0), record_trajectory=False).status == "ok",
                         0.0, 0.4, 0.005)
    assert (found.found.bounded_max, found.found.unbounded_min) == (ref.bounded_max, ref.unbounded_min)
    assert found.found.unbounded_min - found.found.bounded_max <= 0.005 + 1e-12
    assert found.rounds <= 3 and found.simulated_seconds <= found.found.runs * 3.0 + 1e-9


def test_searches_in_lockstep_equal_each_search_alone(monkeypatch):
    """Many searches sharing each round's batch give each one's own bracket, in as many batches as the longest."""
    sc = load_scenario("sinusoid", ["duration=1"])
    dt = sc.sim.dt
    thresholds = {0.1: 0.0137, 0.2: 0.2335, 0.3: 0.45, 0.4: 0.0}  # keyed by a field each scenario carries

    def fake(scenarios, record_trajectory=True):
        fake.calls += 1
        return [SimpleNamespace(status="ok" if round(s.delay.seconds / dt) * dt <= thresholds[s.noise.velocity]
                                + 1e-12 else "diverged", sim_time=s.duration) for s in scenarios]

    fake.calls = 0
    monkeypatch.setattr(critical_search, "run_batch", fake)
    scs = [load_scenario("sinusoid", ["duration=1", f"noise.velocity={v}"]) for v in thresholds]
    args = DelaySearchArgs(None, 0.001, 0.5)
    together = critical_search.bracket_searches(scs, args)
    lockstep_calls, fake.calls = fake.calls, 0
    alone = [bracket_search(s, args) for s in scs]
    assert [(a.found.bounded_max, a.found.unbounded_min, a.rounds) for a in together] == [
        (a.found.bounded_max, a.found.unbounded_min, a.rounds) for a in alone]
    assert lockstep_calls == max(a.rounds for a in alone) < fake.calls
