"""The sections of a scenario: frozen dataclasses validated in ``__post_init__``.

Each raises ``Invalid`` (from ``strict_yaml``) naming its dotted key; the loader adds the source.
The option lists (``REFERENCE_TYPES``, ``DELAY_TARGETS``, the controller types) are defined here
once: the dashboard offers exactly these.
"""

import dataclasses
import typing
from dataclasses import dataclass

from app.errors import quoted
from controllers import CONTROLLER_TYPES, REGRESSORS, ControllerConfig

from .strict_yaml import Invalid as _Invalid
from .strict_yaml import JointSpec
from .strict_yaml import choice as _choice
from .strict_yaml import finite as _finite
from .strict_yaml import joint_spec as _joint_spec

REFERENCE_TYPES = ("step", "sinusoid", "switching-task")
DELAY_TARGETS = ("adaptive", "total")  # what the actuator delay acts on: u alone, or u_T


@dataclass(frozen=True)
class InitialState:
    q: JointSpec = "reference"  # zero | home | reference (qd(0)) | [rad, ...]
    v: JointSpec = "zero"  # zero | [rad/s, ...]

    def __post_init__(self):
        _joint_spec("initial.q", self.q, ("zero", "home", "reference"))
        _joint_spec("initial.v", self.v, ("zero",))


@dataclass(frozen=True)
class ReferenceSpec:
    type: str = "sinusoid"  # step | sinusoid | switching-task
    alpha: float = 1.0  # [rad] step size (step: qd = q(0) + alpha)
    offset: JointSpec = "zero"  # sinusoid: zero | home | [rad]
    amplitude: float = 1.0  # [rad]
    omega: float = 2.0 / 3.0  # [rad/s]
    phase: JointSpec = "paper"  # paper (0, 0, π/2, then 0) | [rad]

    def __post_init__(self):
        _choice("reference.type", self.type, REFERENCE_TYPES)
        _finite("reference.alpha", self.alpha)
        _joint_spec("reference.offset", self.offset, ("zero", "home"))
        _finite("reference.amplitude", self.amplitude)
        _finite("reference.omega", self.omega, minimum=0.0)
        _joint_spec("reference.phase", self.phase, ("paper",))


@dataclass(frozen=True)
class ControllerSpec(ControllerConfig):
    """The controller section: ``type`` plus every ``ControllerConfig`` field (inherited: one source of
    names, types, defaults and validation)."""

    type: str = "l1"

    def __post_init__(self):
        _choice("controller.type", self.type, CONTROLLER_TYPES)
        _choice("controller.regressor", self.regressor, REGRESSORS)
        super().__post_init__()  # raises InvalidParameter with the key's name

    def controller_config(self) -> ControllerConfig:
        """The controller's parameters alone (without ``type``)."""
        return ControllerConfig(**{f.name: getattr(self, f.name) for f in dataclasses.fields(ControllerConfig)})


@dataclass(frozen=True)
class DelaySpec:
    seconds: float = 0.0  # [s] actuator delay
    applies_to: str = "adaptive"  # adaptive (u only; A_m r at once) | total (u_T)
    in_predictor: bool = False  # feed the predictor the delayed u too (the paper's remedy)

    def __post_init__(self):
        _finite("delay.seconds", self.seconds, minimum=0.0)
        _choice("delay.applies_to", self.applies_to, DELAY_TARGETS)


@dataclass(frozen=True)
class NoiseSpec:
    velocity: float = 0.0  # [rad/s] uniform in ±velocity on measured q̇
    hold: float = 0.01  # [s] sample-and-hold time of the noise

    def __post_init__(self):
        _finite("noise.velocity", self.velocity, minimum=0.0)
        _finite("noise.hold", self.hold, minimum=0.0, strict=True)


@dataclass(frozen=True)
class BaseMotionSpec:
    enabled: bool = False
    amplitude: float = 0.8  # [m/s²] eq. 30: (A sin ωt, A cos ωt, A cos ωt)
    omega: float = 20.0  # [rad/s]

    def __post_init__(self):
        _finite("base_motion.amplitude", self.amplitude, minimum=0.0)
        _finite("base_motion.omega", self.omega, minimum=0.0)


