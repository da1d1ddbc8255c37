"""What a scenario's sections become in a simulation: joint vectors, references, base motion.

Errors here are ``ScenarioError``s naming the key (a joint list of the wrong length for the
chosen robot is only known once the robot is loaded).
"""

from __future__ import annotations

import math

import numpy as np

from app.config import Scenario
from app.errors import ScenarioError, quoted
from controllers import BatchSinusoidReference
from robots import InvalidRobotEntry, Robot, RobotError, load_robot

PAPER_PHASE = (0.0, 0.0, math.pi / 2)  # [rad] q1d = q2d = sin ωt, q3d = cos ωt (Section 4)


def robot_key(scenario: Scenario) -> tuple:
    """What names one robot model: the catalog name and the variant (``robot.payload``, ...)."""
    return (scenario.robot, scenario.robot_variant.key())


def load_scenario_robot(scenario: Scenario, cache: dict | None = None) -> Robot:
    """The scenario's robot built through Pinocchio with its variant; ``cache`` keyed by ``robot_key``.

    A per-joint armature or friction of the wrong length is a ``ScenarioError`` naming the key.
    """
    key = robot_key(scenario)
    if cache is not None and key in cache:
        return cache[key]
    try:
        robot = load_robot(scenario.robot, scenario.robot_variant.entry())
    except InvalidRobotEntry as exc:
        raise ScenarioError("scenario", f"robot.{exc.key}", str(exc).split(": ", 1)[-1]) from None
    if cache is not None:
        cache[key] = robot
    return robot


def resolve_joint_spec(spec, robot: Robot, what: str, reference_q0=None) -> np.ndarray:
    """A joint vector [rad] in public order from a keyword or a list (one number: every joint)."""
    if isinstance(spec, str):
        if spec == "zero":
            return np.zeros(robot.nv)
        if spec == "home":
            return np.array(robot.home)
        if spec == "reference":
            return np.array(reference_q0)
        if spec == "paper":
            out = np.zeros(robot.nv)
            out[: min(3, robot.nv)] = PAPER_PHASE[: min(3, robot.nv)]
            return out
    arr = np.asarray(spec, dtype=float)
    if arr.size == 1:
        return np.full(robot.nv, float(arr[0]))
    try:
        return robot.check_vector(arr, what)
    except RobotError:
        raise ScenarioError("scenario", what, f"expected 1 or {robot.nv} numbers for {robot.name}, "
                                              f"got {arr.size}") from None


def batch_reference(scenarios: list[Scenario], robot: Robot, q0: np.ndarray) -> BatchSinusoidReference:
    """The step (qd ≡ q0 + α) or sinusoid reference of each trajectory-tracking scenario, as one."""
    B, n = len(scenarios), robot.nv
    offset, amplitude, omega, phase = np.zeros((B, n)), np.zeros((B, n)), np.zeros(B), np.zeros((B, n))
    for k, sc in enumerate(scenarios):
        ref = sc.reference
        if ref.type == "step":
            offset[k] = q0[k] + ref.alpha
        elif ref.type == "sinusoid":
            offset[k] = resolve_joint_spec(ref.offset, robot, "reference.offset")
            amplitude[k] = ref.amplitude
            omega[k] = ref.omega
            phase[k] = resolve_joint_spec(ref.phase, robot, "reference.phase")
        else:
            raise ScenarioError("scenario", "reference.type", f"{quoted(ref.type)} is not a trajectory-tracking reference")
    return BatchSinusoidReference(offset, amplitude, omega, phase)


def initial_q(scenario: Scenario, robot: Robot) -> np.ndarray:
    """q(0) [rad]: ``initial.q``, where "reference" is qd(0) of the sinusoid (else zero / home)."""
    q_ref0 = None
    if scenario.initial.q == "reference":
        if scenario.reference.type == "sinusoid":
            q_ref0 = batch_reference([scenario], robot, np.zeros((1, robot.nv)))(0.0)[0][0]
        else:
            q_ref0 = np.zeros(robot.nv) if scenario.robot == "paper-arm" else np.array(robot.home)
    return resolve_joint_spec(scenario.initial.q, robot, "initial.q", q_ref0)
