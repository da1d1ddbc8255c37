"""The compiled kernels of the single-run path (csrc/, docs/measurements.md#single-run-speed) against
independent evaluations: the L1 sample against the closed form by ``scipy.linalg.expm`` per joint, the
plant period against its sub-steps written in numpy around ``pin.aba`` (bit for bit), the engine's
period arithmetic, the sinusoid, the first-order filters, the command-following interaction and the
generator's damped least squares against the numpy expressions they replace, and their argument checks."""

import copy

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import expm

from app.sim import _interaction_kernel, _period_kernel
from controllers import ControllerConfig, L1Batch, MRACBatch, SecondOrderLowPass, projection
from controllers.filters import FilteredDerivative, FirstOrderLowPass
from controllers import _dls_kernel, _l1_kernel, _reference_kernel, damped_pseudoinverse
from controllers.l1_batch import R, SG, TH, U, UD
from robots import BatchPlant, load_robot

DT = 0.001


def _oracle_sample(cfg: ControllerConfig, x: np.ndarray, rho_prev: float, r: np.ndarray, u_pred=None, mrac=False):
    """One sample of one run by expm, joint by joint: (r̂ − r, η̂ − (a_m r + u)) obeys d/dt = [[α, −1], [κ, 0]]
    with κ = Γ p (π_θ ρ² + π_σ), the projection's π held; θ̂, σ̂ take Γ p ρ π_θ Δη̂ / κ and Γ p π_σ Δη̂ / κ,
    and C(s) (or MRAC's u⁺ = η̂⁺) is fed η̂⁺. Inside the projection's free region (every |θ̂|, |σ̂| of the
    run below bound / √(1 + ε)) π = 1 and nothing is clipped; outside it the estimates are clipped."""
    r_norm = np.abs(r).max()
    rho = max(rho_prev, r_norm) if cfg.regressor == "running-max" else r_norm
    gp, alpha, tb, sb, eps = cfg.gamma * cfg.p, cfg.a_m - cfg.predictor_gain, cfg.theta_bound, cfg.sigma_bound, \
        cfg.projection_epsilon
    Ad, Bd = (np.zeros((2, 2)), np.array([1.0, 0.0])) if mrac else SecondOrderLowPass(cfg.omega_c, cfg.zeta, DT, 1).transition
    free = np.abs(x[TH:U]).max() < min(tb, sb) / np.sqrt(1.0 + eps)
    out = np.empty_like(x)
    for j in range(r.size):
        r_hat, th, sg, u, ud = x[:, j]
        up = u if u_pred is None else u_pred[j]
        x1, x2 = r_hat - r[j], th * rho + sg - (cfg.a_m * r[j] + up)
        pi = [projection(np.array([e]), np.array([y]), b, eps)[0] / y if y != 0 else 1.0
              for e, y, b in ((th, x1 * rho, tb), (sg, x1, sb))] if not free else [1.0, 1.0]
        kappa = gp * (pi[0] * rho * rho + pi[1])
        x1n, x2n = expm(np.array([[alpha, -1.0], [kappa, 0.0]]) * DT) @ np.array([x1, x2])
        d_eta = x2n - x2
        th_n, sg_n = th + gp * rho * pi[0] * d_eta / kappa, sg + gp * pi[1] * d_eta / kappa
        if not free:
            th_n, sg_n = np.clip(th_n, -tb, tb), np.clip(sg_n, -sb, sb)
        u_n, ud_n = Ad @ np.array([u, ud]) + Bd * (th_n * rho + sg_n)
        out[:, j] = (r[j] + x1n, th_n, sg_n, u_n, ud_n)
    return out, rho


def _close(got, want, what):
    scale = np.maximum(np.abs(want), 1e-3)
    assert np.all(np.abs(got - want) <= 1e-9 * scale), f"{what}: {got} against {want}"


