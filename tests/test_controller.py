"""The L1 controller's parts, without a simulator: projection, C(s), predictor and adaptation; every
controller type through the batch interface the engine calls (``BatchController``), B = 1 or more."""

import math

import numpy as np
import pytest

from controllers import (CONTROLLER_TYPES, BatchController, InvalidParameter, ControllerConfig, L1Batch, SecondOrderLowPass,
                         make_batch_controller, projection)
from controllers.l1_batch import R, SG, TH, U, UD
from controllers.l1_law import adaptation_rates, estimate, filter_rate, predictor_rate
from robots import RigidBodyDynamics, load_robot


def test_projection_is_identity_inside():
    """Proj(θ, y) = y where f(θ) ≤ 0, i.e. |θ| ≤ b / √(1 + ε)."""
    rng = np.random.default_rng(0)
    b, eps = 10.0, 0.1
    theta = rng.uniform(-b / math.sqrt(1 + eps), b / math.sqrt(1 + eps), 1000)
    y = rng.normal(size=1000)
    np.testing.assert_array_equal(projection(theta, y, b, eps), y)


def test_projection_keeps_estimates_within_bounds():
    """Integrating θ̇ = Γ Proj(θ, y) with y pushing outward never leaves |θ| ≤ b (up to the step)."""
    b, eps, dt = 2.0, 0.1, 1e-4
    theta = np.array([0.0, 1.9, -1.9])
    for _ in range(20000):
        theta = theta + dt * 100.0 * projection(theta, np.sign(theta + 1e-9) * 5.0, b, eps)
    assert np.all(np.abs(theta) <= b * (1 + 1e-3))
    # and it lets the estimate come back inward freely
    np.testing.assert_array_equal(projection(theta, -np.sign(theta), b, eps), -np.sign(theta))


def test_filter_unit_dc_gain():
    """C(s) driven by a constant settles to that constant."""
    f = SecondOrderLowPass(12.0, 0.7, 0.001, 3)
    u = np.array([1.0, -2.0, 0.5])
    for _ in range(5000):
        f.update(u)
    np.testing.assert_allclose(f.output, u, rtol=1e-9)


def test_filter_step_response_matches_closed_form():
    """The sampled unit-step response equals 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t) at every sample."""
    w, z, dt = 12.0, 0.7, 0.001
    f = SecondOrderLowPass(w, z, dt, 1)
    wd = w * math.sqrt(1 - z * z)
    for k in range(1, 2001):
        y = f.update(np.ones(1))[0]
        t = k * dt
        exact = 1 - math.exp(-z * w * t) * (math.cos(wd * t) + z / math.sqrt(1 - z * z) * math.sin(wd * t))
        assert y == pytest.approx(exact, abs=1e-12)


