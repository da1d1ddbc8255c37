"""The live run's history headless: a rewound instant is rebuilt bit for bit, a branch resumes from it
while the original goes on as the ghost, and the history stays within its memory bound."""

import numpy as np
import pytest

from app.dashboard.history import HISTORY_S, SNAPSHOT_S
from tests.headless_loop import headless, run
from tests.test_dashboard_ghost import _state


def _same(a, b) -> list[str]:
    """The state arrays that differ between two runs (empty: bit for bit the same)."""
    sa, sb = _state(a), _state(b)
    assert sa.keys() == sb.keys()
    return [k for k in sa if not np.array_equal(sa[k], sb[k], equal_nan=sa[k].dtype.kind == "f")]


def _script(loop, until_s: float) -> None:
    """Drag task: wrist moves, a Γ change and a delay raised mid-run (ramped), then run to ``until_s``."""
    run(loop, 4.5)
    for i in range(5):
        loop.inbox.put("wrist", loop.sim.ee_position + np.array([0.0, 0.01 * i, 0.02]))
        loop.apply_pending()
        run(loop, 0.2)
    loop.inbox.put("controller", loop.settings.controller.with_(log10_gamma=4.5))
    loop.inbox.put("delay_ms", 20.0)
    loop.apply_pending()
    run(loop, until_s - loop.sim.t)


def test_a_rewound_instant_is_the_live_state_bit_for_bit():
    """state_at(k) of a frame 1.4 s back (after wrist moves, a Γ change and a ramped delay) is bit for bit the
    state of an identical run stopped at that period (plant, controller, delay line, noise, task, supervisor)."""
    a, b = headless(noise=0.05), headless(noise=0.05)
    _script(a, 9.0)
    frame = a.rewind.history.frame_at(a.sim.t - 1.4)
    _script(b, 7.0)
    while b.sim.k < frame.k:
        b.sim.step()
    rebuilt, settings = a.rewind.history.state_at(frame.k)
    assert rebuilt.k == frame.k and settings.controller.log10_gamma == 4.5 and settings.delay_ms == 20.0
    assert _same(rebuilt, b.sim) == []
    np.testing.assert_array_equal(rebuilt.plant.q_pin, frame.snap.q_pin)


@pytest.mark.parametrize("mode", ["sinusoid", "drag"])
def test_a_branch_resumes_from_the_instant_and_the_original_goes_on_as_the_ghost(mode):
    """Rewound 3 s and branched with Γ = 1e3: the run resumes at that period, the plot ring before it is
    untouched bit for bit and nothing after it is kept; the original, now the ghost, replays its own inputs
    (a push; drag: the wrist moved after the branch point) and reaches the present bit for bit as the original did,
    while the branch differs."""
    loop = headless(mode=mode, noise=0.05)
    run(loop, 5.0)
    for i in range(4):  # inputs in what will be the original's future, a push among them
        loop.inbox.put("wrist", loop.sim.ee_position + np.array([0.0, 0.02 * i, 0.01]))
        if i == 2:
            loop.inbox.command("push")
        loop.apply_pending()
        run(loop, 0.5)
    present = loop.sim.fork()
    loop.inbox.command("pause")
    loop.inbox.command("scrub:-3")
    loop.apply_pending()
    frame = loop.rewind.frame
    assert loop.paused and frame is not None and frame.snap.t == pytest.approx(present.t - 3.0, abs=0.03)
    before = loop.plots._ordered().copy()
    loop.inbox.command("branch")
    loop.apply_pending()
    assert loop.sim.k == frame.k and loop.paused and loop.ghost.running and loop.ghost.sim.k == frame.k
    kept = loop.plots._ordered()
    assert np.array_equal(kept, before[before[:, 0] <= frame.snap.t], equal_nan=True)
    loop.inbox.put("controller", loop.settings.controller.with_(log10_gamma=3.0))
    loop.inbox.command("resume")
    loop.apply_pending()
    while loop.sim.k < present.k:
        loop.guarded_steps(min(10, present.k - loop.sim.k))
        loop.sample_plots()
    assert loop.ghost.sim.k == present.k
    assert _same(loop.ghost.sim, present) == []  # the original's future, replayed bit for bit
    assert not np.array_equal(loop.sim.plant.q_pin, present.plant.q_pin)  # the branch went elsewhere
    assert np.array_equal(loop.plots._ordered()[:len(kept)], kept, equal_nan=True)