@pytest.mark.parametrize("case", ["free", "near-bounds", "u_pred", "instantaneous", "mrac"])
def test_the_l1_sample_is_the_closed_form_by_expm(case):
    """Every run of a mixed batch (B = 4, different Γ, ωc, bounds) steps as the expm closed form of its
    own parameters and state, inside the projection's free region and where it acts (with the clip)."""
    rng = np.random.default_rng(hash(case) % 2**32)
    cfgs = [ControllerConfig(gamma=g, omega_c=w, theta_bound=tb, sigma_bound=tb,
                             regressor="instantaneous" if case == "instantaneous" else "running-max")
            for g, w, tb in ((1e3, 8.0, 5.0), (1e5, 12.0, 2.0), (1e6, 20.0, 3.0), (1e4, 12.0, 1.5))]
    cls = MRACBatch if case == "mrac" else L1Batch
    ctrl = cls(cfgs, 3, DT)
    for step in range(3):
        x = rng.normal(size=(4, 5, 3))
        if case == "near-bounds":  # |θ̂|, |σ̂| inside the projection's boundary layer, y both ways
            bounds = np.array([c.theta_bound for c in cfgs])[:, None]
            x[:, TH:U] = rng.uniform(0.96, 1.0, size=(4, 2, 3)) * bounds[:, None] * rng.choice([-1, 1], (4, 2, 3))
        else:
            x[:, TH:U] *= 0.3
        ctrl.x = x.copy()
        ctrl.rho = rng.uniform(0.0, 2.0, 4)
        rho0 = ctrl.rho.copy()
        r = rng.normal(size=(4, 3)) * (0.5 + step)
        u_pred = rng.normal(size=(4, 3)) if case == "u_pred" else None
        u, u_dot = ctrl.step(r, u_pred=u_pred)
        np.testing.assert_array_equal(u, x[:, U])  # the command held over the sample: C(s)'s output before it
        np.testing.assert_array_equal(u_dot, x[:, UD])
        np.testing.assert_array_equal(ctrl.r_tilde, x[:, R] - r)
        for b, cfg in enumerate(cfgs):
            want, rho = _oracle_sample(cfg, x[b], rho0[b], r[b], None if u_pred is None else u_pred[b], case == "mrac")
            assert ctrl.rho[b] == rho
            _close(ctrl.x[b], want, f"{case} run {b}")
        np.testing.assert_allclose(ctrl.eta_hat(), ctrl.x[:, TH] * ctrl.rho[:, None] + ctrl.x[:, SG], rtol=1e-15)
    if case == "near-bounds":
        assert np.all(np.abs(ctrl.x[:, TH:U]) <= np.array([c.theta_bound for c in cfgs])[:, None, None])


def test_inactive_runs_keep_their_state_and_the_others_step_as_alone():
    """``active``: a run left out keeps x, ρ and r̃ exactly; the runs stepped match the same runs stepped alone."""
    rng = np.random.default_rng(3)
    cfgs = [ControllerConfig(gamma=g) for g in (1e4, 1e5, 1e6)]
    ctrl = L1Batch(cfgs, 3, DT)
    ctrl.x, ctrl.rho = rng.normal(size=(3, 5, 3)) * 0.2, np.array([0.5, 1.0, 1.5])
    alone = [copy.deepcopy(ctrl) for _ in range(3)]
    x0, rho0, rt0 = ctrl.x.copy(), ctrl.rho.copy(), ctrl.r_tilde.copy()
    r = rng.normal(size=(3, 3))
    ctrl.step(r, active=np.array([True, False, True]))
    np.testing.assert_array_equal(ctrl.x[1], x0[1])
    assert ctrl.rho[1] == rho0[1]
    np.testing.assert_array_equal(ctrl.r_tilde[1], rt0[1])
    for b in (0, 2):
        alone[b].step(r)
        np.testing.assert_array_equal(ctrl.x[b], alone[b].x[b])


@pytest.mark.parametrize("alpha,kappa", [(-1902.0, 5.0e4), (-1902.0, 1.0e7), (-50.0, 100.0), (-3.0, 0.0),
                                         (-40.0, 400.0), (0.0, 0.0), (-200.0, 1e4 * (1 + 1e-7))])
def test_the_predictor_transition_is_the_matrix_exponential(alpha, kappa):
    """transition(α, κ, dt) = exp([[α, −1], [κ, 0]] dt) for real, complex, zero and repeated
    (α² = 4κ, and 1e-7 away from it) eigenvalues, to 1e-12 of its largest entry (1e-6 near repeated)."""
    want = expm(np.array([[alpha, -1.0], [kappa, 0.0]]) * DT).ravel()
    got = np.array(_l1_kernel.transition(alpha, kappa, DT))
    near = 0 < abs(alpha * alpha - 4 * kappa) < 1e-5 * alpha * alpha
    np.testing.assert_allclose(got, want, rtol=0, atol=(1e-6 if near else 1e-12) * np.abs(want).max())


