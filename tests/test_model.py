"""Robot models: the paper arm's geometry, Pinocchio's dynamics, the catalog, the plant."""

import numpy as np
import pinocchio as pin
import pytest

from robots import Kinematics, Plant, load_robot, paper_arm_fk
from robots.errors import DimensionError, UnknownRobot


def test_paper_arm_fk_matches_eq32(paper_arm):
    """The end-effector frame's position equals eq. 32 at random poses."""
    kin = Kinematics(paper_arm)
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 3)
        np.testing.assert_allclose(kin.ee_position(q), paper_arm_fk(q), atol=1e-12)


def test_paper_arm_public_order_is_shoulder_elbow_yaw(paper_arm):
    """Moving only q3 (public index 2) rotates the arm about z without changing its height."""
    kin = Kinematics(paper_arm)
    p0 = kin.ee_position([0.5, 0.3, 0.0])
    p1 = kin.ee_position([0.5, 0.3, 1.0])
    assert p0[2] == pytest.approx(p1[2])
    assert np.hypot(p0[0], p0[1]) == pytest.approx(np.hypot(p1[0], p1[1]))
    assert paper_arm.joint_names == ("shoulder", "elbow", "base_yaw")


def test_order_conversion_round_trips(catalog_robot):
    """to_pin and to_public are inverse permutations."""
    x = np.arange(catalog_robot.nv, dtype=float) + 1.0
    np.testing.assert_array_equal(catalog_robot.to_public(catalog_robot.to_pin(x)), x)


def test_aba_and_rnea_agree(catalog_robot):
    """RNEA(q, v, ABA(q, v, τ)) = τ at random states, for every catalog robot."""
    m = catalog_robot.model
    d = m.createData()
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = pin.randomConfiguration(m, -np.ones(m.nq) * 3, np.ones(m.nq) * 3)
        v = rng.normal(size=m.nv)
        tau = rng.normal(size=m.nv)
        a = pin.aba(m, d, q, v, tau)
        np.testing.assert_allclose(pin.rnea(m, d, q, v, a), tau, atol=1e-8)


def test_mass_matrix_positive_definite_upright(paper_arm):
    """M(q) is symmetric positive definite at the upright pose, where the yaw inertia is smallest."""
    m = paper_arm.model
    d = m.createData()
    M = pin.crba(m, d, paper_arm.to_pin(np.zeros(3)))
    M = np.triu(M) + np.triu(M, 1).T
    eig = np.linalg.eigvalsh(M)
    assert eig.min() > 0
    # the yaw inertia is the cylinders' m r²/2 about their axes: 0.02² (1.25 + 1 + 0.25) / 2
    assert M[0, 0] == pytest.approx(0.5 * 0.02**2 * (1.25 + 1.0 + 0.25))


def test_every_catalog_robot_loads_and_steps(catalog_robot):
    """Every catalog entry loads, has its end-effector frame and home pose, and a plant step stays finite."""
    plant = Plant(catalog_robot)
    plant.set_servo(5.0, 5.0)
    for _ in range(100):
        plant.step(0.001, np.zeros(catalog_robot.nv), substeps=2)
    assert plant.is_finite()
    assert catalog_robot.model.existFrame(catalog_robot.ee_frame)


def test_unknown_robot_names_the_catalog():
    """An unknown name raises UnknownRobot listing the known ones."""
    with pytest.raises(UnknownRobot, match="paper-arm"):
        load_robot("nope")


def test_plant_free_fall_matches_aba(paper_arm):
    """Without servo, one tiny plant step moves v by h·ABA(q, v, τ) (the integrator uses Pinocchio's ABA)."""
    plant = Plant(paper_arm, [0.3, 0.4, 0.5])
    tau = np.array([0.1, -0.2, 0.05])
    a = plant.forward_dynamics(plant.q, plant.v, tau)
    plant.step(1e-6, tau)
    np.testing.assert_allclose(plant.v, 1e-6 * a, rtol=1e-9)


