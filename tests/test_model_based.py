"""The model-based baselines: Pinocchio's regressor and inverse dynamics (robots.RigidBodyDynamics),
computed torque and Slotine–Li through the engine, and their config sections."""

import numpy as np
import pinocchio as pin
import pytest

from app.analysis.metrics import rms
from app.config import load_scenario
from app.errors import AppError
from app.sim.batch_run import run_batch
from controllers import ComputedTorqueGains, ControllerConfig, SlotineLiGains
from robots import RigidBodyDynamics, RobotError, load_robot

PAPER_V0 = "initial.v=[0.6666666666666666, 0.6666666666666666, 0]"  # q̇d(0) of the paper's sinusoid


def _random_states(robot, batch, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1.5, 1.5, (batch, robot.nv)) for _ in range(4)]


def _pinocchio_terms(robot, q, v, w, a):
    """M a + C(q, v) w + g + D w from crba, computeCoriolisMatrix and computeGeneralizedGravity."""
    m, d = robot.model, robot.model.createData()
    qp, vp, wp, ap = (robot.to_pin(x) for x in (q, v, w, a))
    M = pin.crba(m, d, qp)
    M = np.triu(M) + np.triu(M, 1).T
    C = pin.computeCoriolisMatrix(m, d, qp, vp)
    g = pin.computeGeneralizedGravity(m, d, qp)
    return robot.to_public(M @ ap + C @ wp + g) + robot.friction * w


@pytest.mark.parametrize("name, variant", [("paper-arm", None),
                                           ("paper-arm", {"armature": [0.01, 0.02, 0.03], "friction": [0.1, 0.2, 0.3]}),
                                           ("panda", None)])
