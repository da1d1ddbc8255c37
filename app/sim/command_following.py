"""Command following through a force sensor, with switching (Section 5).

The wrist pulls the end effector through a spring F = k_s (p_wrist − p_ee); the plant feels
J(q)ᵀ F, the controller only the measured force. The reference is:

- before ``switching.start``: a step to ``init_target`` (the pose whose end effector is on the
  wrist's position at ``wrist.move_from`` for the eq. 37 path; the present pose otherwise);
- from then on, the supervisor's mode: static positioning (qd held at the measured q of the
  switch, q̇d = 0, predictor re-initialised) or command following (qd from eq. 35).

Live (the dashboard's simulation thread, between steps): ``set_wrist``, ``set_attached``,
``set_thresholds``; read ``mode``, ``force``, ``wrist_estimate``, ``supervisor.log``.
"""

from __future__ import annotations

import math

import numpy as np

from app.config import Scenario
from app.errors import AppError, quoted
from controllers import FOLLOW, STATIC, ConstantReference, ReferenceGenerator, Supervisor, WristEstimator, operand
from robots import Kinematics, Robot

from . import _interaction_kernel
from .results import MODE_CODES, CommandLog, CommandSample
from .wrist import eq37, solve_ik


class CommandFollowingTask:
    kind = "command-following"

    def __init__(self, scenario: Scenario, robot: Robot, kinematics: Kinematics, q0: np.ndarray, dt: float):
        self.scenario = sc = scenario
        self.kinematics = kin = kinematics
        self.q0 = np.array(q0)
        n = robot.nv
        self.n = n
        if sc.wrist.path == "eq37" and sc.switching.start > 0.0:
            self.init_target = solve_ik(kin, eq37(sc.wrist.move_from), q0)
        else:
            self.init_target = np.array(q0)
        self._init_reference = ConstantReference(self.init_target)
        self.stiffness = sc.interaction.stiffness
        self._attach_at = sc.interaction.attach_at
        self._attached_override: bool | None = None
        self._live_wrist: np.ndarray | None = None
        p_ee0 = kin.ee_position(self.q0)
        # "ee": the wrist is put where the end effector is when it attaches (until then: at the start)
        self._capture_wrist = sc.wrist.position == "ee"
        self._fixed_wrist = p_ee0 if self._capture_wrist else np.array(sc.wrist.position, dtype=float)
        self.estimator = WristEstimator(kin, self.stiffness, sc.command.sensor_bandwidth, dt, self.q0)
        self.generator = ReferenceGenerator(kin, n, dt, psi=sc.command.psi, damping=sc.command.ik_damping,
                                            q_home=robot.home, nullspace_gain=sc.command.nullspace_gain,
                                            max_joint_speed=sc.command.max_joint_speed)
        sw = sc.switching
        self.supervisor = Supervisor(sw.f_cr, sw.v_cr, sw.hysteresis, sw.min_dwell, STATIC, sw.start)
        self._supervising = False
        self._static_qd = np.array(self.q0)
        self._reinit_pending = False
        self._t = 0.0
        self._force = np.zeros(3)
        self._tau_ext = np.zeros(n)
        self._ee_speed = 0.0
        self._p_ee = p_ee0
        self._sample: CommandSample | None = None

    # -- one period ---------------------------------------------------------------------------
    def initial_reference(self):
        """The initialisation step's reference at t = 0 (for r(0); advances nothing), as a batch of one."""
        return tuple(a[None] for a in self._init_reference(0.0))

    def reference(self, t, q_meas, v_meas):
        """(qd, q̇d, q̈d) of this period, (1, n) each, from the measured state (1, n) of the one run."""
        qd, qd_dot, qd_ddot = self._reference(t, q_meas[0], v_meas[0])
        return qd[None], qd_dot[None], qd_ddot[None]

    def _reference(self, t, q_meas, v_meas):
        self._t = t
        # joint angles are measured without noise here, so q_meas is the plant's q
        p_ee, J = self.kinematics.ee_position_and_jacobian(q_meas)
        self._p_ee = p_ee
        attached = self.attached
        if attached and self._capture_wrist:
            self._fixed_wrist = p_ee.copy()
            self._capture_wrist = False
        p_wrist = self.wrist_position(t)
        # the spring F = k (p_wrist − p_ee) while attached, its joint torque Jᵀ F and |J v| (csrc/interaction_kernel.c)
        vectors = [J, p_wrist, p_ee, v_meas]
        try:
            self._force, self._tau_ext, self._ee_speed = _interaction_kernel.interaction(*vectors, self.stiffness, attached)
        except (TypeError, ValueError):  # an array not float64 C-contiguous (another kinematics'): made so
            self._force, self._tau_ext, self._ee_speed = _interaction_kernel.interaction(
                *map(operand, vectors), self.stiffness, attached)
        p_hat, p_hat_dot = self.estimator.update(q_meas, self._force)
        if t < self.scenario.switching.start - 1e-12:
            ref = self._init_reference(t)
        else:
            if not self._supervising:  # the supervisor takes over in static positioning
                self._supervising = True
                self._enter_static(q_meas)
            fx, fy, fz = self.estimator.filtered_force.tolist()
            force_meas = math.sqrt(fx * fx + fy * fy + fz * fz)  # |F_f| [N] (NaN stays NaN)
            if self.supervisor.update(t, force_meas, self._ee_speed):
                if self.supervisor.mode == STATIC:
                    self._enter_static(q_meas)
                else:
                    self.generator.reset(self._static_qd)  # qd continuous into following
            if self.supervisor.mode == FOLLOW:
                ref = self.generator.update(p_hat, p_hat_dot)
            else:
                z = np.zeros(self.n)
                ref = (self._static_qd.copy(), z, z.copy())
        self._sample = CommandSample(MODE_CODES[self.mode], self._force, self._p_ee, p_wrist, p_hat, self._ee_speed)
        return ref

    def _enter_static(self, q_meas) -> None:
        """A switch to static positioning: qd holds the measured q; the predictor restarts at r."""
        self._static_qd = np.array(q_meas)
        self._reinit_pending = True

    def take_reinit(self) -> tuple[int, ...]:
        """The runs (here: run 0, once after a switch to static positioning) whose predictor restarts at r."""
        pending, self._reinit_pending = self._reinit_pending, False
        return (0,) if pending else ()

    def external_torque(self) -> np.ndarray:
        return self._tau_ext[None]

    def sample(self) -> CommandSample | None:
        return self._sample

    def build_log(self, samples) -> CommandLog:
        return CommandLog.from_samples(samples, self.supervisor.log, self.mode)

    # -- what a viewer reads --------------------------------------------------------------------
    @property
    def attached(self) -> bool:
        if self._attached_override is not None:
            return self._attached_override
        return self._attach_at is not None and self._t >= self._attach_at - 1e-12

    @property
    def mode(self) -> str:
        return self.supervisor.mode if self._supervising else "init"

    @property
    def force(self) -> np.ndarray:
        """The interaction force F_world [N] acting now."""
        return self._force.copy()

    @property
    def wrist_estimate(self) -> np.ndarray:
        return self.estimator.position

    def ee_position(self, q) -> np.ndarray:
        return self._p_ee.copy()

    def ee_speed(self, q, v) -> float:
        return self._ee_speed

    def wrist_position(self, t: float) -> np.ndarray:
        if self._live_wrist is not None:
            return self._live_wrist.copy()
        w = self.scenario.wrist
        if w.path == "eq37":
            return eq37(min(max(t, w.move_from), w.move_until))
        return self._fixed_wrist.copy()

    # -- live -----------------------------------------------------------------------------------
    def set_wrist(self, p_world) -> bool:
        """Place the wrist [m] (overrides the scripted path from now on)."""
        p = np.asarray(p_world, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise AppError(f"wrist position: expected 3 finite numbers [m], got {quoted(p.tolist())}")
        self._live_wrist = p.copy()
        return True

    def set_attached(self, attached: bool) -> bool:
        self._attached_override = bool(attached)
        return True

    def set_thresholds(self, f_cr: float | None = None, v_cr: float | None = None) -> bool:
        self.supervisor.set_thresholds(f_cr, v_cr)
        return True

    def set_step_alpha(self, alpha: float) -> bool:
        return False  # no step reference in command following
