"""Section 5: kinematics for every arm, the eq. 35 generator, the supervisor and the paper's switching run."""

import numpy as np
import pinocchio as pin
import pytest

from app.sim.wrist import eq37
from app.config import load_scenario
from app.sim import make_simulation
from app.analysis.summary import summarize
from controllers import FOLLOW, STATIC, ReferenceGenerator, Supervisor
from robots import Kinematics


def _random_q(robot, rng):
    lo, hi = robot.limits()
    lo = np.where(np.isfinite(lo), np.maximum(lo, -3), -3)
    hi = np.where(np.isfinite(hi), np.minimum(hi, 3), 3)
    return rng.uniform(lo, hi)


def test_fk_jacobian_match_finite_differences(catalog_robot):
    """dFK/dq by central differences equals the frame Jacobian's linear rows, for every catalog arm."""
    kin = Kinematics(catalog_robot)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = _random_q(catalog_robot, rng)
        J = kin.ee_jacobian(q)
        eps = 1e-6
        J_fd = np.column_stack([(kin.ee_position(q + eps * e) - kin.ee_position(q - eps * e)) / (2 * eps)
                                for e in np.eye(catalog_robot.nv)])
        np.testing.assert_allclose(J, J_fd, atol=1e-7)


def test_jt_f_equals_pinocchio_external_force_torque(catalog_robot):
    """Jᵀ F equals g(q) − RNEA(q, 0, 0, f_ext) for the same force applied at the end-effector frame."""
    kin = Kinematics(catalog_robot)
    m = catalog_robot.model
    d = m.createData()
    rng = np.random.default_rng(4)
    q = _random_q(catalog_robot, rng)
    F = rng.normal(size=3)
    q_pin = catalog_robot.to_pin(q)
    pin.framesForwardKinematics(m, d, q_pin)
    fid = catalog_robot.ee_frame_id
    frame = m.frames[fid]
    R = d.oMf[fid].rotation
    fext = [pin.Force.Zero() for _ in range(m.njoints)]
    fext[frame.parentJoint] = frame.placement.act(pin.Force(R.T @ F, np.zeros(3)))
    z = np.zeros(m.nv)
    tau_pin = pin.rnea(m, d, q_pin, z, z) - pin.rnea(m, d, q_pin, z, z, fext)
    np.testing.assert_allclose(kin.joint_torque_from_force(q, F), catalog_robot.to_public(tau_pin), atol=1e-10)


def _run_generator(robot_name, target, q0, seconds=4.0):
    from tests.conftest import cached_robot

    robot = cached_robot(robot_name)
    kin = Kinematics(robot)
    gen = ReferenceGenerator(kin, robot.nv, 0.001, q_home=robot.home)
    gen.reset(q0)
    for _ in range(int(seconds / 0.001)):
        qd, _, _ = gen.update(np.asarray(target, float), np.zeros(3))
    return kin, gen


def test_generator_converges_to_reachable_target():
    """For a fixed reachable target FK(qd) converges to it (h decays at Ψ = 5 /s)."""
    target = np.array([0.15, 0.1, 0.25])
    kin, gen = _run_generator("paper-arm", target, [0.4, 2.0, 0.8])
    np.testing.assert_allclose(kin.ee_position(gen.qd), target, atol=1e-4)


def test_generator_stays_finite_out_of_reach():
    """An unreachable target (2 m away) leaves qd finite, the arm stretched toward it."""
    target = np.array([2.0, 0.0, 0.5])
    kin, gen = _run_generator("paper-arm", target, [0.4, 2.0, 0.8])
    assert np.all(np.isfinite(gen.qd))
    p = kin.ee_position(gen.qd)
    assert np.linalg.norm(p) == pytest.approx(0.45, abs=0.01)  # full reach L1 + L2
    assert np.dot(p, target) > 0.9 * np.linalg.norm(p) * np.linalg.norm(target)


def test_generator_finite_at_singular_pose():
    """Starting upright (J loses rank: the yaw column is zero) qd stays finite and moves toward the target."""
    target = np.array([0.1, 0.1, 0.35])
    kin, gen = _run_generator("paper-arm", target, [0.0, 0.0, 0.0])
    assert np.all(np.isfinite(gen.qd))
    assert np.linalg.norm(kin.ee_position(gen.qd) - target) < 0.01


def test_supervisor_rule_and_log():
    """Follow when |F| > F_cr or speed > V_cr; static when both below; every switch is logged with a reason."""
    s = Supervisor(0.05, 0.05)
    assert not s.update(0.0, 0.01, 0.01) and s.mode == STATIC
    assert s.update(0.1, 0.06, 0.0) and s.mode == FOLLOW
    assert not s.update(0.2, 0.01, 0.06)  # speed alone keeps following
    assert s.update(0.3, 0.01, 0.01) and s.mode == STATIC
    assert [(w.t, w.from_mode, w.to_mode) for w in s.log] == [(0.1, STATIC, FOLLOW), (0.3, FOLLOW, STATIC)]
    assert "F_cr" in s.log[0].reason


def test_supervisor_hysteresis_and_dwell():
    """With 20 % hysteresis a force just under F_cr keeps following; a dwell time delays the next switch."""
    s = Supervisor(0.05, 0.05, hysteresis=0.2)
    s.update(0.0, 0.06, 0.0)
    assert not s.update(0.1, 0.045, 0.0) and s.mode == FOLLOW
    assert s.update(0.2, 0.039, 0.0) and s.mode == STATIC
    d = Supervisor(0.05, 0.05, min_dwell=0.5, t0=-1.0)
    d.update(0.0, 0.06, 0.0)
    assert not d.update(0.1, 0.0, 0.0) and d.mode == FOLLOW
    assert d.update(0.6, 0.0, 0.0) and d.mode == STATIC


