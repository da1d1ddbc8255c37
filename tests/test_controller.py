"""The L1 controller's parts, without a simulator: projection, C(s), predictor and adaptation."""

import math

import numpy as np
import pytest

from controllers import (InvalidParameter, L1Config, L1Controller, SecondOrderLowPass, make_controller,
                         projection)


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


def _continuous_reference(cfg, r, u, theta, sigma, r_hat, rho, dt, n=20000):
    """RK4 of the predictor [12] and adaptation [13–14] with r, u, ρ held (oracle)."""
    k = cfg.predictor_gain
    gp = cfg.gamma * cfg.p

    def f(x):
        rh, th, sg = x
        rt = rh - r
        return np.array([cfg.a_m * rh + u - (th * rho + sg) - k * rt, gp * rt * rho, gp * rt])

    x = np.array([r_hat, theta, sigma], dtype=float)
    h = dt / n
    for _ in range(n):
        k1 = f(x); k2 = f(x + 0.5 * h * k1); k3 = f(x + 0.5 * h * k2); k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


@pytest.mark.parametrize("rho_r", [0.1, 1.0, 12.0])
def test_predictor_and_adaptation_are_exact_over_a_sample(rho_r):
    """One controller sample equals a fine RK4 integration of eqs. 12–14 with the inputs held."""
    cfg = L1Config(regressor="instantaneous")
    ctrl = L1Controller(cfg, 1, 0.001)
    ctrl.reset(np.array([0.0]))
    ctrl._S[:, 0] = [0.3, 0.2, -0.4, 0.7, 0.0]  # r̂, θ̂, σ̂, and C(s) at rest with output 0.7
    r = np.array([rho_r])
    u = ctrl.step(r)
    expected = _continuous_reference(cfg, rho_r, 0.7, 0.2, -0.4, 0.3, abs(rho_r), 0.001)
    assert u[0] == pytest.approx(0.7)
    np.testing.assert_allclose([ctrl.r_hat[0], ctrl.theta_hat[0], ctrl.sigma_hat[0]], expected, rtol=1e-7, atol=1e-9)


def test_per_joint_path_equals_matrix_path_where_projection_is_idle():
    """The per-joint closed form (used near the bounds) and the cached affine map agree when Proj = identity."""
    rng = np.random.default_rng(5)
    for folded in (True, False):
        a = L1Controller(L1Config(), 3, 0.001)
        a._S = rng.normal(size=(5, 3))
        a._rho = 1.7
        b = L1Controller(L1Config(), 3, 0.001)
        b._S = a._S.copy()
        b._rho = 1.7
        r = rng.normal(size=3)
        w = None if folded else rng.normal(size=3)
        a.step(r, predictor_u=w)
        b._rho = max(b._rho, float(np.abs(r).max()))
        b._projected_step(r, b._S[0] - r, b._rho, b._S[3].copy() if folded else w)
        np.testing.assert_allclose(a._S, b._S, rtol=1e-10, atol=1e-12)


def test_estimates_move_toward_a_constant_disturbance():
    """Against ṙ = a_m r + u − f with constant f, η̂ converges to f and u to f (it adapts)."""
    cfg = L1Config()
    dt = 0.001
    ctrl = L1Controller(cfg, 2, dt)
    f = np.array([3.0, -1.5])
    r = np.zeros(2)
    ctrl.reset(r)
    for _ in range(5000):
        u = ctrl.step(r)
        # the design model, integrated exactly for u held
        phi = math.exp(cfg.a_m * dt)
        r = phi * r + (phi - 1) / cfg.a_m * (u - f)
    np.testing.assert_allclose(ctrl.eta_hat, f, rtol=1e-3)
    np.testing.assert_allclose(ctrl.u, f, rtol=1e-3)
    assert np.all(np.abs(ctrl.sigma_hat) > 0.1)


def test_pd_has_no_adaptive_part():
    """The pd controller's u is zero whatever r is."""
    ctrl = make_controller("pd", L1Config(), 3, 0.001)
    np.testing.assert_array_equal(ctrl.step(np.array([1.0, -2.0, 3.0])), np.zeros(3))


@pytest.mark.parametrize("field,value,message", [
    ("gamma", -1.0, "controller.gamma"), ("zeta", 0.0, "controller.zeta"), ("omega_c", float("nan"), "controller.omega_c"),
    ("a_m", 1.0, "controller.a_m"), ("regressor", "max", "controller.regressor"),
])
def test_config_rejects_bad_values(field, value, message):
    """L1Config names the parameter and what was expected."""
    with pytest.raises(InvalidParameter, match=message):
        L1Config(**{field: value})


def test_paper_predictor_gain():
    """K_sp = 6 √Γ + A_m ≈ 1892 for Γ = 1e5, so the error pole is near −1897 rad/s."""
    cfg = L1Config()
    assert cfg.predictor_gain == pytest.approx(6 * math.sqrt(1e5) - 5)
    assert cfg.a_m - cfg.predictor_gain == pytest.approx(-1897.37, abs=0.01)
    assert cfg.p == pytest.approx(0.1)


def test_live_retuning_keeps_estimates_and_u_continuous():
    """set_config with new Γ and ωc keeps θ̂, σ̂ and the filter state: u does not jump."""
    ctrl = L1Controller(L1Config(), 3, 0.001)
    r = np.array([0.2, -0.1, 0.05])
    for _ in range(300):
        u_before = ctrl.step(r)
    theta = ctrl.theta_hat
    ctrl.set_config(ctrl.config.replace(gamma=1e6, omega_c=8.0))
    np.testing.assert_array_equal(ctrl.theta_hat, theta)
    u_after = ctrl.step(r)
    assert np.max(np.abs(u_after - u_before)) < 0.05 * max(1e-9, np.max(np.abs(u_before)))
    assert ctrl.config.gamma == 1e6 and ctrl._filter.omega_c == 8.0
