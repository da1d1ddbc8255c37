"""Scenario: frozen dataclasses loaded from YAML with ``yaml.safe_load``, strictly.

An unknown key, a missing required key or a value of the wrong kind is a ``ScenarioError``
naming the file (or ``--set``) and the dotted key (the mechanics are in ``strict_yaml``).
``--set a.b=value`` overrides are applied to the raw mapping before validation, so they are
checked exactly like the file.
"""

import dataclasses
import typing
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from controllers import CONTROLLER_TYPES, REGRESSORS, L1Config
from robots import robot_names

from .errors import ScenarioError, UnknownScenario
from .strict_yaml import Invalid as _Invalid
from .strict_yaml import JointSpec, apply_overrides, build
from .strict_yaml import choice as _choice
from .strict_yaml import finite as _finite
from .strict_yaml import joint_spec as _joint_spec

SCENARIO_DIR = Path(__file__).with_name("scenarios")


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
        _choice("reference.type", self.type, ("step", "sinusoid", "switching-task"))
        _finite("reference.alpha", self.alpha)
        _joint_spec("reference.offset", self.offset, ("zero", "home"))
        _finite("reference.amplitude", self.amplitude)
        _finite("reference.omega", self.omega, minimum=0.0)
        _joint_spec("reference.phase", self.phase, ("paper",))


@dataclass(frozen=True)
class ControllerSpec:
    """The controller section: its type plus every L1Config field, with L1Config's defaults."""

    type: str = "l1"
    gamma: float = L1Config.gamma
    omega_c: float = L1Config.omega_c
    zeta: float = L1Config.zeta
    a_m: float = L1Config.a_m
    lam: float = L1Config.lam
    theta_bound: float = L1Config.theta_bound
    sigma_bound: float = L1Config.sigma_bound
    projection_epsilon: float = L1Config.projection_epsilon
    regressor: str = L1Config.regressor
    k_sp: typing.Optional[float] = L1Config.k_sp

    def __post_init__(self):
        _choice("controller.type", self.type, CONTROLLER_TYPES)
        _choice("controller.regressor", self.regressor, REGRESSORS)
        self.l1_config()  # raises InvalidParameter with the key's name

    def l1_config(self) -> L1Config:
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(L1Config)}
        return L1Config(**values)


@dataclass(frozen=True)
class DelaySpec:
    seconds: float = 0.0  # [s] actuator delay
    applies_to: str = "adaptive"  # adaptive (u only; A_m r at once) | total (u_T)
    in_predictor: bool = False  # feed the predictor the delayed u too (the paper's remedy)

    def __post_init__(self):
        _finite("delay.seconds", self.seconds, minimum=0.0)
        _choice("delay.applies_to", self.applies_to, ("adaptive", "total"))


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
            raise _Invalid("switching.hysteresis", f"expected a fraction in [0, 1), got {self.hysteresis!r}")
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
            raise _Invalid("wrist.position", f"expected 3 coordinates [m], got {self.position!r}")
        _finite("wrist.move_from", self.move_from, minimum=0.0)
        _finite("wrist.move_until", self.move_until, minimum=0.0)
        if self.move_until < self.move_from:
            raise _Invalid("wrist.move_until", f"expected >= wrist.move_from ({self.move_from:g}), got {self.move_until!r}")


@dataclass(frozen=True)
class SimSpec:
    dt: float = 0.001  # [s] control period
    substeps: int = 2  # plant sub-steps per control period
    divergence_bound: float = 3.0  # [rad] |q − qd|∞ beyond this ends the run as diverged

    def __post_init__(self):
        _finite("sim.dt", self.dt, minimum=0.0, strict=True)
        if self.dt > 0.01:
            raise _Invalid("sim.dt", f"expected a control period <= 0.01 s, got {self.dt!r}")
        if not 1 <= self.substeps <= 1000:
            raise _Invalid("sim.substeps", f"expected an integer in 1..1000, got {self.substeps!r}")
        _finite("sim.divergence_bound", self.divergence_bound, minimum=0.0, strict=True)


@dataclass(frozen=True)
class Scenario:
    name: str
    duration: float  # [s]
    reference: ReferenceSpec
    description: str = ""
    robot: str = "paper-arm"
    seed: int = 0
    initial: InitialState = field(default_factory=InitialState)
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    delay: DelaySpec = field(default_factory=DelaySpec)
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    base_motion: BaseMotionSpec = field(default_factory=BaseMotionSpec)
    interaction: InteractionSpec = field(default_factory=InteractionSpec)
    command: CommandSpec = field(default_factory=CommandSpec)
    switching: SwitchingSpec = field(default_factory=SwitchingSpec)
    wrist: WristSpec = field(default_factory=WristSpec)
    sim: SimSpec = field(default_factory=SimSpec)

    def __post_init__(self):
        _finite("duration", self.duration, minimum=0.0, strict=True)
        known = robot_names()
        if self.robot not in known:
            raise _Invalid("robot", f"unknown robot {self.robot!r}; the catalog has: {', '.join(known)}")
        if self.seed < 0:
            raise _Invalid("seed", f"expected an integer >= 0, got {self.seed!r}")

    def replace(self, **sections) -> "Scenario":
        return dataclasses.replace(self, **sections)


def builtin_names() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def scenario_source(name_or_path: str) -> Path:
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise UnknownScenario(name_or_path, builtin_names())
        return path
    candidate = SCENARIO_DIR / f"{name_or_path}.yaml"
    if not candidate.is_file():
        raise UnknownScenario(name_or_path, builtin_names())
    return candidate


def read_raw(path: Path) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            raw = yaml.safe_load(f)
    except yaml.YAMLError as exc:
        raise ScenarioError(str(path), "<file>", f"not valid YAML: {exc}".splitlines()[0]) from None
    if not isinstance(raw, dict):
        raise ScenarioError(str(path), "<top>", "expected a mapping of keys")
    return raw


def scenario_from_dict(raw: dict, source: str, overrides: list[str] | None = None) -> Scenario:
    data = raw
    if overrides:
        data = apply_overrides(raw, overrides)
        try:
            build(Scenario, data)
        except _Invalid as exc:
            in_override = any(t.split("=", 1)[0].strip() == exc.key or exc.key.startswith(t.split("=", 1)[0].strip())
                              for t in overrides)
            raise ScenarioError("--set" if in_override else source, exc.key, exc.message) from None
    try:
        return build(Scenario, data)
    except _Invalid as exc:
        raise ScenarioError(source, exc.key, exc.message) from None


def load_scenario(name_or_path: str, overrides: list[str] | None = None) -> Scenario:
    """A built-in scenario by name, or a YAML file; overrides are 'dotted.key=value' strings."""
    path = scenario_source(name_or_path)
    return scenario_from_dict(read_raw(path), str(path), overrides)