@dataclass(frozen=True)
class InteractionSpec:
    """The force sensor between end effector and wrist: F = k_s (p_wrist − p_ee)."""

    stiffness: float = 5.0  # k_s [N/m]
    attach_at: typing.Optional[float] = None  # [s] wrist attached (force acts) from then; None: never

    def __post_init__(self):
        _finite("interaction.stiffness", self.stiffness, minimum=0.0, strict=True)
        if self.attach_at is not None:
            _finite("interaction.attach_at", self.attach_at, minimum=0.0)


@dataclass(frozen=True)
class CommandSpec:
    """Command following (eq. 35) and its sensing."""

    sensor_bandwidth: float = 100.0  # [rad/s] first-order filters on measured q and F
    psi: float = 5.0  # Ψ = psi I [1/s]
    ik_damping: float = 0.02  # damped-least-squares λ [m]
    nullspace_gain: float = 1.0  # [1/s] pull toward home for arms with more than 3 joints
    max_joint_speed: float = 4.0  # [rad/s] cap on |q̇d|∞ (keeps qd sane for a wild drag)

    def __post_init__(self):
        _finite("command.sensor_bandwidth", self.sensor_bandwidth, minimum=0.0, strict=True)
        _finite("command.psi", self.psi, minimum=0.0, strict=True)
        _finite("command.ik_damping", self.ik_damping, minimum=0.0, strict=True)
        _finite("command.nullspace_gain", self.nullspace_gain, minimum=0.0)
        _finite("command.max_joint_speed", self.max_joint_speed, minimum=0.0, strict=True)


@dataclass(frozen=True)
class SwitchingSpec:
    start: float = 0.0  # [s] the supervisor takes over (static positioning) at this time (switching-task)
    f_cr: float = 0.05  # [N]
    v_cr: float = 0.05  # [m/s]
    hysteresis: float = 0.0  # fraction: leave follow below (1 − h) × threshold
    min_dwell: float = 0.0  # [s] minimum time in a mode before switching again

    def __post_init__(self):
        _finite("switching.start", self.start, minimum=0.0)
        _finite("switching.f_cr", self.f_cr, minimum=0.0)
        _finite("switching.v_cr", self.v_cr, minimum=0.0)
        _finite("switching.hysteresis", self.hysteresis, minimum=0.0)
        if self.hysteresis >= 1.0:
            raise _Invalid("switching.hysteresis", f"expected a fraction in [0, 1), got {quoted(self.hysteresis)}")
        _finite("switching.min_dwell", self.min_dwell, minimum=0.0)


@dataclass(frozen=True)
class WristSpec:
    """Where the user's wrist is (world frame, the shoulder at the origin for the paper arm)."""

    path: str = "fixed"  # eq37 (the paper's, absolute time) | fixed
    position: JointSpec = "ee"  # fixed: ee (the end effector's initial position) | [x, y, z] m
    move_from: float = 6.5  # [s] eq37: rests at p(move_from) before
    move_until: float = 22.0  # [s] eq37: rests at p(move_until) after

    def __post_init__(self):
        _choice("wrist.path", self.path, ("eq37", "fixed"))
        _joint_spec("wrist.position", self.position, ("ee",))
        if isinstance(self.position, list) and len(self.position) != 3:
            raise _Invalid("wrist.position", f"expected 3 coordinates [m], got {quoted(self.position)}")
        _finite("wrist.move_from", self.move_from, minimum=0.0)
        _finite("wrist.move_until", self.move_until, minimum=0.0)
        if self.move_until < self.move_from:
            raise _Invalid("wrist.move_until", f"expected >= wrist.move_from ({self.move_from:g}), got {quoted(self.move_until)}")


@dataclass(frozen=True)
class SimSpec:
    dt: float = 0.001  # [s] control period
    substeps: int = 2  # plant sub-steps per control period
    divergence_bound: float = 3.0  # [rad] |q − qd|∞ beyond this ends the run as diverged

    def __post_init__(self):
        _finite("sim.dt", self.dt, minimum=0.0, strict=True)
        if self.dt > 0.01:
            raise _Invalid("sim.dt", f"expected a control period <= 0.01 s, got {quoted(self.dt)}")
        if not 1 <= self.substeps <= 1000:
            raise _Invalid("sim.substeps", f"expected an integer in 1..1000, got {quoted(self.substeps)}")
        _finite("sim.divergence_bound", self.divergence_bound, minimum=0.0, strict=True)
