"""The live run headless: live changes act as a controls engineer expects (a delay raised mid-run, a step's
new target, the switching rule), and every robot runs every task."""

import numpy as np
import pytest

from app.dashboard.allowed_values import MODES
from app.dashboard.loop import SimulationLoop
from app.sim.divergence import JUMP_GRACE_S, DivergenceMonitor
from robots import robot_names
from tests.headless_loop import headless, run


@pytest.mark.parametrize("delay_ms", [150.0, 200.0])
def test_delay_raised_live_stays_bounded(delay_ms):
    """Sinusoid, delay raised from 0 mid-run: bounded for 30 s, as from Reset (history kept, change ramped)."""
    loop = headless(mode="sinusoid")
    run(loop, 5.0)
    loop.inbox.put("delay_ms", delay_ms)
    loop.apply_pending()
    run(loop, 30.0)
    assert loop.sim.delay_steps == int(delay_ms)  # ramped in at DELAY_RATE, then held
    assert loop.sim.status == "ok" and not loop.halted_reason
    assert np.max(np.abs(loop.plots.window(10.0)["q"] - loop.plots.window(10.0)["qd"])) < 0.5


def test_step_alpha_jump_is_not_a_divergence():
    """Step α from 1 to −2 mid-run (a 3 rad jump of qd) is a command, not a divergence."""
    loop = headless(mode="step")
    run(loop, 3.0)
    loop.inbox.put("alpha", -2.0)
    loop.apply_pending()
    run(loop, 10.0)
    assert loop.sim.status == "ok", loop.sim.reason
    assert np.max(np.abs(loop.plots.window(5.0)["q"] - loop.plots.window(5.0)["qd"])) < 0.05


def test_divergence_monitor_widens_for_a_jump_and_then_returns_to_the_bound():
    """A jump of 3 rad widens the 3 rad bound to 6 rad for the grace time; after it the bound is 3 again."""
    m = DivergenceMonitor(3.0)
    assert m.exceeded(0.0, 3.2)
    m.reference_jumped(1.0, 3.0)
    assert not m.exceeded(1.0, 5.9) and m.exceeded(1.0, 6.1) and m.exceeded(1.0, float("nan"))
    assert m.exceeded(1.0 + JUMP_GRACE_S, 3.2) and m.limit == 3.0


def _switches_in_slow_drag(loop: SimulationLoop) -> int:
    run(loop, 5.0)  # past the 4 s initialisation
    sim = loop.sim
    p0, n0 = sim.wrist_position().copy(), len(sim.supervisor.log)
    for k in range(1500):  # 15 s at 1 cm/s
        sim.task.set_wrist(p0 + np.array([0.0, 0.01 * k * 0.01, 0.0]))
        loop.guarded_steps(10)
    return len(sim.supervisor.log) - n0


def test_slow_drag_does_not_flicker_with_the_dashboard_default_hysteresis():
    """A 15 s drag at 1 cm/s: the dashboard's default rule switches once; the paper's rule (one click) flickers."""
    assert _switches_in_slow_drag(headless()) <= 2
    assert _switches_in_slow_drag(headless(paper_rule=True)) >= 10


def test_thresholds_are_printed_with_the_digits_that_make_them_true():
    """The status says the exact thresholds a switch crossed (0.005 N, not a rounded 0.05 N)."""
    loop = headless()
    run(loop, 5.0)
    sim = loop.sim
    sim.task.set_wrist(sim.wrist_position() + np.array([0.0, 0.05, 0.0]))
    run(loop, 1.0)
    assert "(|F| > 0.05 N or |v_ee| > 0.05 m/s)" in loop.status_text()
    sim.task.set_wrist(sim.ee_position)
    for _ in range(20):
        run(loop, 0.5)
        if sim.mode == "static":
            break
    assert "(|F| < 0.005 N and |v_ee| < 0.005 m/s)" in loop.status_text()


@pytest.mark.parametrize("robot", robot_names())
@pytest.mark.parametrize("mode", MODES)
def test_every_robot_runs_every_task_with_its_defaults_for_30_s(robot, mode):
    """Per-robot defaults (for_robot): every catalog robot runs every dashboard task for 30 simulated s."""
    loop = headless(robot=robot, mode=mode)
    run(loop, 30.0)
    assert loop.sim.status == "ok", f"{robot} {mode}: {loop.sim.reason}"


def test_reset_while_paused_stays_paused_and_after_a_halt_runs():
    """Reset (r) while paused restarts at t = 0 and stays paused; Reset after a halt starts the new run."""
    loop = headless(mode="sinusoid")
    run(loop, 0.5)
    loop.inbox.command("pause")
    loop.inbox.command("reset")
    loop.apply_pending()
    assert loop.sim.t == 0.0 and loop.paused
    loop.halt("diverged at t = 1.000 s: test")
    loop.inbox.command("reset")
    loop.apply_pending()
    assert loop.sim.t == 0.0 and not loop.paused and not loop.halted_reason


