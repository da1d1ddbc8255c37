"""The actuator delay line: a fixed delay returns the command pushed ``steps`` periods ago, and a
delay changed live continues the history of commands really sent (never zeros)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app.config import load_scenario
from app.sim import DelayLine, make_simulation


def _commands(k: int, width: int = 2) -> np.ndarray:
    return np.arange(1, k * width + 1, dtype=float).reshape(k, width)  # all non-zero, all distinct


@pytest.mark.parametrize("steps", [0, 1, 7, 40])
def test_fixed_delay_returns_the_command_pushed_steps_ago(steps):
    """push k returns push k − steps (zeros for the first ``steps`` pushes)."""
    line = DelayLine(steps, 2, capacity=100)
    xs = _commands(200)
    out = np.array([line.push(x) for x in xs])
    np.testing.assert_array_equal(out[steps:], xs[: len(xs) - steps])
    assert np.all(out[:steps] == 0.0)


@pytest.mark.parametrize("old,new", [(10, 50), (0, 30), (50, 10), (25, 0)])
def test_resizing_after_a_history_continues_it(old, new):
    """After ``resized(new)`` the line returns exactly what was pushed ``new`` periods ago, as if the
    delay had always been ``new`` — when the history is long enough to hold it."""
    line = DelayLine(old, 2, capacity=400)
    xs = _commands(300)
    for x in xs[:200]:
        line.push(x)
    line = line.resized(new)
    out = np.array([line.push(x) for x in xs[200:]])
    expected = np.vstack([xs[:300]])[200 - new: 300 - new]
    np.testing.assert_array_equal(out, expected)


def test_growing_past_the_history_repeats_the_oldest_command_not_zero():
    """A delay raised beyond what the line holds replays the oldest command held, never a zero."""
    line = DelayLine(5, 2, capacity=5)
    xs = _commands(50)
    for x in xs:
        line.push(x)
    line = line.resized(20)
    out = np.array([line.push(x) for x in _commands(20)])
    assert np.all(out != 0.0)
    np.testing.assert_array_equal(out[:15], np.repeat(xs[45:46], 15, axis=0))  # the oldest of the 5 held
    np.testing.assert_array_equal(out[15:], xs[45:])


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
