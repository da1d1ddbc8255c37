"""What a scenario's sections become in a simulation: joint vectors, references, base motion.

Errors here are ``ScenarioError``s naming the key (a joint list of the wrong length for the
chosen robot is only known once the robot is loaded).
"""

from __future__ import annotations

import math

import numpy as np

from app.config import Scenario
from app.errors import ScenarioError, quoted
from controllers import ConstantReference, SinusoidReference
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


def tracking_reference(scenario: Scenario, robot: Robot, q0: np.ndarray):
    """The step (qd ≡ q0 + α) or sinusoid reference of a trajectory-tracking scenario."""
    ref = scenario.reference
    if ref.type == "step":
        return ConstantReference(q0 + ref.alpha)
    if ref.type == "sinusoid":
        return SinusoidReference(resolve_joint_spec(ref.offset, robot, "reference.offset"), ref.amplitude,
                                 ref.omega, resolve_joint_spec(ref.phase, robot, "reference.phase"))
    raise ScenarioError("scenario", "reference.type", f"{quoted(ref.type)} is not a trajectory-tracking reference")


def initial_q(scenario: Scenario, robot: Robot) -> np.ndarray:
    """q(0) [rad]: ``initial.q``, where "reference" is qd(0) of the sinusoid (else zero / home)."""
    q_ref0 = None
    if scenario.initial.q == "reference":
        if scenario.reference.type == "sinusoid":
            q_ref0 = tracking_reference(scenario, robot, np.zeros(robot.nv))(0.0)[0]
        else:
            q_ref0 = np.zeros(robot.nv) if scenario.robot == "paper-arm" else np.array(robot.home)
    return resolve_joint_spec(scenario.initial.q, robot, "initial.q", q_ref0)


def base_acceleration(spec, t: float) -> np.ndarray:
    """Eq. 30: a_world_base = A (sin ωt, cos ωt, cos ωt) [m/s²]."""
    s, c = math.sin(spec.omega * t), math.cos(spec.omega * t)
    return spec.amplitude * np.array([s, c, c])
