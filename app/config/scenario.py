"""Scenario: a frozen dataclass of sections, loaded from YAML with ``yaml.safe_load``, strictly.

An unknown key, a missing required key or a value of the wrong kind is a ``ScenarioError``
naming the file (or ``--set``) and the dotted key (the mechanics are in ``strict_yaml``).
``--set a.b=value`` overrides are applied to the raw mapping before validation, so they are
checked exactly like the file.
"""

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from app.errors import ScenarioError, UnknownScenario, quoted
from robots import robot_names

from . import robot_variant as _variant
from .robot_variant import RobotVariant
from .safe_yaml import read_yaml_file
from .sections import (BaseMotionSpec, CommandSpec, ControllerSpec, DelaySpec, InitialState, InteractionSpec,
                       NoiseSpec, ReferenceSpec, SimSpec, SwitchingSpec, WristSpec)
from .strict_yaml import Invalid as _Invalid
from .strict_yaml import Override, apply_overrides, build, override_pair
from .strict_yaml import finite as _finite

SCENARIO_DIR = Path(__file__).with_name("scenarios")
SEED_MAX = 2**64 - 1  # numpy's SeedSequence takes any integer >= 0; the project promises this range


@dataclass(frozen=True)
class Scenario:
    name: str
    duration: float  # [s]
    reference: ReferenceSpec
    description: str = ""
    robot: str = "paper-arm"  # the catalog name; YAML: robot: NAME or robot: {name: NAME, payload: ...}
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
    robot_variant: RobotVariant = field(default_factory=RobotVariant)  # robot.payload, ... (robot_variant.py)

    def __post_init__(self):
        _finite("duration", self.duration, minimum=0.0, strict=True)
        known = robot_names()
        if self.robot not in known:
            raise _Invalid("robot", f"unknown robot {quoted(self.robot)}; the catalog has: {', '.join(known)}")
        self.robot_variant.check_robot(self.robot)
        if not 0 <= self.seed <= SEED_MAX:
            raise _Invalid("seed", f"expected an integer in [0, 2**64 - 1], got {quoted(self.seed)}")
        if int(round(self.duration / self.sim.dt)) < 1:
            raise _Invalid("duration", f"expected at least one control period (dt = {self.sim.dt:g} s), "
                                       f"got {quoted(self.duration)} s")
        if self.delay.seconds > self.duration:
            raise _Invalid("delay.seconds", f"expected a delay no longer than the run ({self.duration:g} s), "
                                            f"got {quoted(self.delay.seconds)} s")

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
    raw = read_yaml_file(path)
    if not isinstance(raw, dict):
        raise ScenarioError(str(path), "<top>", "expected a mapping of keys")
    return raw


def _build(data: dict) -> Scenario:
    return build(Scenario, _variant.split(data))


def with_overrides(raw: dict, overrides: list[Override]) -> dict:
    """The scenario mapping ``raw`` with ``overrides`` applied, one at a time (``--set robot=ur5 --set
    robot.armature=0.1`` makes robot a section again); not yet validated."""
    data = _variant.as_mapping(raw)
    for item in overrides:
        data = _variant.as_mapping(apply_overrides(data, [item]))
    return data


def scenario_from_dict(raw: dict, source: str, overrides: list[Override] | None = None) -> Scenario:
    """The scenario of mapping ``raw`` with ``overrides`` (text or (key, value) pairs), built once; an error
    names ``--set`` when its key is an override's, else ``source``."""
    data = with_overrides(raw, overrides or [])
    try:
        return _build(data)
    except _Invalid as exc:
        raise as_scenario_error(exc, source, overrides or []) from None


def as_scenario_error(exc: _Invalid, source: str, overrides: list[Override]) -> ScenarioError:
    """The loader's refusal as a ``ScenarioError`` naming ``--set`` when its key is an override's, else ``source``."""
    keys = [override_pair(item)[0].strip() for item in overrides]
    in_override = any(k == exc.key or exc.key.startswith(k) for k in keys)
    return ScenarioError("--set" if in_override else source, exc.key, exc.message)


def load_scenario(name_or_path: str, overrides: list[str] | None = None) -> Scenario:
    """A built-in scenario by name, or a YAML file; overrides are 'dotted.key=value' strings."""
    path = scenario_source(name_or_path)
    return scenario_from_dict(read_raw(path), str(path), overrides)
