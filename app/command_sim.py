"""Command following through a force sensor, with switching (Section 5).

The wrist pulls the end effector through a spring F = k_s (p_wrist − p_ee); the plant feels
J(q)ᵀ F, the controller only the measured force. The reference is:

- before ``switching.start``: a step to ``init_target`` (the pose whose end effector is on the
  wrist's position at ``wrist.move_from`` for the eq. 37 path; the present pose otherwise);
- from then on, the supervisor's mode: static positioning (qd held at the measured q of the
  switch, q̇d = 0, predictor re-initialised) or command following (qd from eq. 35).

Live API (the dashboard's simulation thread calls it between steps): ``set_wrist``,
``set_attached``, ``set_thresholds``; read ``mode``, ``force``, ``wrist_estimate``,
``supervisor.log``.
"""

from __future__ import annotations

import math

import numpy as np

from controllers import ConstantReference, ReferenceGenerator, Supervisor, WristEstimator, damped_pseudoinverse
from controllers.switching import FOLLOW, STATIC

from .metrics import rms
from .sim import Simulation

MODE_CODES = {STATIC: 0.0, FOLLOW: 1.0, "init": -1.0}


def eq37(t: float) -> np.ndarray:
    """The paper's wrist path: (0.0625 + 0.05 cos t, 0.125 + 0.0625 sin t, 0.0125 t) [m]."""
    return np.array([0.0625 + 0.05 * math.cos(t), 0.125 + 0.0625 * math.sin(t), 0.0125 * t])


def solve_ik(kinematics, p_target: np.ndarray, q0: np.ndarray, iterations: int = 200, damping: float = 1e-3) -> np.ndarray:
    """Damped-least-squares IK for the end-effector position, from q0 (Pinocchio FK and Jacobian)."""
    q = np.array(q0, dtype=float)
    for _ in range(iterations):
        p, J = kinematics.ee_position_and_jacobian(q)
        err = p_target - p
        if float(np.linalg.norm(err)) < 1e-10:
            break
        q = q + damped_pseudoinverse(J, damping) @ err
    return q