def test_regressor_times_the_true_parameters_is_rnea(name, variant):
    """At random states Y(q, v, a) θ = pin.rnea(q, v, a) + D v (armature and friction included),
    and the passivity regressor Y(q, v, v_r, a_r) θ = M a_r + C(q, v) v_r + g + D v_r with C
    Pinocchio's Coriolis matrix."""
    robot = load_robot(name, variant)
    dyn = RigidBodyDynamics(robot)
    assert dyn.n_parameters == 10 * (robot.model.njoints - 1) + 2 * robot.nv == len(dyn.parameter_names())
    q, v, w, a = _random_states(robot, 5, seed=1)
    m, d = robot.model, robot.model.createData()
    rnea = np.array([robot.to_public(pin.rnea(m, d, *(robot.to_pin(x[k]) for x in (q, v, a)))) for k in range(5)])
    rnea += robot.friction * v
    scale = np.abs(rnea).max()
    np.testing.assert_allclose(dyn.inverse_dynamics(q, v, a), rnea, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(np.einsum("bij,j->bi", dyn.regressor(q, v, a), dyn.parameters), rnea,
                               rtol=0, atol=1e-12 * scale)
    mixed = np.einsum("bij,j->bi", dyn.passivity_regressor(q, v, w, a), dyn.parameters)
    oracle = np.array([_pinocchio_terms(robot, q[k], v[k], w[k], a[k]) for k in range(5)])
    np.testing.assert_allclose(mixed, oracle, rtol=0, atol=1e-12 * np.abs(oracle).max())


def test_payload_scale_changes_only_the_payload_and_only_in_the_model():
    """A 1.2 payload scale adds 0.2 × 1.25 kg at the tip of link 2 in the model's parameters; the
    robot (the plant's model) keeps its own; a robot without a payload refuses a scale ≠ 1."""
    robot = load_robot("paper-arm")
    exact, wrong = RigidBodyDynamics(robot), RigidBodyDynamics(robot, payload_scale=1.2)
    diff = wrong.parameters - exact.parameters
    elbow = robot.model.getJointId("elbow") - 1
    np.testing.assert_allclose(diff[10 * elbow], 0.25, rtol=1e-12)  # the mass
    np.testing.assert_allclose(diff[10 * elbow + 3], 0.25 * 0.2, rtol=1e-12)  # m c_z, the tip at L2
    assert np.count_nonzero(np.abs(diff) > 1e-15) == 4  # m, m c_z, I_xx, I_yy of that body
    assert robot.model.inertias[elbow + 1].mass == pytest.approx(2.25)
    with pytest.raises(RobotError, match="panda.*has no payload to scale"):
        RigidBodyDynamics(load_robot("panda"), payload_scale=1.2)


def _rms_after(result, t0, t1):
    mask = (result.t >= t0) & (result.t < t1)
    return rms(result.q[mask] - result.qd[mask])


def test_computed_torque_with_the_exact_model_tracks_within_1e_3_and_a_payload_error_costs():
    """From q(0) = qd(0), q̇(0) = q̇d(0) computed torque with the exact model keeps the sinusoid's
    RMS error below 1e-3 rad (plant sub-step 0.125 ms); the error halves with the sub-step (the
    integrator's O(h), not the law's); a 20 % heavier model payload is more than 10× worse."""
    base = ["controller.type=computed-torque", PAPER_V0, "duration=10"]
    runs = run_batch([load_scenario("sinusoid", base + ["sim.substeps=8"]),
                      load_scenario("sinusoid", base + ["sim.substeps=4"]),
                      load_scenario("sinusoid", base + ["sim.substeps=8", "controller.computed_torque.payload_scale=1.2"])])
    fine, coarse, wrong = (np.max(rms(r.q - r.qd)) for r in runs)
    assert all(r.status == "ok" for r in runs)
    assert fine < 1e-3
    assert 1.7 < coarse / fine < 2.3
    assert wrong > 10 * fine


def test_slotine_li_learns_and_its_estimates_stay_finite():
    """On the 30 s sinusoid from â(0) = 0 Slotine–Li's RMS error over the last 5 s is at most 0.6
    of the first 5 s's, at most 1/20 of the same law without adaptation (Γ_a = 0: a PD on s), and
    â stays finite; a known model (â(0) = θ) starts far better than nothing known."""
    runs = run_batch([load_scenario("sinusoid", ["controller.type=slotine-li", "duration=30"]),
                      load_scenario("sinusoid", ["controller.type=slotine-li", "duration=30",
                                                 "controller.slotine_li.gamma_a=0"]),
                      load_scenario("sinusoid", ["controller.type=slotine-li", "duration=5",
                                                 "controller.slotine_li.initial_fraction=1"])])
    learning, fixed, known = runs
    assert learning.status == fixed.status == "ok"
    first, last = np.linalg.norm(_rms_after(learning, 0, 5)), np.linalg.norm(_rms_after(learning, 25, 30))
    assert last < 0.6 * first
    assert last < 0.05 * np.linalg.norm(_rms_after(fixed, 25, 30))
    assert np.linalg.norm(_rms_after(known, 0, 5)) < 0.5 * first
    assert np.isfinite(learning.q).all() and np.isfinite(learning.u_total).all()


def test_slotine_li_estimate_stays_finite_in_the_engine():
    """The engine's Slotine–Li estimate after a run is finite and has moved from 0 (it adapted)."""
    from app.sim.batch_run import tracking_source
    from app.sim.build import load_scenario_robot
    from app.sim.engine import BatchSimulation
    sc = load_scenario("sinusoid", ["controller.type=slotine-li", "duration=2"])
    robot = load_scenario_robot(sc)
    engine = BatchSimulation([sc], robot, tracking_source(robot))
    for _ in range(2000):
        engine.step(estimates=False)
    theta = engine.controller.theta_hat
    assert np.isfinite(theta).all() and np.abs(theta).max() > 0.0


@pytest.mark.parametrize("override, message", [
    ("controller.slotine_li.gamma_a=-1", "controller.slotine_li.gamma_a"),
    ("controller.slotine_li.k_d=0", "controller.slotine_li.k_d"),
    ("controller.slotine_li.initial_fraction=abc", "controller.slotine_li.initial_fraction"),
    ("controller.slotine_li.gain=3", "controller.slotine_li.gain"),
    ("controller.computed_torque.payload_scale=-0.2", "controller.computed_torque.payload_scale"),
    ("controller.computed_torque.payload_scale=.inf", "controller.computed_torque.payload_scale"),
])
def test_model_based_gains_are_validated_with_one_line_errors(override, message):
    """A bad gain in either section is one line naming the dotted key."""
    with pytest.raises(AppError) as err:
        load_scenario("sinusoid", [override])
    text = str(err.value)
    assert message in text and "\n" not in text


def test_payload_scale_on_a_robot_without_payload_is_a_one_line_error_naming_the_key():
    """computed-torque with payload_scale ≠ 1 on the panda is refused before running, naming the key."""
    sc = load_scenario("sinusoid", ["robot=panda", "initial.q=home", "controller.type=computed-torque",
                                    "controller.computed_torque.payload_scale=1.2", "duration=0.1"])
    with pytest.raises(AppError, match=r"^controller.computed_torque.payload_scale: .*no payload") as err:
        run_batch([sc])
    assert "\n" not in str(err.value)


def test_gain_sections_default_and_accept_their_values():
    """The defaults are the documented ones and a valid override comes through."""
    assert ControllerConfig().slotine_li == SlotineLiGains(gamma_a=10.0, k_d=5.0, initial_fraction=0.0)
    assert ControllerConfig().computed_torque == ComputedTorqueGains(payload_scale=1.0)
    sc = load_scenario("sinusoid", ["controller.slotine_li.gamma_a=3", "controller.computed_torque.payload_scale=0.8"])
    assert sc.controller.controller_config().slotine_li.gamma_a == 3.0
    assert sc.controller.controller_config().computed_torque.payload_scale == 0.8


def test_live_switch_to_a_model_based_type_sets_its_servo_and_keeps_running():
    """A live run switched to computed-torque closes no servo (g = 0), to slotine-li g = −K_D, back
    to l1 g = A_m; each keeps the arm bounded on the sinusoid (the dashboard's controller choice)."""
    from app.sim import make_simulation
    sim = make_simulation(load_scenario("sinusoid"))
    for kind, gain in (("computed-torque", 0.0), ("slotine-li", -5.0), ("l1", -5.0)):
        sim.set_controller_type(kind)
        assert sim.engine.kind == kind and sim.engine.servo.tolist() == [gain]
        for _ in range(1000):
            sim.step()
        assert sim.status == "ok" and np.abs(sim.last.q - sim.last.qd).max() < 0.5
    sim.set_controller_type("slotine-li")
    sim.set_controller_config(sim.config.replace(slotine_li=SlotineLiGains(k_d=8.0)))
    assert sim.engine.servo.tolist() == [-8.0]
