"""BatchPlant: B runs in lockstep are B Plants; classes, freezing, NaN isolation, B = 1 bit for bit."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from robots import BatchPlant, BatchPlantError, Plant, RobotError
from robots.plant_bench import measure
from tests.conftest import cached_robot

DT = 0.001  # [s]


class OraclePlant:
    """Plant.step as it was before BatchPlant (commit 8c407e4), kept verbatim as the oracle."""

    def __init__(self, robot, q0, v0=None):
        self.robot = robot
        self.model = pin.Model(robot.model)
        self.data = self.model.createData()
        self._armature0 = np.array(robot.model.armature, dtype=float)
        self._friction_pin = robot.to_pin(robot.friction)
        self._gravity0 = np.array(robot.model.gravity.linear, dtype=float)
        self._tau_ext = np.zeros(robot.nv)
        self.set_servo(0.0, 0.0)
        self._q = robot.to_pin(q0)
        self._v = robot.to_pin(np.zeros(robot.nv) if v0 is None else v0)

    def set_base_acceleration(self, a_world_base):
        self.model.gravity.linear = self._gravity0 - np.asarray(a_world_base, dtype=float)

    def set_external_torque(self, tau_public):
        self._tau_ext = self.robot.to_pin(tau_public)

    def set_servo(self, stiffness=0.0, damping=0.0):
        nv = self.robot.nv
        K = self.robot.to_pin(np.broadcast_to(np.asarray(stiffness, dtype=float), (nv,)))
        D = self.robot.to_pin(np.broadcast_to(np.asarray(damping, dtype=float), (nv,)))
        self._K = K
        self._D = D + self._friction_pin
        self._has_K = bool(np.any(K))
        self._has_D = bool(np.any(self._D))
        self._armature_key = None

    def step(self, dt, tau_ff, tau_ff_rate=None, substeps=1):
        r = self.robot
        h = dt / substeps
        if h != self._armature_key:
            self.model.armature = self._armature0 + h * self._D
            self._armature_key = h
        ff = r.to_pin(tau_ff)
        ff += self._tau_ext
        rate = None if tau_ff_rate is None else r.to_pin(tau_ff_rate) * h
        model, data, q, v = self.model, self.data, self._q, self._v
        K, D, has_K, has_D = self._K, self._D, self._has_K, self._has_D
        for k in range(substeps):
            tau = ff if rate is None else ff + (k + 0.5) * rate
            if has_K:
                tau = tau - K * q
            if has_D:
                tau = tau - D * v
            a = pin.aba(model, data, q, v, tau)
            v = v + h * a
            q = q + h * v
        self._q, self._v, self._a_pin = q, v, a

    @property
    def q(self):
        return self.robot.to_public(self._q)

    @property
    def v(self):
        return self.robot.to_public(self._v)

    @property
    def a(self):
        return self.robot.to_public(self._a_pin)


def _mixed(robot, B, seed=0, same_servo=False, base=True):
    """Per-run initial states, gains, base accelerations (the first run without) and external torques."""
    rng = np.random.default_rng(seed)
    nv = robot.nv
    q0 = robot.home + 0.2 * rng.standard_normal((B, nv))
    v0 = 0.3 * rng.standard_normal((B, nv))
    K = np.full((B, nv), 4.0) if same_servo else rng.uniform(0.0, 8.0, (B, nv))
    D = np.full((B, nv), 3.0) if same_servo else rng.uniform(0.5, 6.0, (B, nv))
    a_base = rng.uniform(-2.0, 2.0, (B, 3)) if base else np.zeros((B, 3))
    a_base[0] = 0.0
    tau_ext = 0.1 * rng.standard_normal((B, nv))
    ff = 0.5 * rng.standard_normal((B, nv))
    ff_rate = 20.0 * rng.standard_normal((B, nv))  # [N m/s] ramped feed-forward
    return q0, v0, K, D, a_base, tau_ext, ff, ff_rate


def _run_batch(robot, args, periods, method, substeps=2):
    q0, v0, K, D, a_base, tau_ext, ff, ff_rate = args
    bp = BatchPlant(robot, q0, v0, method=method)
    bp.set_servo(K, D)
    bp.set_external_torque(tau_ext)
    for n in range(periods):
        bp.set_base_acceleration(a_base * np.cos(0.05 * n))
        bp.step(DT, ff + n * DT * ff_rate, ff_rate, substeps=substeps)
    return bp


def _run_alone(robot, args, b, periods, cls=Plant, substeps=2):
    q0, v0, K, D, a_base, tau_ext, ff, ff_rate = args
    p = cls(robot, q0[b], v0[b])
    p.set_servo(K[b], D[b])
    p.set_external_torque(tau_ext[b])
    for n in range(periods):
        p.set_base_acceleration(a_base[b] * np.cos(0.05 * n))
        p.step(DT, ff[b] + n * DT * ff_rate[b], ff_rate[b], substeps=substeps)
    return p


@pytest.mark.parametrize("name", ["paper-arm", "panda"])
def test_mixed_batch_with_the_loop_equals_each_run_alone_exactly(name):
    """A mixed batch (per-run K, D, base acceleration, external torque, state; ramped feed-forward) advanced
    by the pin.aba loop equals each run advanced alone by Plant, bit for bit."""
    robot = cached_robot(name)
    args = _mixed(robot, 5)
    bp = _run_batch(robot, args, 50, "loop")
    for b in range(5):
        p = _run_alone(robot, args, b, 50)
        np.testing.assert_array_equal(bp.q[b], p.q)
        np.testing.assert_array_equal(bp.v[b], p.v)
        np.testing.assert_array_equal(bp.a[b], p.a)
        assert bp.t[b] == p.t


@pytest.mark.parametrize("name", ["paper-arm", "panda"])
@pytest.mark.parametrize("same_servo, base", [(False, True), (True, False), (True, True)])
def test_mixed_batch_with_aba_in_parallel_equals_each_run_alone_to_1e_12(name, same_servo, base):
    """The abaInParallel path (WORLD convention, so rounding differs) matches each run alone to 1e-12,
    with one class (same servo, no base motion), two classes, and one class per run."""
    robot = cached_robot(name)
    args = _mixed(robot, 6, seed=1, same_servo=same_servo, base=base)
    bp = _run_batch(robot, args, 50, "parallel")
    for b in range(6):
        p = _run_alone(robot, args, b, 50)
        np.testing.assert_allclose(bp.q[b], p.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(bp.v[b], p.v, rtol=0, atol=1e-12)


def test_two_classes_of_damping_and_gravity_match_their_runs():
    """Runs in two (damping, gravity) classes, interleaved, each match their run alone (loop exactly,
    abaInParallel to 1e-12), and the partition finds exactly the two classes."""
    robot = cached_robot("panda")
    B, nv = 6, robot.nv
    args = list(_mixed(robot, B, seed=2, same_servo=True, base=False))
    odd = np.arange(B) % 2 == 1
    args[3] = np.where(odd[:, None], 7.0, 2.0) * np.ones((B, nv))  # D
    args[4] = np.where(odd[:, None], np.array([0.5, 0.0, 1.5]), 0.0)  # a_base
    for method, tol in (("loop", 0.0), ("parallel", 1e-12)):
        bp = _run_batch(robot, args, 30, method)
        arm = robot.model.armature + (DT / 2) * bp._D_pin
        classes = bp._aba.partition(arm, bp._gravity)
        assert sorted(idx.tolist() for idx, _ in classes) == [[0, 2, 4], [1, 3, 5]]
        for b in range(B):
            p = _run_alone(robot, args, b, 30)
            np.testing.assert_allclose(bp.q[b], p.q, rtol=0, atol=tol)
            np.testing.assert_allclose(bp.v[b], p.v, rtol=0, atol=tol)


@pytest.mark.parametrize("method", ["loop", "parallel"])
def test_a_nan_run_leaves_the_others_unchanged(method):
    """A run whose state is NaN, advanced or frozen, leaves every other run exactly as without it."""
    robot = cached_robot("panda")
    args = _mixed(robot, 4, seed=3, same_servo=True)
    clean = _run_batch(robot, args, 20, method)
    q0 = args[0].copy()
    q0[2] = np.nan
    for freeze in (False, True):
        bp = BatchPlant(robot, q0, args[1], method=method)
        if freeze:
            bp.freeze(~bp.is_finite())
        bp.set_servo(args[2], args[3])
        bp.set_external_torque(args[5])
        for n in range(20):
            bp.set_base_acceleration(args[4] * np.cos(0.05 * n))
            bp.step(DT, args[6] + n * DT * args[7], args[7], substeps=2)
        assert bp.is_finite().tolist() == [True, True, False, True]
        keep = [0, 1, 3]
        np.testing.assert_array_equal(bp.q[keep], clean.q[keep])
        np.testing.assert_array_equal(bp.v[keep], clean.v[keep])
        if freeze:
            assert bp.t[2] == 0.0 and np.isnan(bp.q[2]).all()


def test_aba_in_parallel_isolates_a_nan_column():
    """pin.abaInParallel with one NaN column returns the other columns exactly as without it."""
    robot = cached_robot("panda")
    nv, B = robot.nv, 8
    rng = np.random.default_rng(4)
    q, v, tau = (rng.standard_normal((nv, B)) for _ in range(3))
    pool = pin.ModelPool(robot.model, 1)
    a = np.zeros((nv, B))
    pin.abaInParallel(1, pool, q, v, tau, a)
    q[:, 3] = np.nan
    a_nan = np.zeros((nv, B))
    pin.abaInParallel(1, pool, q, v, tau, a_nan)
    assert np.isnan(a_nan[:, 3]).all()
    np.testing.assert_array_equal(np.delete(a_nan, 3, 1), np.delete(a, 3, 1))


def test_active_mask_advances_only_the_selected_runs():
    """step(active=mask) advances exactly the selected runs (as alone) and leaves the others untouched."""
    robot = cached_robot("paper-arm")
    args = _mixed(robot, 3, seed=5)
    bp = BatchPlant(robot, args[0], args[1], method="loop")
    bp.set_servo(args[2], args[3])
    bp.step(DT, args[6], active=np.array([True, False, True]))
    np.testing.assert_array_equal(bp.q[1], args[0][1])
    np.testing.assert_array_equal(bp.t, [DT, 0.0, DT])
    p = Plant(robot, args[0][2], args[1][2])
    p.set_servo(args[2][2], args[3][2])
    p.step(DT, args[6][2])
    np.testing.assert_array_equal(bp.q[2], p.q)


@pytest.mark.parametrize("method", ["auto", "loop"])
def test_a_lone_active_run_steps_with_its_own_servo(method):
    """One run left active in a batch (not run 0, its servo gains not run 0's) advances exactly as that run
    alone, with its own K and D: the single-run path takes the run's rows, not the batch's first."""
    robot = cached_robot("paper-arm")
    args = _mixed(robot, 3, seed=7)
    bp = BatchPlant(robot, args[0], args[1], method=method)
    bp.set_servo(args[2], args[3])
    for _ in range(5):
        bp.step(DT, args[6], args[7], substeps=2, active=np.array([False, False, True]))
    p = Plant(robot, args[0][2], args[1][2])
    p.set_servo(args[2][2], args[3][2])
    for _ in range(5):
        p.step(DT, args[6][2], args[7][2], substeps=2)
    np.testing.assert_array_equal(bp.q[2], p.q)
    np.testing.assert_array_equal(bp.v[2], p.v)
    np.testing.assert_array_equal(bp.q[:2], args[0][:2])


@pytest.mark.parametrize("name", ["paper-arm", "ur5", "panda"])
def test_plant_is_the_old_plant_bit_for_bit(name):
    """Plant (now BatchPlant with B = 1) reproduces the pre-BatchPlant Plant.step bit for bit: servo on
    and off, ramped and held feed-forward, base motion, external torque, 1 and 3 sub-steps."""
    robot = cached_robot(name)
    for servo, substeps in ((True, 2), (False, 1), (True, 3)):
        args = list(_mixed(robot, 1, seed=6))
        if not servo:
            args[2], args[3] = np.zeros_like(args[2]), np.zeros_like(args[3])
        args[4] = np.array([[0.3, -0.2, 1.0]])
        new = _run_alone(robot, args, 0, 40, Plant, substeps)
        old = _run_alone(robot, args, 0, 40, OraclePlant, substeps)
        np.testing.assert_array_equal(new.q, old.q)
        np.testing.assert_array_equal(new.v, old.v)
        np.testing.assert_array_equal(new.a, old.a)
        new.step(DT, np.zeros(robot.nv))  # held feed-forward
        old.step(DT, np.zeros(robot.nv))
        np.testing.assert_array_equal(new.q, old.q)


def test_public_order_is_kept_at_the_interface():
    """q, v and inputs are (B, nv) in the robot's public order; the state inside is Pinocchio order."""
    robot = cached_robot("paper-arm")  # public [shoulder, elbow, yaw] is not Pinocchio's order
    q0 = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    bp = BatchPlant(robot, q0)
    np.testing.assert_array_equal(bp.q, q0)
    np.testing.assert_array_equal(bp.q_pin, q0[:, robot._inverse])
    assert not np.shares_memory(bp.q, bp.q)


def test_constructor_and_inputs_are_validated():
    """Wrong shapes and values are BatchPlantError (a RobotError) naming what was expected and what came."""
    robot = cached_robot("paper-arm")
    with pytest.raises(BatchPlantError, match=r"q0: expected a \(B, 3\) array with B >= 1, got 'shape \(3,\)'"):
        BatchPlant(robot, np.zeros(3))
    with pytest.raises(BatchPlantError, match=r"v0: expected shape \(2, 3\) or \(3,\), got 'shape \(4, 3\)'"):
        BatchPlant(robot, np.zeros((2, 3)), np.zeros((4, 3)))
    with pytest.raises(BatchPlantError, match="num_threads: expected an integer >= 1, got 0"):
        BatchPlant(robot, np.zeros((2, 3)), num_threads=0)
    with pytest.raises(BatchPlantError, match="method: expected one of auto, loop, parallel, got 'fast'"):
        BatchPlant(robot, np.zeros((2, 3)), method="fast")
    with pytest.raises(BatchPlantError, match="robot: expected a robots.Robot, got 'str'"):
        BatchPlant("paper-arm", np.zeros((2, 3)))
    bp = BatchPlant(robot, np.zeros((2, 3)))
    with pytest.raises(BatchPlantError, match="servo: expected finite stiffness and damping >= 0"):
        bp.set_servo(1.0, -1.0)
    with pytest.raises(BatchPlantError, match=r"base acceleration: expected finite numbers \[m/s²\] of shape"):
        bp.set_base_acceleration(np.zeros((3, 3)))
    with pytest.raises(BatchPlantError, match=r"active runs: expected a \(2,\) bool mask"):
        bp.step(DT, np.zeros(3), active=np.array([True]))
    with pytest.raises(RobotError, match="expected dt > 0 and substeps >= 1"):
        bp.step(0.0, np.zeros(3))
    err = pytest.raises(BatchPlantError, BatchPlant, robot, np.zeros(3)).value
    assert (err.what, err.got) == ("q0", "shape (3,)")


def test_measure_reports_microseconds_per_run_for_each_method():
    """measure() returns one positive µs-per-run figure per batch size for loop and parallel."""
    m = measure(cached_robot("paper-arm"), [1, 3], periods=2, repeats=1)
    assert m["batch_sizes"] == [1, 3]
    assert len(m["loop"]) == len(m["parallel"]) == 2
    assert all(t > 0 for t in m["loop"] + m["parallel"])