def test_base_acceleration_is_apparent_gravity(paper_arm):
    """A base falling at g (a_base = g) leaves the arm weightless: at rest it stays at rest."""
    plant = Plant(paper_arm, [0.3, 0.4, 0.5])
    plant.set_base_acceleration(np.array([0.0, 0.0, -9.81]))
    for _ in range(100):
        plant.step(0.001, np.zeros(3))
    np.testing.assert_allclose(plant.v, 0.0, atol=1e-12)


def test_implicit_damping_is_stable_where_the_inertia_vanishes(paper_arm):
    """At the upright pose the servo damping pole is ~1e4 rad/s; the plant step stays stable at h = 1 ms."""
    plant = Plant(paper_arm, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    plant.set_servo(0.0, 5.0)
    for _ in range(20):
        plant.step(0.001, np.zeros(3), substeps=1)
    assert abs(plant.v[2]) < 1e-3


def test_plant_converges_with_substeps(paper_arm):
    """The plant's first-order scheme converges: halving h halves the error against a fine run."""
    def final(sub):
        p = Plant(paper_arm, [0.3, 0.5, 0.2])
        p.set_servo(5.0, 5.0)
        for _ in range(200):
            p.step(0.001, np.array([0.5, 0.1, 0.0]), substeps=sub)
        return p.q
    ref = final(64)
    e1 = np.linalg.norm(final(1) - ref)
    e2 = np.linalg.norm(final(2) - ref)
    assert e2 < 0.6 * e1


def test_vector_length_is_checked(paper_arm):
    """A joint vector of the wrong length is a DimensionError naming both lengths."""
    with pytest.raises(DimensionError, match="expected 3 values, got 2"):
        Plant(paper_arm, [0.0, 0.0])


def _paper_entry(**changes):
    from robots.model import load_catalog

    entry = dict(load_catalog()["paper-arm"])
    entry.update(changes)
    return entry


def test_link_radius_sets_the_upright_yaw_inertia():
    """A catalog variant with radius 0.03 m has yaw inertia 0.03² (m1 + m2 + m3) / 2 at the upright pose."""
    from robots.model import robot_from_entry

    robot = robot_from_entry("thick", _paper_entry(link_radius=0.03))
    M = pin.crba(robot.model, robot.model.createData(), robot.to_pin(np.zeros(3)))
    assert M[0, 0] == pytest.approx(0.5 * 0.03**2 * 2.5)


def test_armature_enters_the_mass_matrix_and_aba():
    """Rotor inertia adds to M's diagonal, and ABA solves (M + diag(armature)) q̈ = τ − b."""
    from robots.model import robot_from_entry

    robot = robot_from_entry("geared", _paper_entry(armature=[0.01, 0.02, 0.03]))
    m, d = robot.model, robot.model.createData()
    q = robot.to_pin(np.array([0.3, 0.6, 0.1]))
    M = pin.crba(m, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    base = robot_from_entry("plain", _paper_entry())
    M0 = pin.crba(base.model, base.model.createData(), q)
    M0 = np.triu(M0) + np.triu(M0, 1).T
    np.testing.assert_allclose(np.diag(M - M0), robot.to_pin(np.array([0.01, 0.02, 0.03])), atol=1e-12)
    tau = np.array([0.1, 0.2, -0.1])
    z = np.zeros(3)
    a = pin.aba(m, d, q, z, tau)
    np.testing.assert_allclose(M @ a, tau - pin.rnea(m, d, q, z, z), atol=1e-10)


def test_viscous_friction_damps_the_plant_exactly_as_the_implicit_step_says():
    """Spinning the upright arm about the yaw axis with friction b: v⁺ = v I / (I + h b) each step."""
    from robots.model import robot_from_entry

    robot = robot_from_entry("sticky", _paper_entry(friction=0.01))
    plant = Plant(robot, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    inertia = 0.5 * 0.02**2 * 2.5
    for _ in range(10):
        plant.step(0.001, np.zeros(3))
    assert plant.v[2] == pytest.approx((inertia / (inertia + 0.001 * 0.01)) ** 10, rel=1e-9)