def test_back_and_forward_step_one_frame_and_play_returns_to_the_present():
    """← steps back one 20 ms frame (pausing), → forward; → past the newest frame is the present again."""
    loop = headless(mode="sinusoid")
    run(loop, 2.0)
    newest = loop.rewind.history.frames[-1]
    loop.inbox.command("back")
    loop.inbox.command("back")
    loop.apply_pending()
    assert loop.paused and loop.rewind.frame is loop.rewind.history.frames[-3]
    loop.inbox.command("step")  # → while rewound: forward one frame, not a period
    loop.apply_pending()
    assert loop.rewind.frame is loop.rewind.history.frames[-2] and loop.sim.k == newest.k
    loop.inbox.command("forward")
    loop.inbox.command("forward")
    loop.apply_pending()
    assert loop.rewind.frame is None


@pytest.mark.parametrize("robot", ["paper-arm", "panda"])
def test_the_history_keeps_30_s_within_its_memory_bound(robot):
    """After 31.5 s: 30 s can be rewound, at most 30 / 1 + 2 snapshots are kept, and the history holds under 5 MB."""
    loop = headless(mode="sinusoid", robot=robot)
    run(loop, 31.5)
    history = loop.rewind.history
    print(f"{robot}: history {history.memory_bytes() / 1e6:.2f} MB, {len(history._forks)} snapshots")
    assert history.span_s == pytest.approx(HISTORY_S, abs=0.05)
    assert len(history._forks) <= HISTORY_S / SNAPSHOT_S + 2
    assert history.memory_bytes() < 5e6


@pytest.mark.parametrize("kind, gains", [("l1", {"log10_gamma": 3.0}), ("l1-pc", {"omega_c": 20.0}),
                                         ("mrac", {"log10_gamma": 4.0}), ("slotine-li", {"k_d": 8.0})])
def test_a_fork_retuned_alike_goes_on_bit_for_bit_as_the_original(kind, gains):
    """A snapshot (Simulation.fork) and the live run, both retuned alike and stepped 0.5 s, stay bit for bit
    equal (a fork whose controller kept copies of views of its own arrays drifted after a retune)."""
    from app.dashboard.live_changes import apply_controller

    loop = headless(mode="sinusoid", noise=0.05, controller_type=kind, log10_gamma=4.0)
    run(loop, 2.0)
    fork = loop.sim.fork()
    new = loop.settings.controller.with_(**gains)
    for sim in (loop.sim, fork):
        apply_controller(sim, new, loop.settings.controller, "paper-arm")
        for _ in range(500):
            sim.step()
    assert loop.sim.status == "ok" and _same(loop.sim, fork) == []


def test_each_frame_is_the_state_one_period_after_the_plot_sample_taken_with_it():
    """The plot sample is the record of period k − 1 (stamped (k − 1) dt), the frame the state after it:
    a rewound chart ends exactly one control period before the frame's time (history.Frame)."""
    loop = headless(mode="sinusoid")
    run(loop, 1.0)
    t = loop.plots.window(1.0, None)["t"]
    frames = list(loop.rewind.history.frames)
    assert len(frames) == len(t) > 10
    dt = loop.sim.dt
    for frame, sample_t in zip(frames, t):
        assert frame.snap.t == pytest.approx(frame.k * dt) and float(sample_t) == pytest.approx(frame.snap.t - dt, abs=1e-6)


def test_a_setting_changed_while_rewound_carries_into_the_branch():
    """Sinusoid, rewound 2 s, the delay set to 120 ms, then Branch: the branch resumes at that period with
    the 120 ms delay in force (ramping in from the branch point), the original as the ghost keeps its
    past bit for bit, and the two differ once the delay acts."""
    loop = headless(mode="sinusoid")
    run(loop, 4.0)
    loop.inbox.command("pause")
    loop.inbox.command("scrub:-2")
    loop.apply_pending()
    frame = loop.rewind.frame
    loop.inbox.put("delay_ms", 120.0)
    loop.inbox.command("branch")
    loop.apply_pending()
    assert loop.sim.k == frame.k and loop.settings.delay_ms == 120.0 and loop.delay_goal == pytest.approx(0.12)
    assert np.array_equal(loop.sim.plant.q_pin, frame.snap.q_pin)
    loop.inbox.command("resume")
    loop.apply_pending()
    run(loop, 1.0)
    assert loop.sim.delay_seconds == pytest.approx(0.12)
    assert not np.allclose(loop.sim.plant.q_pin, loop.ghost.sim.plant.q_pin, atol=1e-6)
