"""A push: a force pulse at the end effector, in any task (MuJoCo's perturbation, as a key or a button).

The pulse is ``PUSH_N[robot]`` newtons, horizontal and sideways (perpendicular to the base → end
effector direction, so it turns the arm about its base and bends it), held for ``PUSH_S``; it acts
on the plant as the joint torque Jᵀ F at the present q each period (Pinocchio's end-effector
Jacobian, ``Kinematics``), added to the task's own external torque (the drag spring's). The
controller does not know of it: what the plots show afterwards is its recovery.

``PushSource`` stands between the engine and the task (the engine's ``source``): it forwards every
call to the task and adds the pulse to ``external_torque()``. It is state of the run, so a fork (a
ghost, a history snapshot) carries it, and a push started through the loop's ``_act`` is an input
the history replays.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .perturb import LinkDrag, drag_torque, grab, point_and_force

PUSH_S = 0.2  # [s] the pulse's duration
#: [N] the pulse's magnitude per robot: about a tenth of a radian at the wrist for each
PUSH_N = {"paper-arm": 15.0, "ur5": 20.0, "panda": 25.0}
DEFAULT_PUSH_N = 20.0


class PushSource:
    """The task, with a force pulse added to its external torque while one lasts."""

    def __init__(self, task, engine, kinematics):
        self.task, self.engine, self.kinematics = task, engine, kinematics
        self.force = np.zeros(3)  # [N] world frame, of the pulse under way
        self.from_k = self.until_k = -1  # the pulse acts on the periods from_k … until_k − 1
        self.drag: LinkDrag | None = None  # a Ctrl-drag on a link under way (perturb.py)
        self._data = kinematics.robot.model.createData()  # the drag's own kinematics
        self._zero = np.zeros((1, kinematics.robot.nv))  # [N m] no external torque
        self._zero.setflags(write=False)

    def __getattr__(self, name):  # everything else is the task's (deepcopy sees no task until it is set)
        if name in ("task", "__deepcopy__", "__getstate__", "__setstate__") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.task, name)

    def start(self, force_world: np.ndarray, steps: int) -> None:
        self.force = np.asarray(force_world, dtype=float).copy()
        self.from_k = self.engine.k
        self.until_k = self.engine.k + int(steps)

    @property
    def active(self) -> bool:
        return self.engine.k < self.until_k

    def acted_since(self, k0: int) -> bool:
        """A pulse is under way or acted on a period from k0 on: what a frame drawn now and last drawn at
        period k0 must show (a tick that steps past a whole pulse would otherwise never show it)."""
        return self.active or (self.until_k > k0 and self.from_k < self.engine.k)

    def external_torque(self):
        tau = self.task.external_torque()
        if self.drag is None and not self.active:  # between pushes: the task's own, or zero (never None:
            return self._zero if tau is None else tau  # the plant would keep the pulse's last torque)
        n = self._zero.shape[1]
        tau = np.zeros((1, n)) if tau is None else np.array(tau, dtype=float).reshape(1, n)
        if self.active:
            _, J = self.kinematics.ee_position_and_jacobian(self.engine.plant.q[0])
            tau = tau + (J.T @ self.force)[None]
        if self.drag is not None:
            robot = self.kinematics.robot
            tau = tau + drag_torque(robot, self._data, robot.to_pin(self.engine.plant.q[0]), self.drag)[None]
        return tau

    def pulled(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(p_grab [m], F [N]) of the drag under way at the present state, or None."""
        if self.drag is None:
            return None
        robot = self.kinematics.robot
        return point_and_force(robot, self._data, robot.to_pin(self.engine.plant.q[0]), self.drag)


def push_force(p_ee: np.ndarray, robot: str) -> np.ndarray:
    """[N] the pulse: horizontal, perpendicular to the base → end effector direction, ``PUSH_N``."""
    d = np.array([p_ee[0], p_ee[1], 0.0])
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-6 else np.array([1.0, 0.0, 0.0])
    return PUSH_N.get(robot, DEFAULT_PUSH_N) * np.array([-d[1], d[0], 0.0])


def push_source(sim) -> PushSource:
    """``sim``'s ``PushSource``, installed between its engine and its task the first time."""
    source = sim.engine.source
    if not isinstance(source, PushSource):
        source = sim.engine.source = PushSource(sim.task, sim.engine, sim.kinematics)
    return source


def push(sim, robot: str, seconds: float = PUSH_S) -> PushSource:
    """Start a pulse on ``sim`` now; the source."""
    source = push_source(sim)
    source.start(push_force(sim.ee_position, robot), round(seconds / sim.dt))
    return source


def pull(sim, robot: str, reach: float, joint: int, point_world, target_world, new: bool) -> None:
    """A Ctrl-drag on ``sim`` (perturb.py): a ``new`` grab of ``point_world`` [m] on joint ``joint``'s
    link, or the grab under way moved to ``target_world`` [m]; ``joint`` None releases it."""
    source = push_source(sim)
    if joint is None:
        source.drag = None
    elif new or source.drag is None:
        source.drag = grab(sim.robot, source._data, sim.plant.q_pin, joint, point_world, target_world,
                           PUSH_N.get(robot, DEFAULT_PUSH_N), reach)
    else:
        source.drag = replace(source.drag, target=np.asarray(target_world, dtype=float))
