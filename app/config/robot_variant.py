"""Robot variants: ``robot: NAME`` or ``robot: {name: NAME, payload: ..., link_radius: ..., armature: ..., friction: ...}``.

The scenario keeps the catalog name in ``Scenario.robot`` (what every caller reads) and the
changes in ``Scenario.robot_variant``; the YAML and ``--set`` keys are ``robot.name``,
``robot.payload`` and so on. ``as_mapping`` turns ``robot: NAME`` into ``{name: NAME}`` before
``--set robot.payload=...`` is applied; ``split`` turns the mapping into the two fields before the
strict build. Per-joint lists are checked against the robot's joint count when it is loaded
(``app.sim.build.load_scenario_robot``).
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass

from app.errors import quoted

from .strict_yaml import Invalid, JointSpec, build, finite, joint_spec

PAPER_ROBOT = "paper-arm"
FIELD = "robot_variant"  # the Scenario field; never a key of a file


@dataclass(frozen=True)
class RobotVariant:
    """Changes to a catalog robot; ``None`` / "catalog" keep the catalog's value."""

    payload: typing.Optional[float] = None  # [kg] the paper arm's tip mass (its default 1.25 kg)
    link_radius: typing.Optional[float] = None  # [m] the paper arm's cylinders (catalog 0.02 m)
    armature: JointSpec = "catalog"  # [kg m²] rotor inertia: one number or one per joint
    friction: JointSpec = "catalog"  # [N m s/rad] viscous friction: one number or one per joint

    def __post_init__(self):
        if self.payload is not None:
            finite("robot.payload", self.payload, minimum=0.0)
        if self.link_radius is not None:
            finite("robot.link_radius", self.link_radius, minimum=0.0, strict=True)
        for name in ("armature", "friction"):
            value = getattr(self, name)
            joint_spec(f"robot.{name}", value, ("catalog",))
            if isinstance(value, list) and min(value) < 0.0:
                raise Invalid(f"robot.{name}", f"expected numbers >= 0, got {quoted(value)}")

    def check_robot(self, robot: str) -> None:
        """Payload and link radius exist only on the paper arm."""
        for name in ("payload", "link_radius"):
            if robot != PAPER_ROBOT and getattr(self, name) is not None:
                raise Invalid(f"robot.{name}", f"only {PAPER_ROBOT} has a {name.replace('_', ' ')}; "
                                               f"got one for {quoted(robot)}")

    def entry(self) -> dict:
        """The catalog entry's keys this variant changes (``robots.load_robot``'s ``variant``)."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is not None and value != "catalog":
                out[f.name] = value
        return out

    def key(self) -> tuple:
        """A hashable form (lists as tuples): runs of one batch share one robot model."""
        return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in self.entry().items()))


_KEYS = ("name",) + tuple(f.name for f in dataclasses.fields(RobotVariant))


def as_mapping(raw: dict) -> dict:
    """``raw`` with ``robot: NAME`` as ``robot: {name: NAME}`` (a shallow copy; others unchanged)."""
    robot = raw.get("robot")
    return {**raw, "robot": {"name": robot}} if isinstance(robot, str) else raw


def split(data: dict) -> dict:
    """``robot: {name, ...}`` as ``robot: name`` and the variant built (keys named ``robot.*``)."""
    if FIELD in data:
        given = data[FIELD]
        key = f"{FIELD}.{next(iter(given))}" if isinstance(given, dict) and given else FIELD
        raise Invalid(key, "unknown key (robot variants are keys of robot: robot.payload, ...)")
    robot = data.get("robot")
    if not isinstance(robot, dict):
        return data
    for key in robot:
        if key not in _KEYS:
            raise Invalid(f"robot.{key}", f"unknown key; allowed here: {', '.join(_KEYS)}")
    name = robot.get("name", PAPER_ROBOT)
    if not isinstance(name, str):
        raise Invalid("robot.name", f"expected a catalog name, got {quoted(name)}")
    variant = build(RobotVariant, {k: v for k, v in robot.items() if k != "name"}, "robot")
    return {**data, "robot": name, FIELD: variant}


def joined(data: dict) -> dict:
    """The inverse of ``split`` for writing a scenario: ``robot: NAME`` when the variant changes
    nothing, else ``robot: {name: NAME, <the changed keys>}``; no ``robot_variant`` key."""
    out = {k: v for k, v in data.items() if k != FIELD}
    variant = data.get(FIELD) or {}
    changed = {k: v for k, v in variant.items() if v is not None and v != "catalog"}
    if changed:
        out["robot"] = {"name": data["robot"], **changed}
    return out