def _numpy_period(robot, plant, q, v, ff, rate, ext, K, D, h, substeps):
    """The plant period of robots/batch_plant.py's module doc written in numpy, one pin.aba per run."""
    model = pin.Model(robot.model)
    model.armature = np.asarray(robot.model.armature) + h * D[0]
    data = model.createData()
    for k in range(substeps):
        tau = robot.to_pin((ff + ext) + (k + 0.5) * (rate * h))
        tau = tau - K * q
        tau = tau - D * v
        a = np.array([pin.aba(model, data, q[b], v[b], tau[b]) for b in range(q.shape[0])])
        v = v + h * a
        q = q + h * v
    return q, v, a


@pytest.mark.parametrize("name,B", [("paper-arm", 1), ("paper-arm", 3), ("ur5", 1), ("ur5", 2)])
def test_the_plant_period_is_its_numpy_sub_steps_bit_for_bit(name, B):
    """A compiled period (servo, ramped feed-forward, external torque, 3 sub-steps; the UR5's joints in
    another order than Pinocchio's) equals the same sub-steps in numpy around pin.aba, bit for bit."""
    robot = load_robot(name)
    rng = np.random.default_rng(B)
    nv = robot.nv
    q0 = robot.home + 0.1 * rng.normal(size=(B, nv))
    v0 = rng.normal(size=(B, nv))
    plant = BatchPlant(robot, q0, v0, method="loop")
    stiffness, damping = rng.uniform(1, 5, nv), rng.uniform(1, 5, nv)
    plant.set_servo(stiffness, damping)
    ext = rng.normal(size=(B, nv))
    plant.set_external_torque(ext)
    ff, rate = rng.normal(size=(B, nv)), rng.normal(size=(B, nv))
    plant.step(0.003, ff, rate, substeps=3)
    K = np.tile(robot.to_pin(stiffness), (B, 1))
    D = np.tile(robot.to_pin(damping) + robot.to_pin(robot.friction), (B, 1))
    q, v, a = _numpy_period(robot, plant, robot.to_pin(q0), robot.to_pin(v0), ff, rate, ext, K, D, 0.001, 3)
    np.testing.assert_array_equal(plant.q, robot.to_public(q))
    np.testing.assert_array_equal(plant.v, robot.to_public(v))
    np.testing.assert_array_equal(plant.a, robot.to_public(a))


def test_a_copied_plant_steps_bit_for_bit_as_the_original():
    """A deep copy (a fork, a snapshot) builds its own ABA plan and goes on exactly as the original."""
    plant = BatchPlant(load_robot("paper-arm"), [[0.3, 0.4, 0.5]])
    plant.set_servo(5.0, 5.0)
    tau = np.array([[0.2, -0.1, 0.3]])
    plant.step(0.001, tau, tau, substeps=2)
    twin = copy.deepcopy(plant)
    for p in (plant, twin):
        for _ in range(5):
            p.step(0.001, tau, tau, substeps=2)
    np.testing.assert_array_equal(plant.q, twin.q)
    np.testing.assert_array_equal(plant.v, twin.v)


@pytest.mark.parametrize("noisy", [False, True])
def test_the_period_arithmetic_is_the_numpy_expressions_bit_for_bit(noisy):
    """errors: r = (v_meas − q̇d) + Λ (q − qd) and the fast divergence verdict; feedforward: u_T = u + g r,
    ff = u_applied − g (q̇d + Λ qd) (+ g n), ff_rate = u̇_applied − g (q̈d + Λ q̇d): numpy's bits."""
    rng = np.random.default_rng(7)
    q, v, vm, qd, qdd, qddd, lam, g, u, ua, ra = rng.normal(size=(11, 4, 3))
    noise = rng.normal(size=(4, 3)) if noisy else None
    r, inside = _period_kernel.errors(q, vm, v, qd, qdd, lam, 10.0)
    np.testing.assert_array_equal(r, (vm - qdd) + lam * (q - qd))
    assert inside
    ut, ff, fr = _period_kernel.feedforward(u, ua, ra, r, g, -g, lam, qd, qdd, qddd, noise)
    np.testing.assert_array_equal(ut, u + g * r)
    want_ff = ua + (g * ((noise - qdd) - lam * qd) if noisy else -g * (qdd + lam * qd))
    np.testing.assert_array_equal(ff, want_ff)
    np.testing.assert_array_equal(fr, ra + -g * (qddd + lam * qdd))


