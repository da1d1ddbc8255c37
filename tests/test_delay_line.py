"""The actuator delay line: a fixed delay returns the command pushed ``steps`` periods ago, and a
delay changed live continues the history of commands really sent (never zeros)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app.config import load_scenario
from app.errors import AppError
from app.sim import BatchDelayLine, make_simulation


def _commands(k: int, width: int = 2, runs: int = 1) -> np.ndarray:
    """(k, runs, width) commands, all non-zero and distinct."""
    return np.arange(1, k * runs * width + 1, dtype=float).reshape(k, runs, width)


@pytest.mark.parametrize("steps", [0, 1, 7, 40])
def test_fixed_delay_returns_the_command_pushed_steps_ago(steps):
    """push k returns push k − steps (zeros for the first ``steps`` pushes: nothing was sent before t = 0)."""
    line = BatchDelayLine([steps], 2, capacity=100)
    xs = _commands(200)
    out = np.array([line.push(x) for x in xs])
    np.testing.assert_array_equal(out[steps:], xs[: len(xs) - steps])
    assert np.all(out[:steps] == 0.0)


def test_each_run_has_its_own_delay():
    """In one line, run k returns what it was pushed steps[k] periods ago, independently of the others."""
    steps = [0, 3, 11, 40]
    line = BatchDelayLine(steps, 2)
    xs = _commands(120, runs=4)
    out = np.array([line.push(x) for x in xs])
    for k, s in enumerate(steps):
        np.testing.assert_array_equal(out[s:, k], xs[: len(xs) - s, k])


@pytest.mark.parametrize("old,new", [(10, 50), (0, 30), (50, 10), (25, 0)])
def test_changing_the_delay_after_a_history_continues_it(old, new):
    """After ``set_steps(new)`` the line returns exactly what was pushed ``new`` periods ago, as if the
    delay had always been ``new``: a longer delay replays commands really sent, never zeros."""
    line = BatchDelayLine([old], 2, capacity=400)
    xs = _commands(300)
    for x in xs[:200]:
        line.push(x)
    line.set_steps(0, new)
    out = np.array([line.push(x) for x in xs[200:]])
    np.testing.assert_array_equal(out, xs[200 - new: 300 - new])
    assert np.all(out != 0.0)


def test_a_delay_past_the_history_kept_is_refused():
    line = BatchDelayLine([5], 2, capacity=20)
    with pytest.raises(AppError, match="0..20"):
        line.set_steps(0, 21)


def test_raising_the_delay_live_keeps_the_adaptive_torque_continuous():
    """Sinusoid, 0 → 150 ms after 3 s with the dashboard's history: the torque reaching the plant
    in the next periods is the u computed 150 ms earlier (not zero), and the run stays bounded."""
    sc = load_scenario("sinusoid", ["duration=8"])
    sim = make_simulation(sc, delay_capacity_s=0.4)
    recs = [sim.step() for _ in range(3000)]
    sim.set_delay(0.15)
    after = [sim.step() for _ in range(400)]
    for k, rec in enumerate(after):
        source = recs[len(recs) + k - 150] if k < 150 else after[k - 150]
        np.testing.assert_array_equal(rec.u_applied, source.u)
    assert min(np.abs(r.u_applied).max() for r in after) > 0.1
    for _ in range(4600):
        sim.step()
    assert sim.status == "ok"
    fresh = make_simulation(dataclasses.replace(sc, delay=dataclasses.replace(sc.delay, seconds=0.15)))
    assert fresh.run().status == "ok"  # and the same delay from the start is bounded too
