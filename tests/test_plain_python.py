"""The plain-Python reference of the paper's sinusoid (app/commands/bench_plain_python.py, bench only)
as an oracle: its closed-form arm dynamics are Pinocchio's, and the project's run converges to it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from app.analysis.summary import summarize
from app.config import load_scenario
from app.commands.bench_plain_python import PaperArmDynamics, plain_python_sinusoid
from app.sim import run_scenario
from robots import load_robot


def test_plain_python_arm_dynamics_equal_pinocchio_aba():
    """The reference's closed-form q̈ (Lagrange, from the paper's geometry and masses) equals pin.aba
    of the project's model at random states and torques, to rounding."""
    robot, arm = load_robot("paper-arm"), PaperArmDynamics()
    data = robot.model.createData()
    rng = np.random.default_rng(3)
    for _ in range(50):
        q, v, tau = rng.normal(0.0, 1.5, (3, 3))
        expected = robot.to_public(pin.aba(robot.model, data, robot.to_pin(q), robot.to_pin(v), robot.to_pin(tau)))
        np.testing.assert_allclose(arm.acceleration(*q, *v, *tau), expected, rtol=1e-11, atol=1e-11)


def test_project_run_converges_at_first_order_to_the_plain_python_reference():
    """The project's sinusoid metrics (per-joint RMS error, max |u|) approach the RK4 reference's as
    the plant's sub-step shrinks, at first order (4x the sub-steps: about 4x closer), and at 32
    sub-steps agree within 0.1 %: the same model and law, written twice, independently."""
    sc = dataclasses.replace(load_scenario("sinusoid"), duration=1.0)
    ref = plain_python_sinusoid(sc)["metrics"]
    ref = np.array(ref["rms_error"] + ref["max_abs_u"])
    errors = []
    for substeps in (2, 8, 32):
        s = summarize(run_scenario(dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, substeps=substeps))))
        errors.append(float(np.max(np.abs(np.array(s["rms_error"] + s["max_abs_u"]) - ref) / np.abs(ref))))
    assert errors[1] < 0.35 * errors[0] and errors[2] < 0.35 * errors[1], errors
    assert errors[2] < 1e-3, errors