def test_the_fast_divergence_verdict_fails_past_the_bound_and_on_a_non_finite_velocity():
    """inside is False when one |q − qd| exceeds the bound, or one velocity is NaN or infinite."""
    z = np.zeros((2, 3))
    q = z.copy()
    q[1, 2] = 0.51
    assert not _period_kernel.errors(q, z, z, z, z, z, 0.5)[1]
    assert _period_kernel.errors(q, z, z, z, z, z, 0.51)[1]
    for bad in (np.nan, np.inf):
        v = z.copy()
        v[0, 1] = bad
        assert not _period_kernel.errors(z, z, v, z, z, z, 1.0)[1]


def test_the_sinusoid_is_numpys_to_an_ulp():
    """qd, q̇d, q̈d of the compiled reference equal numpy's sin/cos expressions to 2 ulps of their scale."""
    rng = np.random.default_rng(11)
    w, ph, off, amp = rng.uniform(0.5, 3, (4, 3)), rng.normal(size=(4, 3)), rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    for t in (0.0, 0.37, 12.5, 1e3):
        got = _reference_kernel.sinusoid(w, ph, off, amp, amp * w, -amp * w * w, t)
        arg = w * t + ph
        want = (off + amp * np.sin(arg), amp * w * np.cos(arg), -amp * w * w * np.sin(arg))
        for g_, w_ in zip(got, want):
            np.testing.assert_allclose(g_, w_, rtol=0, atol=4 * np.finfo(float).eps * np.abs(w_).max())


def test_a_kernel_given_a_wrong_array_names_the_argument():
    """A wrong dtype, size or layout is a ValueError naming the kernel's argument, never a bad read."""
    z = np.zeros((2, 3))
    with pytest.raises(ValueError, match="qd_dot"):
        _period_kernel.errors(z, z, z, z, np.zeros((2, 2)), z, 1.0)
    with pytest.raises(ValueError, match="lam.*C-contiguous"):
        _period_kernel.errors(z, z, z, z, z, np.zeros((3, 2)).T, 1.0)
    with pytest.raises(TypeError, match="float64 numpy array"):
        _reference_kernel.sinusoid(z, z, z, [[0.0] * 3] * 2, z, z, 0.0)
    ctrl = L1Batch([ControllerConfig()], 3, DT)
    with pytest.raises(ValueError, match="r_tilde"):
        _l1_kernel.step(ctrl._par, ctrl.x, ctrl.rho, np.zeros(2), z[:1], None, None, DT)


def _numpy_pinv(J, lam):
    m = J.shape[0]
    return J.T @ np.linalg.solve(J @ J.T + lam * lam * np.eye(m), np.eye(m))


@pytest.mark.parametrize("shape,rank", [((3, 3), 3), ((3, 7), 3), ((2, 6), 2), ((3, 3), 1), ((3, 6), 2)])
def test_the_damped_pseudoinverse_is_numpys_solve(shape, rank):
    """J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹ by Cholesky equals numpy's LU solve, for full-rank and rank-deficient
    (singular) Jacobians with λ > 0, to what two backward-stable solves can agree: 8 ε cond(J Jᵀ + λ² I)
    of its scale."""
    rng = np.random.default_rng(rank * 10 + shape[1])
    m, n = shape
    J = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, n))
    for lam in (0.02, 1e-3, 0.5):
        want = _numpy_pinv(J, lam)
        got = damped_pseudoinverse(J, lam)
        cond = np.linalg.cond(J @ J.T + lam * lam * np.eye(m))
        np.testing.assert_allclose(got, want, rtol=0, atol=8 * np.finfo(float).eps * cond * np.abs(want).max())


@pytest.mark.parametrize("n", [3, 7])
def test_the_generator_velocity_is_eq35_with_the_null_space_and_the_cap(n):
    """q̇d = J⁺ (ṗ − Ψ (p − p_target)) + (I − J⁺ J) k (q_home − qd), scaled to max |q̇d| ≤ the cap:
    the kernel against the numpy expression, for a 3- and a 7-joint arm, capped and not."""
    rng = np.random.default_rng(n)
    J, p, pt, ptd = rng.normal(size=(3, n)), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    qd, home = rng.normal(size=n), rng.normal(size=n)
    X = _numpy_pinv(J, 0.02)
    want = X @ (ptd - 5.0 * (p - pt))
    if n > 3:
        want = want + (np.eye(n) - X @ J) @ (1.0 * (home - qd))
    for cap in (1e3, 0.5 * np.abs(want).max()):
        got = _dls_kernel.velocity(J, p, pt, ptd, qd, home, 5.0, 0.02, 1.0 if n > 3 else 0.0, cap)
        scaled = want * min(1.0, cap / np.abs(want).max())
        np.testing.assert_allclose(got, scaled, rtol=0, atol=1e-12 * np.abs(want).max())
        assert np.abs(got).max() <= cap * (1 + 1e-15)


