"""Simulation: Plant + controller + delay line + noise + base motion, driven by a task.

One ``step()`` is one control period dt: measure, ask the task for the reference, form
r = ė + Λ e, run the controller, pass its command through the delay line, and advance the plant
by dt in ``sim.substeps`` sub-steps. The A_m r part of u_T = u + A_m r is closed continuously
inside the plant integration (a fast joint servo: stiffness −a_m Λ, damping −a_m on the measured
state) unless the delay applies to the total torque, in which case the sampled u_T goes through
the delay line (docs/model.md, "Where the actuator delay acts"). Same seed, same trajectory, bit
for bit. The task (``TrackingTask`` or ``CommandFollowingTask``) supplies what differs.
"""

from __future__ import annotations

import math
import time

import numpy as np

from app.config import Scenario
from controllers import ControlInput, make_controller
from robots import Kinematics, Plant, Robot, load_robot

from .build import base_acceleration, initial_q, resolve_joint_spec
from .command_following import CommandFollowingTask
from .delay_line import DelayLine
from .divergence import DivergenceMonitor
from .results import RunResult, StepRecord, check_run_size
from .tracking import TrackingTask


def make_task(scenario: Scenario, robot: Robot, kinematics: Kinematics, q0: np.ndarray, dt: float):
    """The task a scenario's reference asks for."""
    if scenario.reference.type == "switching-task":
        return CommandFollowingTask(scenario, robot, kinematics, q0, dt)
    return TrackingTask(scenario, robot, kinematics, q0)


