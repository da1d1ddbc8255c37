"""A wait's timeout counted in expected CPU: unchanged on a quiet machine, stretched (bounded) on a busy one."""

import pytest

from app.dashboard.load_deadline import LoadScaledDeadline, cpu_share
from app.errors import AppError


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _wall_until_expired(share: float, budget_s: float = 10.0, max_stretch: float = 16.0) -> float:
    clock = FakeClock()
    d = LoadScaledDeadline(budget_s, max_stretch=max_stretch, clock=clock, share=lambda: share)
    while not d.expired():
        clock.t += 0.25
    return d.wall_s


def test_quiet_machine_waits_the_budget_in_wall_time():
    """With a whole core (share 1) a 10 s budget expires after 10 s of wall time, not before."""
    assert _wall_until_expired(1.0) == pytest.approx(10.0)


def test_busy_machine_waits_longer_in_proportion_and_at_most_max_stretch():
    """A tenth of a core makes a 10 s budget 100 s of wall time; a hundredth is capped at max_stretch × 10 s."""
    assert _wall_until_expired(0.1) == pytest.approx(100.0)
    assert _wall_until_expired(0.01, max_stretch=16.0) == pytest.approx(160.0)


def test_cpu_share_is_cores_over_load_above_the_core_count():
    """Load ≤ cores is a whole core; load 8 on 2 cores is a quarter; a machine without cores is an error."""
    assert cpu_share(1.5, 2) == 1.0 and cpu_share(8.0, 2) == 0.25
    with pytest.raises(AppError, match="at least one core"):
        cpu_share(1.0, 0)


def test_share_changing_mid_wait_is_spent_as_it_comes():
    """5 s at a whole core then a quarter: the rest of a 10 s budget (5 s) takes 20 s more of wall time."""
    clock, share = FakeClock(), [1.0]
    d = LoadScaledDeadline(10.0, clock=clock, share=lambda: share[0])
    for _ in range(20):
        clock.t += 0.25
        assert not d.expired()
    share[0] = 0.25
    while not d.expired():
        clock.t += 0.25
    assert d.wall_s == pytest.approx(25.0)