def test_the_damped_least_squares_refuse_what_they_cannot_solve():
    """λ = 0 at a singular pose and a Jacobian of 9 task rows are ValueErrors; a non-finite Jacobian gives
    NaN (as numpy's solve did), which the run's divergence check then stops."""
    with pytest.raises(ValueError, match="not positive definite"):
        damped_pseudoinverse(np.zeros((3, 3)), 0.0)
    assert np.isnan(damped_pseudoinverse(np.full((3, 3), np.nan), 0.02)).all()
    with pytest.raises(ValueError, match="1..8 rows"):
        damped_pseudoinverse(np.ones((9, 3)), 0.02)


def test_the_first_order_filters_are_numpys_expressions_bit_for_bit():
    """FirstOrderLowPass: y ← y + α (u − y); FilteredDerivative: ω (x − z), z ← z + α (x − z): numpy's bits,
    for an (n,) input and for one that broadcasts (a number, a list)."""
    rng = np.random.default_rng(13)
    lp, fd = FirstOrderLowPass(30.0, DT, rng.normal(size=4)), FilteredDerivative(30.0, DT, rng.normal(size=4))
    alpha = 1.0 - np.exp(-30.0 * DT)
    for u in (rng.normal(size=4), 0.5, [1.0, 2.0, 3.0, 4.0]):
        y = lp.output
        got = lp.update(u)
        want = y + alpha * (np.broadcast_to(np.asarray(u, dtype=float), (4,)) - y)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(lp.output, want)
        got[:] = 0.0  # the returned output is the caller's: the filter's state does not change
        np.testing.assert_array_equal(lp.output, want)
        z = fd._lp.output
        x = np.broadcast_to(np.asarray(u, dtype=float), (4,))
        np.testing.assert_array_equal(fd.update(u), 30.0 * (x - z))
        np.testing.assert_array_equal(fd._lp.output, z + alpha * (x - z))


@pytest.mark.parametrize("attached", [True, False])
def test_the_interaction_is_the_spring_its_joint_torque_and_the_measured_speed(attached):
    """F = k (p_wrist − p_ee) while attached (else 0), τ_ext = Jᵀ F and |J v|, against numpy (n = 3 and 7)."""
    rng = np.random.default_rng(17)
    for n in (3, 7):
        J, pw, pe, v = rng.normal(size=(3, n)), rng.normal(size=3), rng.normal(size=3), rng.normal(size=n)
        F, tau, speed = _interaction_kernel.interaction(J, pw, pe, v, 500.0, attached)
        want_F = 500.0 * (pw - pe) if attached else np.zeros(3)
        np.testing.assert_array_equal(F, want_F)
        np.testing.assert_allclose(tau, J.T @ want_F, rtol=1e-14, atol=1e-14 * np.abs(J.T @ want_F).max(initial=1.0))
        assert speed == pytest.approx(float(np.linalg.norm(J @ v)), rel=1e-14)


def test_no_adaptation_at_zero_gain_keeps_the_estimates_and_stays_finite():
    """Γ = 0 (allowed: no adaptation): θ̂ and σ̂ stay where they are, the predictor and C(s) stay finite."""
    ctrl = L1Batch([ControllerConfig(gamma=0.0)], 3, DT)
    ctrl.x[0, TH], ctrl.x[0, SG] = 0.3, -0.2
    for _ in range(50):
        ctrl.step(np.array([[0.1, -0.2, 0.3]]))
    assert np.isfinite(ctrl.x).all()
    np.testing.assert_array_equal(ctrl.x[0, TH], 0.3)
    np.testing.assert_array_equal(ctrl.x[0, SG], -0.2)


def test_a_copied_batch_plant_follows_a_new_base_acceleration_as_the_original():
    """A deep copy of a batched plant (abaInParallel's pools) stepped alike after a base-acceleration change
    stays bit for bit with the original: the copy's models are its own pool's."""
    robot = load_robot("panda")
    B = 3
    plant = BatchPlant(robot, np.tile(robot.home, (B, 1)), method="auto")
    tau = np.zeros((B, robot.nv))
    plant.step(0.001, tau, tau, substeps=2)
    twin = copy.deepcopy(plant)
    for p in (plant, twin):
        p.set_base_acceleration(np.array([0.5, 0.0, 1.5]))
        for _ in range(3):
            p.step(0.001, tau, tau, substeps=2)
    np.testing.assert_array_equal(plant.q, twin.q)