def _rk4(rates, x, duration, h):
    """x after ``duration`` of RK4 steps of size h on dx/dt = rates(x)."""
    for _ in range(round(duration / h)):
        k1 = rates(x); k2 = rates(x + 0.5 * h * k1); k3 = rates(x + 0.5 * h * k2); k4 = rates(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def _integrate_law(cfg, r, u, r_hat, theta, sigma, rho, dt, h):
    """(r̂, θ̂, σ̂) after dt of the predictor [12] and adaptation [13–14] of l1_law, r, u, ρ held (oracle)."""
    k_sp, p = cfg.predictor_gain, cfg.p

    def rates(x):
        rh, th, sg = x
        rt = rh - r
        d_th, d_sg = adaptation_rates(th, sg, rt, rho, gamma=cfg.gamma, p=p, theta_bound=cfg.theta_bound,
                                      sigma_bound=cfg.sigma_bound, epsilon=cfg.projection_epsilon)
        return np.array([predictor_rate(rh, rt, estimate(th, sg, rho), u, cfg.a_m, k_sp), d_th, d_sg])

    return _rk4(rates, np.array([r_hat, theta, sigma], dtype=float), dt, h)


def _l1(cfg, n, r_hat, theta, sigma, u, u_dot=0.0, rho=0.0):
    """One L1 run (B = 1) of n joints in the given state (numbers or (n,) arrays)."""
    ctrl = L1Batch([cfg], n, 0.001)
    ctrl.x[0] = np.array([np.broadcast_to(np.asarray(a, dtype=float), (n,)) for a in (r_hat, theta, sigma, u, u_dot)])
    ctrl.rho[0] = rho
    return ctrl


@pytest.mark.parametrize("rho_r", [0.1, 1.0, 12.0])
def test_predictor_and_adaptation_are_exact_over_a_sample(rho_r):
    """One controller sample equals a fine RK4 integration of eqs. 12–14 with the inputs held."""
    cfg = ControllerConfig(regressor="instantaneous")
    ctrl = _l1(cfg, 1, 0.3, 0.2, -0.4, 0.7)  # r̂, θ̂, σ̂, and C(s) at rest with output 0.7
    u, _ = ctrl.step(np.array([[rho_r]]))
    expected = _integrate_law(cfg, rho_r, 0.7, 0.3, 0.2, -0.4, abs(rho_r), 0.001, 0.001 / 20000)
    assert u[0, 0] == pytest.approx(0.7)
    np.testing.assert_allclose(ctrl.x[0, [R, TH, SG], 0], expected, rtol=1e-7, atol=1e-9)


def test_filter_sample_matches_fine_integration_of_filter_rate():
    """C(s)'s sample in the stepper equals RK4 of l1_law.filter_rate with the new η̂ held over the sample."""
    cfg = ControllerConfig(regressor="instantaneous")
    ctrl = _l1(cfg, 1, 0.3, 0.2, -0.4, 0.7, u_dot=-2.0)
    ctrl.step(np.array([[1.0]]))
    eta_new = ctrl.eta_hat()[0]

    def rates(x):
        return np.array(filter_rate(x[0], x[1], eta_new, cfg.omega_c, cfg.zeta))

    expected = _rk4(rates, np.array([[0.7], [-2.0]]), 0.001, 1e-6)
    np.testing.assert_allclose(ctrl.x[0, [U, UD], 0], expected[:, 0], rtol=1e-9, atol=1e-12)


def test_projection_bound_binding_step_matches_fine_integration():
    """Where the projection binds (θ̂ in its boundary layer, pushed outward), 5 samples match RK4 of l1_law.

    Joint 0 starts at θ̂ = 0.97 inside the boundary layer (b / √(1 + ε) = 0.9535 < |θ̂| < b = 1),
    joint 1 at the bound θ̂ = b, both pushed outward (r̃ ρ > 0). The oracle integrates eqs. 12–14
    with 1 µs RK4 steps, with r, ρ and the u the controller returned held over each sample, as the
    sampled scheme holds them. The scheme holds the projection's scale π = Proj(θ̂, y) / y at its
    start-of-sample value, where the law lets it fall with θ̂; the sample's increment of θ̂ is then
    off by at most |Δπ| · |Δθ̂| / π_end (Δ over the sample, along the oracle). The tolerance is
    twice the sum of that over the samples (its first-order error; RK4's is ~1e-12 here), and the
    unprojected law must end more than 10 tolerances away, so the test tells the bound apart.
    """
    b, eps, dt, samples = 1.0, 0.1, 0.001, 5
    cfg = ControllerConfig(theta_bound=b, projection_epsilon=eps, regressor="instantaneous")
    free = cfg.replace(theta_bound=1000.0)
    r = np.array([1.0, 1.0])  # held: ρ = 1
    ctrl = _l1(cfg, 2, r + 1.5e-4, [0.97, b], 0.0, 6.3)  # u > η̂ − a_m r: r̃ stays > 0

    def pi(theta):
        return projection(theta, np.ones_like(theta), b, eps)  # π for y θ > 0

    x = ctrl.x[0, [R, TH, SG]].copy()
    x_free = x.copy()
    tol = 0.0
    for _ in range(samples):
        theta0 = ctrl.x[0, TH].copy()
        u = ctrl.step(r[None])[0][0]
        rho = float(ctrl.rho[0])
        # the bound is active at this sample: y = r̃ ρ points outward and π < 1 on both joints
        assert np.all(ctrl.r_tilde[0] * rho * theta0 > 0.0) and np.all(pi(theta0) < 1.0)
        x_next = _integrate_law(cfg, r, u, *x, rho, dt, 1e-6)
        d_pi, d_theta = np.abs(pi(x_next[1]) - pi(x[1])), np.abs(x_next[1] - x[1])
        tol += float(np.max(d_pi * d_theta / np.maximum(pi(x_next[1]), 1e-3)))
        x = x_next
        x_free = _integrate_law(free, r, u, *x_free, rho, dt, 1e-6)
    tol = 2.0 * tol + 1e-10
    got = ctrl.x[0, [R, TH, SG]]
    assert np.all(np.abs(got[1]) <= b) and got[1, 1] == b  # at the bound it stays there
    np.testing.assert_allclose(got[1], x[1], rtol=0, atol=tol)  # θ̂
    np.testing.assert_allclose(got[2], x[2], rtol=0, atol=tol)  # σ̂: Δη̂ = ρ Δθ̂ + Δσ̂, ρ = 1
    np.testing.assert_allclose(got[0], x[0], rtol=0, atol=tol)  # r̂: moves less than η̂ (by dt)
    assert np.max(np.abs(x_free[1] - x[1])) > 10.0 * tol


def test_estimates_move_toward_a_constant_disturbance():
    """Against ṙ = a_m r + u − f with constant f, η̂ converges to f and u to f (it adapts)."""
    cfg = ControllerConfig()
    dt = 0.001
    ctrl = L1Batch([cfg], 2, dt)
    f = np.array([[3.0, -1.5]])
    r = np.zeros((1, 2))
    ctrl.reset(r)
    for _ in range(5000):
        u, _ = ctrl.step(r)
        # the design model, integrated exactly for u held
        phi = math.exp(cfg.a_m * dt)
        r = phi * r + (phi - 1) / cfg.a_m * (u - f)
    np.testing.assert_allclose(ctrl.eta_hat(), f, rtol=1e-3)
    np.testing.assert_allclose(ctrl.u_now(), f, rtol=1e-3)
    assert np.all(np.abs(ctrl.x[0, SG]) > 0.1)


def test_pd_has_no_adaptive_part():
    """The pd controller's u is zero whatever r is."""
    ctrl = make_batch_controller("pd", [ControllerConfig()] * 2, 3, 0.001)
    u, u_dot = ctrl.step(np.array([[1.0, -2.0, 3.0], [0.5, 0.0, -7.0]]))
    np.testing.assert_array_equal(u, np.zeros((2, 3)))
    np.testing.assert_array_equal(u_dot, np.zeros((2, 3)))


@pytest.mark.parametrize("field,value,message", [
    ("gamma", -1.0, "controller.gamma"), ("zeta", 0.0, "controller.zeta"), ("omega_c", float("nan"), "controller.omega_c"),
    ("a_m", 1.0, "controller.a_m"), ("regressor", "max", "controller.regressor"),
])
def test_config_rejects_bad_values(field, value, message):
    """ControllerConfig names the parameter and what was expected."""
    with pytest.raises(InvalidParameter, match=message):
        ControllerConfig(**{field: value})


def test_paper_predictor_gain():
    """K_sp = 6 √Γ + A_m ≈ 1892 for Γ = 1e5, so the error pole is near −1897 rad/s."""
    cfg = ControllerConfig()
    assert cfg.predictor_gain == pytest.approx(6 * math.sqrt(1e5) - 5)
    assert cfg.a_m - cfg.predictor_gain == pytest.approx(-1897.37, abs=0.01)
    assert cfg.p == pytest.approx(0.1)


def test_live_retuning_keeps_estimates_and_u_continuous():
    """set_config with new Γ and ωc keeps θ̂, σ̂ and the filter state: u does not jump."""
    ctrl = L1Batch([ControllerConfig()], 3, 0.001)
    r = np.array([[0.2, -0.1, 0.05]])
    for _ in range(300):
        u_before, _ = ctrl.step(r)
    theta = ctrl.x[0, TH].copy()
    ctrl.set_config(0, ctrl.configs[0].replace(gamma=1e6, omega_c=8.0))
    np.testing.assert_array_equal(ctrl.x[0, TH], theta)
    u_after, _ = ctrl.step(r)
    assert np.max(np.abs(u_after - u_before)) < 0.05 * max(1e-9, np.max(np.abs(u_before)))
    assert ctrl.configs[0].gamma == 1e6 and ctrl.configs[0].omega_c == 8.0


def _controller(kind: str, B: int = 1, n: int = 3):
    """A controller of ``kind`` for B runs of the paper arm's n = 3 joints (the model-based ones get its model)."""
    robot = load_robot("paper-arm")
    return make_batch_controller(kind, [ControllerConfig()] * B, n, 0.001,
                                 dynamics=lambda scale: RigidBodyDynamics(robot, scale))


def _inputs(seed: int, B: int = 1, n: int = 3) -> dict:
    """Keyword inputs of one step: r, the true f and a joint state, seeded."""
    from controllers import JointState
    rng = np.random.default_rng(seed)
    q, v, qd, qd_dot, qd_ddot = (0.2 * rng.normal(size=(B, n)) for _ in range(5))
    return {"r": 0.2 * rng.normal(size=(B, n)), "f_true": rng.normal(size=(B, n)),
            "joint": JointState(q, v, qd, qd_dot, qd_ddot)}


def _step(ctrl, inputs: dict):
    return ctrl.step(inputs["r"], f_true=inputs["f_true"], joint=inputs["joint"])


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_returned_arrays_are_the_callers(kind):
    """Writing to what step, u_now and eta_hat returned leaves the controller unchanged (a twin fed the
    same inputs steps to the same numbers), and later steps do not change what was returned."""
    a, b = _controller(kind), _controller(kind)
    for seed in range(3):
        out_a, out_b = _step(a, _inputs(seed)), _step(b, _inputs(seed))
    kept = [x.copy() for x in out_a]
    returned = [*out_a, a.u_now(), a.eta_hat()]
    for x in returned:
        x[...] = 123.0
    for seed in range(3, 6):
        u_a, rate_a = _step(a, _inputs(seed))
        u_b, rate_b = _step(b, _inputs(seed))
        np.testing.assert_array_equal(u_a, u_b)
        np.testing.assert_array_equal(rate_a, rate_b)
        np.testing.assert_array_equal(a.eta_hat(), b.eta_hat())
        np.testing.assert_array_equal(a.r_tilde, b.r_tilde)
    np.testing.assert_array_equal(out_b[0], kept[0])
    np.testing.assert_array_equal(out_b[1], kept[1])


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_a_deep_copy_steps_exactly_as_the_original_when_rho_grows(kind):
    """A deep copy (what Simulation.fork makes for the ghost, the history and the margin's linearization)
    steps bit for bit as the original afterwards, also when a larger ‖r‖∞ raises ρ and the closed form is
    rebuilt: no cached view of the original's arrays survives the copy."""
    import copy

    a = _controller(kind)
    for seed in range(3):
        _step(a, _inputs(seed))
    b = copy.deepcopy(a)
    for seed in range(3, 8):
        inputs = _inputs(seed)
        inputs["r"] = inputs["r"] * (1.0 + seed)  # ‖r‖∞ grows: ρ (the running max) changes each step
        out_a, out_b = _step(a, inputs), _step(b, inputs)
        np.testing.assert_array_equal(out_a[0], out_b[0])
        np.testing.assert_array_equal(out_a[1], out_b[1])
        np.testing.assert_array_equal(a.eta_hat(), b.eta_hat())


def test_make_batch_controller_builds_every_type_as_the_protocol():
    """Every type builds a BatchController of that kind with the flags it needs and a servo gain per
    run; a model-based type without a model source, and another name, are refused, naming what is allowed."""
    for kind in CONTROLLER_TYPES:
        ctrl = _controller(kind, B=2)
        assert isinstance(ctrl, BatchController)
        assert ctrl.kind == kind and ctrl.needs_true_f == (kind == "reference-system")
        assert ctrl.needs_model == (kind in ("computed-torque", "slotine-li"))
        expected = {"computed-torque": 0.0, "slotine-li": -5.0}.get(kind, ControllerConfig().a_m)
        assert ctrl.servo_gains().tolist() == [expected, expected]
    with pytest.raises(InvalidParameter, match=r"^controller.type: expected l1 \| .*reference-system.*, got 'pid'$"):
        make_batch_controller("pid", [ControllerConfig()], 2, 0.001)
    with pytest.raises(InvalidParameter, match=r"^dynamics: expected a model source: slotine-li is model-based"):
        make_batch_controller("slotine-li", [ControllerConfig()], 2, 0.001)


def test_reference_system_needs_f_true():
    """The reference system refuses a step without f_true, naming the argument."""
    ctrl = _controller("reference-system", n=2)
    with pytest.raises(InvalidParameter, match=r"^f_true: expected the true f"):
        ctrl.step(np.zeros((1, 2)))


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_step_rejects_r_of_the_wrong_shape(kind):
    """step checks that r has one row per run and one entry per joint."""
    ctrl = _controller(kind, B=2)
    bad = _inputs(0, B=2)
    bad["r"] = np.zeros((2, 2))
    with pytest.raises(InvalidParameter, match=r"^r: expected an array of shape \(2, 3\)"):
        _step(ctrl, bad)
