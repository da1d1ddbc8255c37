"""The Ctrl-drag perturbation (app.dashboard.perturb): its torque against finite differences, its cap,
and a drag through the loop that moves the arm, replays in the history and lets go."""

import numpy as np
import pytest

from app.dashboard.inbox import Inbox
from app.dashboard.loop import SimulationLoop
from app.dashboard.perturb import LinkDrag, drag_torque, grab, point_and_force
from app.dashboard.settings import Settings
from app.errors import AppError
from robots import robot_names
from tests.conftest import cached_robot


@pytest.mark.parametrize("robot", robot_names())
def test_drag_torque_is_the_work_gradient_of_the_spring_force(robot):
    """τ = J_pointᵀ F equals d(F · p_grab)/dq at fixed F by central differences, every link, public order."""
    r = cached_robot(robot)
    data = r.model.createData()
    rng = np.random.default_rng(7)
    q = r.home + 0.3 * rng.standard_normal(r.nv)
    for joint in range(1, r.model.njoints):
        drag = LinkDrag(joint, rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.5, 0.5, 3), 50.0, 1e9)
        _, f = point_and_force(r, data, r.to_pin(q), drag)
        fd = np.zeros(r.nv)
        for i in range(r.nv):
            e = np.zeros(r.nv)
            e[i] = 1e-6
            hi, _ = point_and_force(r, data, r.to_pin(q + e), drag)
            lo, _ = point_and_force(r, data, r.to_pin(q - e), drag)
            fd[i] = f @ (hi - lo) / 2e-6
        np.testing.assert_allclose(drag_torque(r, data, r.to_pin(q), drag), fd, atol=1e-6)


def test_the_pull_is_capped_and_a_grab_starts_at_no_force():
    """A grab where the target is the grabbed point pulls with 0 N; far away, with exactly the cap."""
    r = cached_robot("paper-arm")
    data = r.model.createData()
    q_pin = r.to_pin(r.home)
    import pinocchio as pin

    pin.forwardKinematics(r.model, data, q_pin)
    point = data.oMi[2].act(np.array([0.05, 0.0, 0.0]))
    drag = grab(r, data, q_pin, 2, point, point, 15.0, 0.3)
    assert np.linalg.norm(point_and_force(r, data, q_pin, drag)[1]) == pytest.approx(0.0, abs=1e-12)
    far = LinkDrag(2, drag.point_local, point + [10.0, 0.0, 0.0], drag.stiffness, drag.cap)
    assert np.linalg.norm(point_and_force(r, data, q_pin, far)[1]) == pytest.approx(drag.cap)
    with pytest.raises(AppError, match="expected a joint of paper-arm"):
        grab(r, data, q_pin, 0, point, point, 15.0, 0.3)
    with pytest.raises(AppError, match="expected target as 3 finite numbers"):
        LinkDrag(2, drag.point_local, [np.nan, 0, 0], 1.0, 1.0)


def test_a_drag_through_the_loop_moves_the_arm_replays_in_the_history_and_lets_go():
    """A Ctrl-drag held 0.5 s in the step task's hold moves the arm toward the mouse; rebuilding a period
    during the drag from the history is bit for bit the live state; released, the pull stops."""
    loop = SimulationLoop(Settings(mode="step"), Inbox())
    for _ in range(200):
        loop.guarded_steps(10)
        loop.sample_plots()
    r = loop.sim.robot
    data = r.model.createData()
    import pinocchio as pin

    pin.forwardKinematics(r.model, data, loop.sim.plant.q_pin)
    joint = r.model.njoints - 1
    point = data.oMi[joint].translation.copy()
    target = point + np.array([0.0, 0.0, 0.05])
    loop.inbox.put("pull", (1, joint, tuple(point), tuple(target)))
    loop.apply_pending()
    assert loop.sim.engine.source.drag is not None
    for _ in range(50):
        loop.guarded_steps(10)
        loop.sample_plots()
    grabbed = loop.sim.engine.source.pulled()[0]
    assert grabbed[2] - point[2] > 0.005  # lifted toward the mouse
    frame = loop.rewind.history.frames[-1]
    rebuilt, _ = loop.rewind.history.state_at(frame.k)
    assert np.array_equal(rebuilt.plant.q_pin, frame.snap.q_pin)
    loop.inbox.put("pull", (1, None, tuple(point), tuple(target)))
    loop.apply_pending()
    assert loop.sim.engine.source.drag is None and loop.snapshot().pull is None