@pytest.fixture(scope="module")
def paper_switching():
    res = make_simulation(load_scenario("switching")).run()
    return res, summarize(res)


def test_paper_run_switches_as_the_paper_describes(paper_switching):
    """Static → follow within 1 s after the wrist starts (6.5 s); follow → static within 2 s after it stops (22 s)."""
    res, s = paper_switching
    sw = s["switches"]
    assert all(x["t"] >= 5.0 for x in sw)
    first = sw[0]
    assert first["from"] == "static" and first["to"] == "follow" and 6.5 <= first["t"] <= 7.5
    last = sw[-1]
    assert last["to"] == "static" and 22.0 <= last["t"] <= 24.0
    assert s["final_mode"] == "static"


def test_paper_run_follows_the_wrist(paper_switching):
    """Over 6.5–22 s the end effector stays within a few centimetres of the moving wrist."""
    res, s = paper_switching
    assert s["ee_error_max"] < 0.04
    assert s["ee_error_rms"] < 0.02
    # the wrist really moved: its path spans more than 0.1 m
    pw = res.command.arrays["p_wrist"]
    assert np.ptp(pw, axis=0).max() > 0.1
    np.testing.assert_allclose(pw[-1], eq37(22.0), atol=1e-12)


def test_qd_jumps_to_q_at_switch_to_static(paper_switching):
    """At a switch to static positioning qd equals the measured q, and r̃ does not jump."""
    res, s = paper_switching
    t_static = s["switches"][-1]["t"]
    k = int(np.searchsorted(res.t, t_static - 1e-9))
    np.testing.assert_allclose(res.qd[k], res.q[k], atol=1e-12)
    assert np.max(np.abs(res.r_tilde[k:k + 5])) < 0.01


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_catalog_arm_follows_scripted_wrist(robot):
    """Through the live API a wrist moving 10 cm in 2 s is followed by the arm to within a few cm."""
    sim = make_simulation(load_scenario("drag", [f"robot={robot}", "duration=10"]))
    for _ in range(5000):  # 4 s holding home, then 1 s in static positioning with the wrist on
        sim.step()
    assert sim.mode == STATIC
    p0 = sim.wrist_position()
    direction = np.array([0.0, 1.0, 0.0])
    errors = []
    for k in range(4000):
        t = k * 0.001
        offset = 0.1 * min(t / 2.0, 1.0)
        sim.task.set_wrist(p0 + offset * direction)
        sim.step()
        errors.append(np.linalg.norm(sim.ee_position - sim.wrist_position()))
        assert sim.status == "ok"
    assert FOLLOW in [w.to_mode for w in sim.supervisor.log]
    assert np.linalg.norm(sim.ee_position - (p0 + 0.1 * direction)) < 0.03
    assert max(errors) < 0.05
    assert np.linalg.norm(sim.task.wrist_estimate - sim.wrist_position()) < 0.01
    assert np.linalg.norm(sim.force) == pytest.approx(5.0 * errors[-1], rel=0.05)


def test_detached_wrist_exerts_no_force():
    """With the wrist detached the force is zero and the arm holds still in static positioning."""
    sim = make_simulation(load_scenario("drag", ["duration=2"]))
    sim.task.set_attached(False)
    sim.task.set_wrist(sim.ee_position + np.array([0.1, 0.0, 0.0]))
    for _ in range(4500):
        sim.step()
    assert np.all(sim.force == 0.0) and sim.mode == STATIC


def test_damped_pseudoinverse_minimises_the_damped_residual():
    """x = J⁺ b satisfies the normal equations Jᵀ (J x − b) + λ² x = 0, also for a rank-deficient J."""
    from controllers import damped_pseudoinverse

    rng = np.random.default_rng(6)
    for J in (rng.normal(size=(3, 7)), np.outer([1.0, 2.0, 0.5], rng.normal(size=3))):
        b = rng.normal(size=3)
        x = damped_pseudoinverse(J, 0.05) @ b
        np.testing.assert_allclose(J.T @ (J @ x - b) + 0.05**2 * x, 0.0, atol=1e-10)


def test_generator_reports_no_acceleration_impulse_across_a_reset():
    """q̈d is 0 at the first sample after a reset (q̇d starts there with a step from rest) and the
    backward difference of q̇d at every later sample; so a start of following feeds the model-based
    laws no impulse (it was ~2500 rad/s² on the paper's switching run)."""
    from robots import load_robot
    robot = load_robot("paper-arm")
    gen = ReferenceGenerator(Kinematics(robot), robot.nv, 0.001, q_home=robot.home)
    target = Kinematics(robot).ee_position(robot.home) + np.array([0.05, 0.0, -0.05])
    for _ in range(2):  # a fresh generator, then one reset mid-way
        _, qd_dot0, qd_ddot0 = gen.update(target, np.zeros(3))
        assert np.abs(qd_dot0).max() > 0.1 and np.all(qd_ddot0 == 0.0)
        previous = qd_dot0
        for _ in range(5):
            _, qd_dot, qd_ddot = gen.update(target, np.zeros(3))
            np.testing.assert_allclose(qd_ddot, (qd_dot - previous) / 0.001, rtol=1e-12, atol=1e-12)
            previous = qd_dot
        gen.reset(gen.qd)