def test_the_status_says_a_halt_in_one_short_row_and_names_a_catch_up():
    """A divergence past the 3 rad bound reads "|q − qd|∞ > 3 rad" in the status row and the notice (never
    "3 rad exceeds the bound 3 rad"); a measured factor above the target says it is catching up."""
    from app.dashboard.status import short_reason

    assert short_reason("diverged at t = 2.000 s: |q − qd|∞ = 3 rad exceeds the bound 3 rad") == \
        "diverged at t = 2.000 s: |q − qd|∞ > 3 rad"
    assert short_reason("the state is not finite") == "the state is not finite"
    loop = headless(mode="sinusoid", delay_ms=400.0)
    notes = []
    loop.view.notify = lambda title, body, error=False, client_id=None: notes.append(body)
    run(loop, 1.0)
    loop.real_time_factor = 1.87
    assert loop.status_lines()[0].endswith("measured ×1.87 (catching up)")
    loop.inbox.put("speed", 8.0)
    loop.apply_pending()
    for _ in range(200):
        if loop.halted_reason:
            break
        loop.guarded_steps(500)
    row = loop.status_lines()[2]
    assert row.startswith("⚠ HALTED: diverged at t = ") and "rad exceeds" not in row and len(row) < 60, row
    assert notes and "|q − qd|∞ > 3 rad" in notes[-1] and "exceeds" not in notes[-1]  # the red notice too


@pytest.mark.parametrize("mode", MODES)
def test_a_push_moves_the_arm_in_every_task_and_the_controller_recovers(mode):
    """A push (the stated pulse at the end effector) moves the arm away from an identical unpushed run by
    more than 0.05 rad, is drawn while it lasts, and 3 s later the runs agree within a tenth of that peak."""
    from app.dashboard.push import PUSH_S

    pushed, alone = headless(mode=mode), headless(mode=mode)
    run(pushed, 5.0)
    run(alone, 5.0)
    pushed.inbox.command("push")
    pushed.apply_pending()
    assert pushed.snapshot().push is not None and np.linalg.norm(pushed.snapshot().push) > 0
    gaps = []
    for _ in range(60):
        run(pushed, 0.05)
        run(alone, 0.05)
        gaps.append(float(np.max(np.abs(pushed.sim.plant.q - alone.sim.plant.q))))
    assert pushed.snapshot().push is None  # the pulse ended after PUSH_S
    assert max(gaps) > 0.05 and gaps[-1] < 0.1 * max(gaps), (max(gaps), gaps[-1])
    assert int(np.argmax(gaps)) * 0.05 < PUSH_S + 0.5
    assert pushed.sim.status == "ok"


def test_a_push_that_ends_between_two_frames_is_drawn_in_the_next_one():
    """A loaded loop can step past a whole pulse between two frames of the view: the next frame drawn still
    shows the push (with its force), the one after does not; a history frame shows it only while it lasts."""
    from app.dashboard.push import PUSH_S

    loop = headless(mode="step")
    run(loop, 1.0)
    loop.publish(force=True)  # a frame drawn at this period
    loop.inbox.command("push")
    loop.apply_pending()
    run(loop, PUSH_S + 0.1)  # the whole pulse, no frame drawn
    assert loop.snapshot().push is None  # what is now: no pulse
    loop.publish(force=True)
    assert loop.good.push is not None and np.linalg.norm(loop.good.push) > 0
    run(loop, 0.05)
    loop.publish(force=True)
    assert loop.good.push is None


def test_running_rms_since_reset_reads_the_ghost_against_the_main_run():
    """Sinusoid, an l1 ghost at Γ = 1e3 beside the main l1 at 1e5: the running RMS of q − qd per joint is the
    RMS of every period since Reset (checked against the records stepped alike), the ghost's is larger, and
    Reset starts both again."""
    from app.dashboard.running_rms import rms_text

    loop = headless(mode="sinusoid")
    loop.inbox.put("ghost.on", True)
    loop.inbox.put("ghost.controller", loop.ghost.settings.controller.with_(controller_type="l1", log10_gamma=3.0))
    loop.inbox.command("reset")
    loop.apply_pending()
    twin = loop.sim.fork()
    errors = []
    for _ in range(10000):
        twin.step()
        errors.append(twin.last.q - twin.last.qd)
    run(loop, 10.0)
    np.testing.assert_allclose(loop.rms.value, np.sqrt(np.mean(np.square(errors), axis=0)), rtol=1e-12)
    assert np.max(loop.ghost.rms.value) > 1.5 * np.max(loop.rms.value)
    assert rms_text(loop.rms, loop.ghost.rms).count("·") == 1
    loop.inbox.command("reset")
    loop.apply_pending()
    assert loop.rms.value is None and loop.ghost.rms.value is None
