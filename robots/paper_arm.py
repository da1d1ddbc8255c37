"""The paper's 3-DOF pick-and-place arm (Nguyen & Dankowicz 2014, Section 3.8, Fig. 2).

Built programmatically as a Pinocchio model with visual geometry. Chain (Pinocchio's order):
yaw joint of the base column (the paper's q3, about world z) -> shoulder (q1, pitch about the
column's y axis, measured from the vertical) -> elbow (q2, same axis). The world origin is at the
shoulder, so the end-effector frame ``ee`` is exactly eq. 32:

    x = (L1 s1 + L2 s12) c3,  y = (L1 s1 + L2 s12) s3,  z = L1 c1 + L2 c12.

Links are uniform solid cylinders of radius ``link_radius`` [m] along their own axis, mass at
mid-length; the payload is a point mass at the tip of link 2. With slender rods the yaw inertia
vanishes at the upright pose (M(q) singular), hence the finite radius.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import RobotError

#: Pinocchio joint names in the paper's order (q1 shoulder, q2 elbow, q3 base yaw).
PAPER_JOINT_ORDER = ("shoulder", "elbow", "base_yaw")
PAYLOAD_JOINT = "elbow"  # the joint whose body carries the payload


@dataclass(frozen=True)
class PaperArmParameters:
    """Geometry and masses of Section 3.8 (SI units)."""

    L1: float = 0.25  # [m] upper arm
    L2: float = 0.2  # [m] forearm
    L3: float = 0.1  # [m] base column
    m1: float = 1.25  # [kg]
    m2: float = 1.0  # [kg]
    m3: float = 0.25  # [kg]
    me: float = 1.25  # [kg] payload at the tip
    link_radius: float = 0.02  # [m]
    g: float = 9.81  # [m/s^2] along -z

    def __post_init__(self):
        for name in ("L1", "L2", "L3", "m1", "m2", "m3", "link_radius", "g"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0.0:
                raise RobotError(f"paper arm: {name} must be a positive number, got {value!r}")
        if not np.isfinite(self.me) or self.me < 0.0:
            raise RobotError(f"paper arm: me must be >= 0, got {self.me!r}")


def _cylinder_inertia(mass: float, length: float, radius: float) -> pin.Inertia:
    """Uniform solid cylinder along +z of its joint frame, starting at the joint."""
    i_xx = mass * (3.0 * radius**2 + length**2) / 12.0
    i_zz = 0.5 * mass * radius**2
    com = np.array([0.0, 0.0, 0.5 * length])
    return pin.Inertia(mass, com, np.diag([i_xx, i_xx, i_zz]))


def paper_arm_payload(params: PaperArmParameters | None = None) -> pin.Inertia:
    """The payload: a point mass ``me`` at the tip of link 2, in the elbow joint's frame
    (``PAYLOAD_JOINT``). ``build_paper_arm`` adds it to link 2's inertia."""
    p = params or PaperArmParameters()
    return pin.Inertia(p.me, np.array([0.0, 0.0, p.L2]), np.zeros((3, 3)))


def build_paper_arm(params: PaperArmParameters | None = None) -> tuple[pin.Model, pin.GeometryModel]:
    """Return (model, visual_model) of the paper's arm; joint order is Pinocchio's (yaw first)."""
    import coal  # Pinocchio's collision library; shapes for the visual model

    p = params or PaperArmParameters()
    model = pin.Model()
    model.name = "paper-arm"
    model.gravity.linear = np.array([0.0, 0.0, -p.g])
    visual = pin.GeometryModel()

    # Base column: yaw joint L3 below the shoulder (world origin at the shoulder, as in eq. 32).
    j_yaw = model.addJoint(0, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([0.0, 0.0, -p.L3])), "base_yaw")
    model.appendBodyToJoint(j_yaw, _cylinder_inertia(p.m3, p.L3, p.link_radius), pin.SE3.Identity())
    f_yaw = model.addJointFrame(j_yaw, 0)
    model.addBodyFrame("link3", j_yaw, pin.SE3.Identity(), f_yaw)

    j_sh = model.addJoint(j_yaw, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, p.L3])), "shoulder")
    model.appendBodyToJoint(j_sh, _cylinder_inertia(p.m1, p.L1, p.link_radius), pin.SE3.Identity())
    f_sh = model.addJointFrame(j_sh, model.getFrameId("link3"))
    model.addBodyFrame("link1", j_sh, pin.SE3.Identity(), f_sh)

    j_el = model.addJoint(j_sh, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, p.L1])), "elbow")
    link2 = _cylinder_inertia(p.m2, p.L2, p.link_radius)
    if p.me > 0.0:
        link2 = link2 + paper_arm_payload(p)
    model.appendBodyToJoint(j_el, link2, pin.SE3.Identity())
    f_el = model.addJointFrame(j_el, model.getFrameId("link1"))
    model.addBodyFrame("link2", j_el, pin.SE3.Identity(), f_el)
    ee_placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, p.L2]))
    model.addFrame(pin.Frame("ee", j_el, model.getFrameId("link2"), ee_placement, pin.FrameType.OP_FRAME))

    colors = {"link3": [0.35, 0.37, 0.42, 1.0], "link1": [0.95, 0.55, 0.15, 1.0], "link2": [0.2, 0.55, 0.9, 1.0]}
    for name, joint, length in (("link3", j_yaw, p.L3), ("link1", j_sh, p.L1), ("link2", j_el, p.L2)):
        # coal cylinders are centred on their frame: shift by half the length along the link.
        placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.5 * length]))
        geom = pin.GeometryObject(f"{name}_visual", joint, model.getFrameId(name), placement,
                                  coal.Cylinder(p.link_radius, length))
        geom.meshColor = np.array(colors[name])
        visual.addGeometryObject(geom)
    for name, joint, placement, radius, color in (
        ("elbow_ball", j_el, pin.SE3.Identity(), 1.3 * p.link_radius, [0.8, 0.8, 0.82, 1.0]),
        ("shoulder_ball", j_sh, pin.SE3.Identity(), 1.3 * p.link_radius, [0.8, 0.8, 0.82, 1.0]),
        ("payload", j_el, ee_placement, 1.8 * p.link_radius, [0.85, 0.2, 0.25, 1.0]),
    ):
        geom = pin.GeometryObject(name, joint, model.getFrameId("link2" if joint == j_el else "link1"),
                                  placement, coal.Sphere(radius))
        geom.meshColor = np.array(color)
        visual.addGeometryObject(geom)
    return model, visual


def paper_arm_fk(q: np.ndarray, params: PaperArmParameters | None = None) -> np.ndarray:
    """Eq. 32 in closed form, q in the paper's order. A test oracle, not used by the product."""
    p = params or PaperArmParameters()
    q1, q2, q3 = q
    reach = p.L1 * np.sin(q1) + p.L2 * np.sin(q1 + q2)
    return np.array([reach * np.cos(q3), reach * np.sin(q3), p.L1 * np.cos(q1) + p.L2 * np.cos(q1 + q2)])
