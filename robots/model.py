"""Robot: a Pinocchio model, its visual model and catalog metadata; ``load_robot(name)``.

Public joint vectors are in the robot's public order (for the paper's arm: q1 shoulder, q2 elbow,
q3 base yaw). Pinocchio's internal order may differ; ``to_pin`` / ``to_public`` are the one place
that converts.
"""

from __future__ import annotations

import functools
import importlib.metadata
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

from .errors import DimensionError, InvalidRobotEntry, RobotError, UnknownRobot
from .paper_arm import PAYLOAD_JOINT, PaperArmParameters, build_paper_arm, paper_arm_payload

CATALOG_PATH = Path(__file__).with_name("catalog.yaml")
_ENTRY_KEYS = {"description", "source", "joint_order", "ee_frame", "home", "locked_joints",
               "link_radius", "armature", "friction"}
_REQUIRED = {"source", "ee_frame", "home"}


def example_robot_data_share() -> Path:
    """The ``share`` folder of the installed example-robot-data (6.x ships files, no loader)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:  # pragma: no cover - install problem
        raise RobotError("example-robot-data is not installed (pip install example-robot-data)") from exc
    share = Path(dist.locate_file("cmeel.prefix/share"))
    if not (share / "example-robot-data" / "robots").is_dir():  # pragma: no cover
        raise RobotError(f"example-robot-data robots folder not found under {share}")
    return share


@functools.lru_cache(maxsize=1)
def load_catalog() -> dict[str, dict]:
    """The catalog as {name: entry}, validated for unknown or missing keys."""
    with open(CATALOG_PATH, encoding="utf-8") as f:
        raw = yaml.safe_load(f)
    for name, entry in raw.items():
        unknown = set(entry) - _ENTRY_KEYS
        if unknown:
            raise InvalidRobotEntry(name, sorted(unknown)[0], f"unknown key in {CATALOG_PATH}")
        missing = _REQUIRED - set(entry)
        if missing:
            raise InvalidRobotEntry(name, sorted(missing)[0], f"missing key in {CATALOG_PATH}")
    return raw


def robot_names() -> list[str]:
    return list(load_catalog())


def _per_joint(robot: str, key: str, value, nv: int) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        arr = np.full(nv, float(arr[0]))
    if arr.shape != (nv,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise InvalidRobotEntry(robot, key, f"expected one number >= 0 or {nv} of them, got {value!r}")
    return arr


@dataclass(frozen=True, eq=False)
class Robot:
    """A loaded robot. ``model`` and ``visual_model`` are Pinocchio objects (Pinocchio order)."""

    name: str
    model: pin.Model
    visual_model: pin.GeometryModel
    ee_frame: str
    home: np.ndarray  # [rad] public order
    joint_names: tuple[str, ...]  # public order
    friction: np.ndarray  # [N m s/rad] public order
    description: str = ""
    pin_index: np.ndarray = field(default=None)  # public i -> Pinocchio velocity index
    payload: tuple[int, pin.Inertia] | None = None  # (Pinocchio joint id, its inertia in that joint's frame)

    def __post_init__(self):
        nv = self.model.nv
        if self.model.nq != nv:
            raise RobotError(f"robot {self.name!r}: only nq == nv (revolute/prismatic joints) is supported, "
                             f"got nq={self.model.nq}, nv={nv}")
        if not self.model.existFrame(self.ee_frame):
            raise InvalidRobotEntry(self.name, "ee_frame", f"no frame named {self.ee_frame!r} in the model")
        idx = np.asarray(self.pin_index if self.pin_index is not None else np.arange(nv), dtype=int)
        if sorted(idx.tolist()) != list(range(nv)):
            raise RobotError(f"robot {self.name!r}: joint order is not a permutation of {nv} joints")
        object.__setattr__(self, "pin_index", idx)
        inverse = np.ascontiguousarray(np.argsort(idx), dtype=np.int64)
        inverse.setflags(write=False)
        object.__setattr__(self, "_inverse", inverse)
        object.__setattr__(self, "_identity", bool(np.all(idx == np.arange(nv))))
        home = self.check_vector(self.home, "home")
        home.setflags(write=False)
        object.__setattr__(self, "home", home)
        self.friction.setflags(write=False)
        object.__setattr__(self, "ee_frame_id", self.model.getFrameId(self.ee_frame))

    @property
    def nv(self) -> int:
        return self.model.nv

    def check_vector(self, x, what: str) -> np.ndarray:
        arr = np.array(x, dtype=float).reshape(-1)
        if arr.shape != (self.nv,):
            raise DimensionError(f"{self.name}: {what}", self.nv, arr.size)
        return arr

    # The one place that converts between the public and Pinocchio joint orders. The joint axis is
    # the last one, so a (nv,) vector and a (B, nv) batch of them convert alike (always a copy).
    # (``take`` is the same copy as ``[..., index]`` at a third of its cost on small arrays.)
    @property
    def inverse_index(self) -> np.ndarray:
        """(nv,) int64, read-only: the public index of each Pinocchio joint (``to_pin`` takes it)."""
        return self._inverse

    def to_pin(self, x_public: np.ndarray) -> np.ndarray:
        return np.array(x_public, dtype=float) if self._identity else np.asarray(x_public, dtype=float).take(self._inverse, axis=-1)

    def to_public(self, x_pin: np.ndarray) -> np.ndarray:
        return np.array(x_pin, dtype=float) if self._identity else np.asarray(x_pin, dtype=float).take(self.pin_index, axis=-1)

    def matrix_to_public(self, m_pin: np.ndarray) -> np.ndarray:
        """Reorder a (..., nv) x (nv) matrix's joint columns (and rows when square in joints); a new C-ordered array."""
        if self._identity:
            return np.array(m_pin, order="C")
        return np.asarray(m_pin).take(self.pin_index, axis=-1)

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint position limits [rad], public order."""
        return self.to_public(self.model.lowerPositionLimit), self.to_public(self.model.upperPositionLimit)


def robot_from_entry(name: str, entry: dict) -> Robot:
    """A Robot from one catalog entry (a mapping as in catalog.yaml); ``load_robot`` uses this."""
    source = str(entry["source"])
    if source == "builtin:paper-arm":
        radius = float(entry.get("link_radius", PaperArmParameters.link_radius))
        payload = float(entry.get("payload", PaperArmParameters.me))  # [kg] the tip mass (a variant's)
        params = PaperArmParameters(link_radius=radius, me=payload)
        model, visual = build_paper_arm(params)
        payload_part = (model.getJointId(PAYLOAD_JOINT), paper_arm_payload(params))
    elif source.startswith("urdf:"):
        for key in ("link_radius", "payload"):
            if key in entry:
                raise InvalidRobotEntry(name, key, f"only builtin:paper-arm has a {key.replace('_', ' ')}")
        payload_part = None
        share = example_robot_data_share()
        urdf = share / "example-robot-data" / "robots" / source[len("urdf:"):]
        if not urdf.is_file():
            raise InvalidRobotEntry(name, "source", f"no URDF at {urdf}")
        model, _collision, visual = pin.buildModelsFromUrdf(str(urdf), package_dirs=[str(share)])
        locked = entry.get("locked_joints") or {}
        if locked:
            q_ref = pin.neutral(model)
            ids = []
            for jname, value in locked.items():
                if not model.existJointName(jname):
                    raise InvalidRobotEntry(name, "locked_joints", f"no joint named {jname!r}")
                jid = model.getJointId(jname)
                q_ref[model.joints[jid].idx_q] = float(value)
                ids.append(jid)
            model, visual = pin.buildReducedModel(model, visual, ids, q_ref)
    else:
        raise InvalidRobotEntry(name, "source", f"expected builtin:paper-arm or urdf:<path>, got {source!r}")

    names = [model.names[i] for i in range(1, model.njoints)]
    order = entry.get("joint_order") or names
    for j in order:
        if not model.existJointName(j):
            raise InvalidRobotEntry(name, "joint_order", f"no joint named {j!r}; joints are {names}")
    pin_index = np.array([model.joints[model.getJointId(j)].idx_v for j in order], dtype=int)
    armature_public = _per_joint(name, "armature", entry.get("armature", 0.0), model.nv)
    friction = _per_joint(name, "friction", entry.get("friction", 0.0), model.nv)
    armature_pin = np.empty(model.nv)
    armature_pin[pin_index] = armature_public
    model.armature = armature_pin
    return Robot(name=name, model=model, visual_model=visual, ee_frame=str(entry["ee_frame"]),
                 home=np.asarray(entry["home"], dtype=float), joint_names=tuple(order), friction=friction,
                 description=str(entry.get("description", "")), pin_index=pin_index, payload=payload_part)


def load_robot(name: str, variant: dict | None = None) -> Robot:
    """Load a catalog robot by name (never by a path: the dashboard passes browser values here).

    ``variant``: entry keys that replace the catalog's (payload, link_radius, armature, friction).
    """
    catalog = load_catalog()
    if name not in catalog:
        raise UnknownRobot(name, list(catalog))
    entry = catalog[name] if not variant else {**catalog[name], **variant}
    return robot_from_entry(name, entry)
