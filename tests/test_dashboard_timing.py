"""How the dashboard's simulation thread keeps time, checked on a controllable clock.

The loop reads its wall clock through one callable (``SimulationLoop(clock=...)``). Here that clock
is a ``FakeClock`` the test advances, and a "slow machine" is a step that advances it: every
property below holds however busy the machine running the test is. The real-time figures
themselves are measured by ``l1arm bench`` (its dashboard section), never asserted.
"""

import threading

import pytest

from app.dashboard.inbox import Inbox
from app.dashboard.loop import TICK_S, SimulationLoop
from app.dashboard.settings import Settings
from app.dashboard.rtf import MAX_LAG_S, RTF_WARN


class FakeClock:
    """A wall clock [s] that moves only when told to."""

    def __init__(self, t0: float = 1000.0):
        self.now = t0

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def _loop(clock: FakeClock, **settings) -> SimulationLoop:
    return SimulationLoop(Settings(**settings), Inbox(), clock=clock)


def _run_ticks(loop: SimulationLoop, clock: FakeClock, wall_s: float) -> None:
    """Tick as ``run`` does, the clock moving one tick period between ticks."""
    for _ in range(int(round(wall_s / TICK_S))):
        clock.advance(TICK_S)
        loop.tick()


def _slow_steps(loop: SimulationLoop, clock: FakeClock, cost_s: float) -> None:
    """Each control period now costs ``cost_s`` of the fake wall clock (a machine too slow or too busy)."""
    step = loop.sim.step

    def slow_step():
        clock.advance(cost_s)
        step()

    loop.sim.step = slow_step


@pytest.mark.parametrize("speed", [0.125, 1.0, 4.0])
def test_simulated_time_follows_the_clock_times_the_speed_when_it_can(speed):
    """With steps that cost nothing, after every tick simulated time is within one control period of
    wall time × speed, the measured factor is 1 and no "cannot keep up" flag is raised."""
    clock = FakeClock()
    loop = _loop(clock, mode="sinusoid", speed=speed)
    t0 = loop.sim.t
    for _ in range(240):  # 2 s of wall time
        clock.advance(TICK_S)
        loop.tick()
        assert 0.0 <= loop.target_time(clock()) - loop.sim.t < loop.sim.dt
    assert loop.sim.t - t0 == pytest.approx(240 * TICK_S * speed, abs=1.5 * loop.sim.dt)  # whole periods only
    assert loop.real_time_factor == pytest.approx(1.0, abs=0.01)  # one period over the meter's 1 s window
    assert not loop.behind and "cannot keep up" not in loop.status_text()
    assert f"measured ×{speed:.2f}" in loop.status_text()


def test_a_starved_loop_says_it_cannot_keep_up_and_recovers():
    """Steps costing 3× their simulated time: the measured factor falls below the warning level and the
    status says "cannot keep up" with the measured rate; the lag is capped (lost time dropped, never
    more than MAX_LAG_S behind); once steps are cheap again the flag clears within the meter's window."""
    clock = FakeClock()
    loop = _loop(clock, mode="sinusoid")
    fast_step = loop.sim.step
    _slow_steps(loop, clock, 3.0 * loop.sim.dt)
    lags = []
    for _ in range(int(round(4.0 / TICK_S))):
        clock.advance(TICK_S)
        loop.tick()
        lags.append(loop.target_time(clock()) - loop.sim.t)
    assert loop.behind and loop.real_time_factor < RTF_WARN
    assert "⚠ cannot keep up: measured ×" in loop.status_text()
    assert max(lags) <= MAX_LAG_S + 0.1  # re-anchored: the lag never runs away
    loop.sim.step = fast_step
    _run_ticks(loop, clock, 2.0)
    assert not loop.behind and "cannot keep up" not in loop.status_text()


def test_a_starved_tick_yields_to_publishing_within_its_budget():
    """However far behind, one tick steps for at most about half a scene period of wall time before it
    publishes (the scene and status keep coming while the run cannot keep up)."""
    clock = FakeClock()
    loop = _loop(clock, mode="sinusoid")
    _slow_steps(loop, clock, 5.0 * loop.sim.dt)
    clock.advance(1.0)  # a second behind at once
    w0 = clock()
    loop.tick()
    assert 0.0 < clock() - w0 <= 0.5 / 30.0 + 10 * 5.0 * loop.sim.dt  # the budget, plus at most one chunk


def test_a_widget_flood_is_coalesced_and_never_blocks_the_loop():
    """Two threads putting 20 000 slider values each while the loop ticks: the inbox holds at most the
    latest value of each control, every tick still steps the run to the clock (exactly, the clock being
    controlled), and after the flood the last value put is the one in force."""
    clock = FakeClock()
    loop = _loop(clock, mode="sinusoid")
    last = {}

    def flood(key, values):
        for v in values:
            loop.inbox.put(key, v)
        last[key] = values[-1]

    base = loop.settings.controller
    omegas = [base.with_(omega_c=10.0 + (k % 20) * 0.5) for k in range(20_000)]
    omegas[-1] = base.with_(omega_c=13.5)
    threads = [threading.Thread(target=flood, args=("controller", omegas)),
               threading.Thread(target=flood, args=("speed", [1.0] * 20_000))]
    for th in threads:
        th.start()
    held = []
    while any(th.is_alive() for th in threads):
        held.append(len(loop.inbox._values))
        clock.advance(TICK_S)
        loop.tick()
        assert 0.0 <= loop.target_time(clock()) - loop.sim.t < loop.sim.dt
    for th in threads:
        th.join()
    clock.advance(TICK_S)
    loop.tick()
    assert max(held) <= 2  # one slot per control, never a queue
    assert loop.settings.controller == last["controller"] and loop.settings.controller.omega_c == 13.5
    assert loop.sim.status == "ok" and not loop.halted_reason and loop.errors == 0


def test_a_new_speed_keeps_the_present_lag():
    """Choosing a speed re-anchors the clock at the time wanted now: simulated time neither jumps nor
    loses what it had, and from then on runs at the new rate."""
    clock = FakeClock()
    loop = _loop(clock, mode="sinusoid")
    _run_ticks(loop, clock, 1.0)
    t = loop.sim.t
    loop.inbox.put("speed", 4.0)
    clock.advance(TICK_S)
    loop.tick()
    assert loop.sim.t - t < 5 * TICK_S * 4.0
    t1 = loop.sim.t
    _run_ticks(loop, clock, 1.0)
    assert loop.sim.t - t1 == pytest.approx(4.0, abs=2 * loop.sim.dt)


def test_the_bench_reports_the_dashboards_real_time_in_three_phases():
    """`l1arm bench`'s dashboard section runs a real dashboard with a client alone, with the ghost on and
    under a flood, and reports for each a factor, its 1 s windows and the CPU share — finite numbers, no
    halt, nothing printed on stdout (the JSON output stays parseable). Its values are not asserted."""
    import contextlib
    import io
    import math

    from app.dashboard.bench import PHASES, dashboard_bench, format_dashboard

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        d = dashboard_bench(seconds=1.0)
    assert out.getvalue() == ""
    assert tuple(d["phases"]) == PHASES
    for row in d["phases"].values():
        assert all(math.isfinite(row[k]) and row[k] > 0 for k in ("real_time_factor", "slowest_1s_factor",
                                                                    "mean_1s_factor", "dashboard_cpu_share"))
        assert row["halted"] == ""
    assert d["phases"]["slider flood (60/s)"]["messages_sent"] > 0
    assert format_dashboard(d).count("\n") == len(PHASES)
