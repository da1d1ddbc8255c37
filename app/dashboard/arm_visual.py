"""An arm in the 3D scene from its Pinocchio visual model (Pinocchio's ``ViserVisualizer``): the main
arm as its meshes are coloured, and the ghost arm, every part in one translucent colour.

Pinocchio's loader keeps a .dae mesh's own colours (ur5, panda) and adds it as a GLB, which has no
opacity in viser 1.1.1; the one-colour loader reads such a mesh as one trimesh and adds it with
``add_mesh_simple(color=..., opacity=...)``, as Pinocchio does for other meshes given a colour.
"""

from __future__ import annotations

import numpy as np
import trimesh
from pinocchio.visualize import ViserVisualizer

GHOST_RGBA = (0.65, 0.3, 0.9, 0.45)  # a purple at 45 % opacity: the main arm shows through it; red enough to stay purple over the slate floor


class _OneColourVisualizer(ViserVisualizer):
    """Every geometry in the RGBA given to ``loadViewerModel(visual_color=...)``, meshes included."""

    def _add_mesh_from_path(self, name, mesh_path, color, scale):
        mesh = trimesh.load(mesh_path, force="mesh")
        mesh.apply_scale(scale)
        return self.viewer.scene.add_mesh_simple(name, mesh.vertices, mesh.faces, color=tuple(color[:3]),
                                                 opacity=float(color[3]), cast_shadow=False)


def load_arm(server, robot, root: str, rgba: tuple[float, float, float, float] | None = None) -> ViserVisualizer:
    """The robot's visual model under the scene node ``root``; in one colour ``rgba`` (0..1) if given."""
    cls = ViserVisualizer if rgba is None else _OneColourVisualizer
    vis = cls(robot.model, robot.visual_model, robot.visual_model)
    vis.initViewer(viewer=server)
    vis.loadViewerModel(rootNodeName=root, visual_color=None if rgba is None else list(rgba))
    if rgba is not None:  # a ghost casts no shadow (Pinocchio adds its spheres and cylinders with one)
        for handle in vis.frames.values():
            if hasattr(handle, "cast_shadow"):
                handle.cast_shadow = False
    return vis


def remove_arm(vis: ViserVisualizer) -> None:
    """Take an arm loaded by ``load_arm`` out of the scene."""
    for handle in list(vis.frames.values()):
        handle.remove()
    for node in (vis.visualRootFrame, vis.collisionRootFrame, vis.framesRootFrame):
        node.remove()


class GhostArm:
    """The ghost's arm: loaded once a ghost is wanted (``prepare``; no cost while none ever ran), then
    again at each robot change; hidden when there is no ghost pose."""

    ROOT = "/ghost"

    def __init__(self, server):
        self.server = server
        self._vis: ViserVisualizer | None = None
        self._robot = None
        self.robot = None  # the robot the scene shows now
        self.shown = False

    def set_robot(self, robot) -> None:
        """The scene's robot changed: a ghost arm already loaded is loaded again for it (may take a second)."""
        self.robot = robot
        if self._vis is not None:
            self.prepare()

    def prepare(self) -> None:
        """Load the ghost arm of the scene's robot unless loaded (ur5 ~0.5 s, panda ~1.5 s; paper arm 16 ms)."""
        if self._robot is self.robot or self.robot is None:
            return
        if self._vis is not None:
            remove_arm(self._vis)
        self._vis, self._robot = load_arm(self.server, self.robot, self.ROOT, GHOST_RGBA), self.robot
        self._vis.visualRootFrame.visible = self.shown = False

    def draw(self, q_pin: np.ndarray | None) -> None:
        """Show the ghost at ``q_pin`` (Pinocchio order), or hide it (None); call inside ``server.atomic()``."""
        if q_pin is None or self.robot is None:
            if self.shown:
                self._vis.visualRootFrame.visible = self.shown = False
            return
        self.prepare()
        if not self.shown:
            self._vis.visualRootFrame.visible = self.shown = True
        self._vis.display(q_pin)