class CommandSimulation(Simulation):
    def reset(self) -> None:
        super().reset()
        sc = self.scenario
        n = self.robot.nv
        kin = self.kinematics
        self.stiffness = sc.interaction.stiffness
        self._attach_at = sc.interaction.attach_at
        self._attached_override: bool | None = None
        self._live_wrist: np.ndarray | None = None
        self._live_wrist_velocity = np.zeros(3)
        p_ee0 = kin.ee_position(self.q0)
        wrist = sc.wrist
        # "ee": the wrist is put where the end effector is when it attaches (until then: at the start)
        self._capture_wrist = wrist.position == "ee"
        self._fixed_wrist = p_ee0 if self._capture_wrist else np.array(wrist.position, dtype=float)
        self._init_reference = self.reference
        self.estimator = WristEstimator(kin, self.stiffness, sc.command.sensor_bandwidth, self.dt, self.q0)
        self.generator = ReferenceGenerator(kin, n, self.dt, psi=sc.command.psi, damping=sc.command.ik_damping,
                                            q_home=self.robot.home, nullspace_gain=sc.command.nullspace_gain,
                                            max_joint_speed=sc.command.max_joint_speed)
        sw = sc.switching
        self.supervisor = Supervisor(sw.f_cr, sw.v_cr, sw.hysteresis, sw.min_dwell, STATIC, sw.start)
        self._supervising = False
        self._static_qd = np.array(self.q0)
        self._reinit_pending = False
        self._force = np.zeros(3)
        self._ee_speed = 0.0
        self._p_ee = p_ee0
        self._log: dict[str, list] = {k: [] for k in ("mode", "force", "p_ee", "p_wrist", "p_wrist_hat", "ee_speed")}

    def _make_reference(self, q0):
        """The initialisation step's reference (before ``switching.start``)."""
        sc = self.scenario
        if sc.wrist.path == "eq37" and sc.switching.start > 0.0:
            self.init_target = solve_ik(self.kinematics, eq37(sc.wrist.move_from), q0)
        else:
            self.init_target = np.array(q0)
        return ConstantReference(self.init_target)

    # -- live API -----------------------------------------------------------------------------
    def set_wrist(self, p_world: np.ndarray, velocity_world: np.ndarray | None = None) -> None:
        """Place the wrist [m] (overrides the scripted path from now on)."""
        p = np.asarray(p_world, dtype=float).reshape(3)
        if not np.all(np.isfinite(p)):
            raise ValueError(f"wrist position: expected 3 finite numbers, got {p.tolist()}")
        self._live_wrist = p.copy()
        self._live_wrist_velocity = np.zeros(3) if velocity_world is None else np.asarray(velocity_world, float)

    def set_attached(self, attached: bool) -> None:
        self._attached_override = bool(attached)

    def set_thresholds(self, f_cr: float | None = None, v_cr: float | None = None) -> None:
        self.supervisor.set_thresholds(f_cr, v_cr)

    @property
    def attached(self) -> bool:
        if self._attached_override is not None:
            return self._attached_override
        return self._attach_at is not None and self.t >= self._attach_at - 1e-12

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

    @property
    def ee_position(self) -> np.ndarray:
        return self._p_ee.copy()

    @property
    def ee_speed(self) -> float:
        return self._ee_speed

    def wrist_position(self, t: float | None = None) -> np.ndarray:
        t = self.t if t is None else t
        if self._live_wrist is not None:
            return self._live_wrist.copy()
        w = self.scenario.wrist
        if w.path == "eq37":
            return eq37(min(max(t, w.move_from), w.move_until))
        return self._fixed_wrist.copy()

    # -- hooks of Simulation.step ------------------------------------------------------------
    def _reference_now(self, q_meas, v_meas):
        t = self.t
        # joint angles are measured without noise here, so q_meas is the plant's q
        p_ee, J = self.kinematics.ee_position_and_jacobian(q_meas)
        self._p_ee = p_ee
        attached = self.attached
        if attached and self._capture_wrist:
            self._fixed_wrist = p_ee.copy()
            self._capture_wrist = False
        p_wrist = self.wrist_position(t)
        self._force = self.stiffness * (p_wrist - p_ee) if attached else np.zeros(3)
        self._tau_ext = J.T @ self._force
        p_hat, p_hat_dot = self.estimator.update(q_meas, self._force)
        v_ee = J @ v_meas
        self._ee_speed = math.sqrt(float(v_ee @ v_ee))
        sc = self.scenario
        if t < sc.switching.start - 1e-12:
            ref = self._init_reference(t)
        else:
            if not self._supervising:  # the supervisor takes over in static positioning
                self._supervising = True
                self._enter_static(q_meas)
            F_f = self.estimator.filtered_force
            force_meas = math.sqrt(float(F_f @ F_f))
            if self.supervisor.update(t, force_meas, self._ee_speed):
                if self.supervisor.mode == STATIC:
                    self._enter_static(q_meas)
                else:
                    self.generator.reset(self._static_qd)  # qd continuous into following
            if self.supervisor.mode == FOLLOW:
                ref = self.generator.update(p_hat, p_hat_dot)
            else:
                z = np.zeros(self.robot.nv)
                ref = (self._static_qd.copy(), z, z.copy())
        self._log_step(p_wrist, p_hat)
        return ref

    def _enter_static(self, q_meas) -> None:
        self._static_qd = np.array(q_meas)
        self._reinit_pending = True

    def _after_reference(self, r) -> None:
        if self._reinit_pending:
            self.controller.reinit_predictor(r)
            self._reinit_pending = False

    def _external_torque(self, q_meas) -> None:
        self.plant.set_external_torque(self._tau_ext)

    def _log_step(self, p_wrist, p_hat) -> None:
        log = self._log
        log["mode"].append(MODE_CODES[self.mode])
        log["force"].append(self._force)
        log["p_ee"].append(self._p_ee)
        log["p_wrist"].append(p_wrist)
        log["p_wrist_hat"].append(p_hat)
        log["ee_speed"].append(self._ee_speed)

    def _extra_arrays(self, records) -> dict:
        n = len(records)
        arrays = {k: np.asarray(v[:n], dtype=float).reshape(n, -1) for k, v in self._log.items()}
        t = np.array([rec.t for rec in records])
        w = self.scenario.wrist
        force_norm = np.linalg.norm(arrays["force"], axis=1)
        ee_err = np.linalg.norm(arrays["p_ee"] - arrays["p_wrist"], axis=1)
        window = (t >= w.move_from) & (t <= w.move_until)
        summary = {
            "switches": [s.as_dict() for s in self.supervisor.log],
            "ee_error_rms": float(rms(ee_err[window])) if window.any() else None,
            "ee_error_max": float(ee_err[window].max()) if window.any() else None,
            "max_force": float(force_norm.max()) if n else 0.0,
            "final_mode": self.mode,
        }
        return {"arrays": arrays, "summary": summary}