class Simulation:
    """Explicit state; ``step()`` advances one control period; ``run()`` records a whole run.

    ``delay_capacity_s`` [s]: how much command history the delay line keeps, so that a delay
    raised live (the dashboard) reads commands that were really sent.
    """

    def __init__(self, scenario: Scenario, robot: Robot | None = None, delay_capacity_s: float = 0.0):
        self.scenario = scenario
        self.robot = robot if robot is not None and robot.name == scenario.robot else load_robot(scenario.robot)
        self.kinematics = Kinematics(self.robot)
        self.dt = scenario.sim.dt
        self.delay_capacity_s = float(delay_capacity_s)
        self.reset()

    def reset(self) -> None:
        sc, robot = self.scenario, self.robot
        n = robot.nv
        q0 = initial_q(sc, robot)
        v0 = resolve_joint_spec(sc.initial.v, robot, "initial.v")
        self.q0 = q0
        self.plant = Plant(robot, q0, v0)
        self.config = sc.controller.l1_config()
        self.controller = make_controller(sc.controller.type, self.config, n, self.dt)
        self.task = make_task(sc, robot, self.kinematics, q0, self.dt)
        self.rng = np.random.default_rng(sc.seed)
        self._noise = np.zeros(n)
        self._noise_next = 0.0
        self._delay_seconds = sc.delay.seconds
        self._applies_to = sc.delay.applies_to
        capacity = int(round(self.delay_capacity_s / self.dt))
        self.delay_line = DelayLine(self.delay_steps, 2 * n, capacity)  # (u, du/dt) per period
        self._noise_amplitude = sc.noise.velocity
        self._noise_hold = sc.noise.hold
        self._base_motion = sc.base_motion.enabled
        self.t = 0.0
        self.k = 0
        self.status = "ok"
        self.diverged_at = None
        self.reason = ""
        self.divergence = DivergenceMonitor(sc.sim.divergence_bound)
        self._u_prev = np.zeros(n)
        self._zeros = np.zeros(n)
        self._sync_servo()
        qd, qd_dot, _ = self.task.initial_reference()
        r0 = (v0 - qd_dot) + self.config.lam * (q0 - qd)
        self.controller.reset(r0)
        self.last: StepRecord | None = None

    @property
    def delay_steps(self) -> int:
        return int(round(self._delay_seconds / self.dt))

    @property
    def delay_seconds(self) -> float:
        return self._delay_seconds

    # -- what a viewer reads (the task answers; the simulation knows no task) --------------------
    @property
    def mode(self) -> str:
        return self.task.mode

    @property
    def attached(self) -> bool:
        return self.task.attached

    @property
    def force(self) -> np.ndarray:
        """The interaction force F_world [N] (zero in trajectory tracking)."""
        return self.task.force

    @property
    def supervisor(self):
        return self.task.supervisor

    @property
    def ee_position(self) -> np.ndarray:
        """p_world_ee [m]."""
        return self.task.ee_position(self.plant.q)

    @property
    def ee_speed(self) -> float:
        """|v_world_ee| [m/s]."""
        return self.task.ee_speed(self.plant.q, self.plant.v)

    def wrist_position(self, t: float | None = None) -> np.ndarray | None:
        """p_world_wrist [m] at t (default: now), or None when the task has no wrist."""
        return self.task.wrist_position(self.t if t is None else t)

    # -- live parameters (the dashboard's simulation thread calls these between steps) ------------
    def set_controller_config(self, config) -> None:
        self.config = config
        self.controller.set_config(config)
        self._sync_servo()

    def set_controller_type(self, kind: str) -> None:
        """Swap the controller (any of ``CONTROLLER_TYPES``) live; the new one starts from r̂ = r."""
        if kind == self.controller.kind:
            return
        new = make_controller(kind, self.config, self.robot.nv, self.dt)
        r = self.last.r if self.last is not None else np.zeros(self.robot.nv)
        new.reset(r)
        self.controller = new

    def set_delay(self, seconds: float, applies_to: str | None = None) -> None:
        """Change the delay live; a longer delay reads the commands really sent (``DelayLine.resized``)."""
        self._delay_seconds = max(0.0, float(seconds))
        if applies_to is not None:
            self._applies_to = applies_to
        if self.delay_line.steps != self.delay_steps:
            self.delay_line = self.delay_line.resized(self.delay_steps)
        self._sync_servo()

    def set_noise(self, amplitude: float) -> None:
        self._noise_amplitude = max(0.0, float(amplitude))
        if self._noise_amplitude == 0.0:
            self._noise[:] = 0.0

    def set_base_motion(self, enabled: bool) -> None:
        self._base_motion = bool(enabled)
        if not enabled:
            self.plant.set_base_acceleration(np.zeros(3))

    # -- one control period ------------------------------------------------------------------
    def _measure_velocity_noise(self) -> np.ndarray:
        if self.t >= self._noise_next - 1e-9:
            self._noise = self.rng.uniform(-self._noise_amplitude, self._noise_amplitude, self.robot.nv)
            self._noise_next = self.t + self._noise_hold
        return self._noise

    def _f_true(self, r_true, qd_ddot, qd_dot, v_true) -> np.ndarray:
        """f = A_m r + u − ṙ with ṙ = q̈ − q̈d + Λ (q̇ − q̇d), from the plant's current q̈."""
        r_dot = (self.plant.a - qd_ddot) + self.config.lam * (v_true - qd_dot)
        return self.config.a_m * r_true + self._u_prev - r_dot

    def step(self) -> StepRecord | None:
        """One control period; None (and status ``diverged``) if the state at its start has diverged."""
        sc, cfg, task = self.scenario, self.config, self.task
        q = self.plant.q
        v = self.plant.v
        noisy = self._noise_amplitude > 0.0
        noise = self._measure_velocity_noise() if noisy else None
        v_meas = v + noise if noisy else v
        qd, qd_dot, qd_ddot = task.reference(self.t, q, v_meas)
        a_m, lam = cfg.a_m, cfg.lam
        e = q - qd
        if self._diverged(e, v):
            return None
        r = (v_meas - qd_dot) + lam * e
        if task.take_reinit():  # a switch to static positioning restarts the predictor at r
            self.controller.reinit_predictor(r)
        f_true = None
        if self.controller.needs_true_f:
            f_true = self._f_true((v - qd_dot) + lam * e, qd_ddot, qd_dot, v)
        total_through_delay = self._total_through_delay
        delayed = self.delay_line.steps > 0
        predictor_u = None
        if sc.delay.in_predictor and delayed and not total_through_delay:
            predictor_u = self.delay_line.peek()[: self.robot.nv]  # the u the plant receives this period
        u = self.controller.step(ControlInput(r, f_true=f_true, predictor_u=predictor_u))
        u_total = self.controller.total_torque(u, r)
        tau_ext = task.external_torque()
        if tau_ext is not None:
            self.plant.set_external_torque(tau_ext)
        if self._base_motion:
            self.plant.set_base_acceleration(base_acceleration(sc.base_motion, self.t + 0.5 * self.dt))
        n = self.robot.nv
        if total_through_delay:  # the sampled u_T, held over each period
            u_applied = self.delay_line.push(np.concatenate((u_total, self._zeros)))[:n]
            self.plant.step(self.dt, u_applied, substeps=sc.sim.substeps)
        else:
            # u and its rate travel the delay line together: the plant ramps u over the period
            # as C(s)'s continuous output does (a hold of u would lag it by half a period)
            u_rate = self.controller.u_rate
            if delayed or self.delay_line.capacity > 0:  # with history kept, every command is recorded
                out = self.delay_line.push(np.concatenate((u, u_rate)))
                u_applied, u_rate = out[:n], out[n:]
            else:
                u_applied = u
            # u_T = u + a_m (v + n − q̇d + Λ (q − qd)): feed-forward, ramped reference part, servo
            ff = u_applied + a_m * ((noise - qd_dot if noisy else -qd_dot) - lam * qd)
            ff_rate = u_rate + a_m * (-qd_ddot - lam * qd_dot)
            self.plant.step(self.dt, ff, ff_rate, substeps=sc.sim.substeps)
        self._u_prev = u
        ctrl = self.controller
        rec = StepRecord(self.t, q, v, qd, qd_dot, u, u_applied, u_total, r, ctrl.r_tilde, ctrl.eta_hat,
                         task.sample())
        self.last = rec
        self.t = (self.k + 1) * self.dt
        self.k += 1
        return rec

    def _sync_servo(self) -> None:
        """Called where A_m, Λ or the delay change: the plant closes A_m r continuously (stiffness
        −a_m Λ, damping −a_m) unless the delay applies to u_T, which is then sampled and held."""
        self._total_through_delay = self._applies_to == "total" and self.delay_line.steps > 0
        if self._total_through_delay:
            self.plant.set_servo(0.0, 0.0)
        else:
            self.plant.set_servo(-self.config.a_m * self.config.lam, -self.config.a_m)

    def _diverged(self, e: np.ndarray, v: np.ndarray) -> bool:
        """Divergence at the start of a period: a non-finite state, or |q − qd|∞ past the bound
        (widened for a while by a live reference jump: ``DivergenceMonitor``)."""
        err = float(np.abs(e).max())
        monitor = self.divergence
        if err <= monitor.bound and math.isfinite(float(v @ v)):  # NaN fails every comparison
            return False
        if not self.plant.is_finite():
            self._diverge("the state is not finite")
        elif monitor.exceeded(self.t, err) or not math.isfinite(float(v @ v)):
            self._diverge(f"|q − qd|∞ = {err:.3g} rad exceeds the bound {monitor.limit:g} rad")
        else:
            return False  # inside the bound a live reference jump widened
        return True

    def _diverge(self, reason: str) -> None:
        self.status = "diverged"
        self.diverged_at = self.t
        self.reason = reason

    # -- a whole run ------------------------------------------------------------------------
    def run(self, duration: float | None = None, record: bool = True) -> RunResult:
        """Run to ``duration`` (default: the scenario's) or divergence.

        ``record``: keep every period's record (False: only the status and timing, for experiments
        that need no trajectory). A recorded run larger than ``RUN_MEMORY_BUDGET`` is refused
        before it starts (``RunTooLarge``).
        """
        duration = self.scenario.duration if duration is None else duration
        steps = int(round(duration / self.dt))
        if record:
            check_run_size(steps, self.robot.nv, self.dt)
        records: list[StepRecord] = []
        wall0 = time.perf_counter()
        for _ in range(steps):
            rec = self.step()
            if rec is None:
                break
            if record:
                records.append(rec)
        wall = time.perf_counter() - wall0
        log = self.task.build_log([rec.command for rec in records])
        return RunResult.from_records(self.scenario, self.robot.name, self.status, self.diverged_at, self.reason,
                                      self.dt, wall, records, self.robot.nv, command=log,
                                      sim_time=self.k * self.dt)


def make_simulation(scenario: Scenario, robot: Robot | None = None, delay_capacity_s: float = 0.0) -> Simulation:
    """The simulation of a scenario (its task chosen by ``reference.type``)."""
    return Simulation(scenario, robot, delay_capacity_s)
