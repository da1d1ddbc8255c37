"""Simulation: Plant + controller + reference + sensor models + delay line + base motion.

One ``step()`` is one control period dt: measure, form r = ė + Λ e, run the controller, pass
its command through the delay line, and advance the plant by dt in ``sim.substeps`` sub-steps.
The A_m r part of u_T = u + A_m r is closed continuously inside the plant integration (a fast
joint servo: stiffness −a_m Λ, damping −a_m on the measured state) unless the delay applies to
the total torque, in which case the sampled u_T goes through the delay line (see PAPER_NOTES,
"Where the actuator delay acts"). Same seed, same trajectory, bit for bit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from controllers import ConstantReference, SinusoidReference, make_controller
from robots import Kinematics, Plant, Robot, load_robot

from .delay import DelayLine
from .scenario import Scenario

PAPER_PHASE = (0.0, 0.0, math.pi / 2)


def resolve_joint_spec(spec, robot: Robot, what: str, reference_q0=None) -> np.ndarray:
    if isinstance(spec, str):
        if spec == "zero":
            return np.zeros(robot.nv)
        if spec == "home":
            return np.array(robot.home)
        if spec == "reference":
            return np.array(reference_q0)
        if spec == "paper":
            out = np.zeros(robot.nv)
            out[: min(3, robot.nv)] = PAPER_PHASE[: min(3, robot.nv)]
            return out
    arr = np.asarray(spec, dtype=float)
    if arr.size == 1:
        return np.full(robot.nv, float(arr[0]))
    return robot.check_vector(arr, what)


def build_reference(scenario: Scenario, robot: Robot, q0: np.ndarray):
    ref = scenario.reference
    if ref.type == "step":
        return ConstantReference(q0 + ref.alpha)
    if ref.type == "sinusoid":
        return SinusoidReference(resolve_joint_spec(ref.offset, robot, "reference.offset"), ref.amplitude,
                                 ref.omega, resolve_joint_spec(ref.phase, robot, "reference.phase"))
    raise ValueError(f"reference.type {ref.type!r} needs the command-following simulation")


def base_acceleration(spec, t: float) -> np.ndarray:
    """Eq. 30: a_base = A (sin ωt, cos ωt, cos ωt) [m/s²]."""
    s, c = math.sin(spec.omega * t), math.cos(spec.omega * t)
    return spec.amplitude * np.array([s, c, c])


@dataclass(slots=True)
class StepRecord:
    """What one control period produced (public order, copies)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    qd: np.ndarray
    qd_dot: np.ndarray
    u: np.ndarray  # adaptive part computed now
    u_applied: np.ndarray  # what reached the plant's feed-forward (delayed)
    u_total: np.ndarray  # u + A_m r with the measured r
    r: np.ndarray
    r_tilde: np.ndarray
    eta_hat: np.ndarray


class Simulation:
    """Explicit state; ``step()`` advances one control period; ``run()`` records a whole run."""

    def __init__(self, scenario: Scenario, robot: Robot | None = None):
        self.scenario = scenario
        self.robot = robot if robot is not None and robot.name == scenario.robot else load_robot(scenario.robot)
        self.kinematics = Kinematics(self.robot)
        self.dt = scenario.sim.dt
        self.reset()

    # -- construction / reset -------------------------------------------------------------------
    def _initial_q(self) -> np.ndarray:
        sc, robot = self.scenario, self.robot
        q_ref0 = None
        if sc.initial.q == "reference":
            if sc.reference.type == "sinusoid":
                q_ref0 = build_reference(sc, robot, np.zeros(robot.nv))(0.0)[0]
            else:
                q_ref0 = np.zeros(robot.nv) if sc.robot == "paper-arm" else np.array(robot.home)
        return resolve_joint_spec(sc.initial.q, robot, "initial.q", q_ref0)

    def reset(self) -> None:
        sc, robot = self.scenario, self.robot
        n = robot.nv
        q0 = self._initial_q()
        v0 = resolve_joint_spec(sc.initial.v, robot, "initial.v")
        self.q0 = q0
        self.plant = Plant(robot, q0, v0)
        self.config = sc.controller.l1_config()
        self.controller = make_controller(sc.controller.type, self.config, n, self.dt)
        self.reference = self._make_reference(q0)
        self.rng = np.random.default_rng(sc.seed)
        self._noise = np.zeros(n)
        self._noise_next = 0.0
        self._delay_seconds = sc.delay.seconds
        self._applies_to = sc.delay.applies_to
        self.delay_line = DelayLine(self.delay_steps, 2 * n)  # (u, du/dt) per period
        self._noise_amplitude = sc.noise.velocity
        self._noise_hold = sc.noise.hold
        self._base_motion = sc.base_motion.enabled
        self.t = 0.0
        self.k = 0
        self.status = "ok"
        self.diverged_at = None
        self.reason = ""
        self._u_prev = np.zeros(n)
        self._zeros = np.zeros(n)
        self._sync_servo()
        qd, qd_dot, _ = self.reference(0.0)
        r0 = (v0 - qd_dot) + self.config.lam * (q0 - qd)
        self.controller.reset(r0)
        self.last: StepRecord | None = None

    def _make_reference(self, q0):
        return build_reference(self.scenario, self.robot, q0)

    @property
    def delay_steps(self) -> int:
        return int(round(self._delay_seconds / self.dt))

    # -- what a viewer reads (trajectory tracking has no wrist; CommandSimulation overrides) ----
    supervisor = None
    mode = "tracking"
    attached = False

    @property
    def force(self) -> np.ndarray:
        """The interaction force F_world [N] (none in trajectory tracking)."""
        return np.zeros(3)

    @property
    def ee_position(self) -> np.ndarray:
        """p_world_ee [m] of the current state."""
        return self.kinematics.ee_position(self.plant.q)

    @property
    def ee_speed(self) -> float:
        """|v_world_ee| [m/s] of the current state."""
        v_ee = self.kinematics.ee_jacobian(self.plant.q) @ self.plant.v
        return math.sqrt(float(v_ee @ v_ee))

    def wrist_position(self, t: float | None = None) -> np.ndarray | None:
        return None

    # -- live parameters (the dashboard's simulation thread calls these between steps) ------------
    def set_controller_config(self, config) -> None:
        self.config = config
        self.controller.set_config(config)
        self._sync_servo()

    def set_controller_type(self, kind: str) -> None:
        """Swap the controller (l1 | pd | reference-system) live; the new one starts from r̂ = r."""
        if kind == self.controller.kind:
            return
        new = make_controller(kind, self.config, self.robot.nv, self.dt)
        r = self.last.r if self.last is not None else np.zeros(self.robot.nv)
        new.reset(r)
        self.controller = new

    def set_step_alpha(self, alpha: float) -> None:
        """Move a step reference's target to q(0) + α live (the run continues from where it is)."""
        if self.scenario.reference.type != "step":
            raise ValueError(f"set_step_alpha: the reference is {self.scenario.reference.type!r}, not a step")
        self.reference = ConstantReference(self.q0 + float(alpha))

    def set_delay(self, seconds: float, applies_to: str | None = None) -> None:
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
        if self._noise_amplitude > 0.0:
            if self.t >= self._noise_next - 1e-9:
                self._noise = self.rng.uniform(-self._noise_amplitude, self._noise_amplitude, self.robot.nv)
                self._noise_next = self.t + self._noise_hold
        return self._noise

    def _reference_now(self, q_meas, v_meas):
        return self.reference(self.t)

    def _after_reference(self, r) -> None:
        """Hook: the command-following simulation re-initialises the predictor here at a switch."""

    def _external_torque(self, q_meas) -> None:
        """Hook for the interaction force (command following)."""

    def _f_true(self, r_true, qd_ddot, qd_dot, v_true) -> np.ndarray:
        """f = A_m r + u − ṙ with ṙ = q̈ − q̈d + Λ (q̇ − q̇d), from the plant's current q̈."""
        r_dot = (self.plant.a - qd_ddot) + self.config.lam * (v_true - qd_dot)
        return self.config.a_m * r_true + self._u_prev - r_dot

    def step(self) -> StepRecord | None:
        """One control period; None (and status ``diverged``) if the state at its start has diverged."""
        sc, cfg = self.scenario, self.config
        q = self.plant.q
        v = self.plant.v
        noisy = self._noise_amplitude > 0.0
        noise = self._measure_velocity_noise() if noisy else None
        v_meas = v + noise if noisy else v
        qd, qd_dot, qd_ddot = self._reference_now(q, v_meas)
        a_m, lam = cfg.a_m, cfg.lam
        e = q - qd
        if self._diverged(e, v):
            return None
        r = (v_meas - qd_dot) + lam * e
        self._after_reference(r)
        f_true = None
        if self.controller.kind == "reference-system":
            f_true = self._f_true((v - qd_dot) + lam * e, qd_ddot, qd_dot, v)
        total_through_delay = self._total_through_delay
        delayed = self.delay_line.steps > 0
        predictor_u = None
        if sc.delay.in_predictor and delayed and not total_through_delay:
            predictor_u = self.delay_line.peek()[: self.robot.nv]  # the u the plant receives this period
        u = self.controller.step(r, f_true=f_true, predictor_u=predictor_u)
        u_total = self.controller.total_torque(u, r)
        self._external_torque(q)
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
            if delayed:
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
        rec = StepRecord(self.t, q, v, qd, qd_dot, u, u_applied, u_total, r, ctrl.r_tilde, ctrl.eta_hat)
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
        """Divergence at the start of a period: a non-finite state or |q − qd|∞ past the bound."""
        err = float(np.abs(e).max())
        bound = self.scenario.sim.divergence_bound
        if err <= bound and math.isfinite(float(v @ v)):  # NaN fails every comparison
            return False
        if not self.plant.is_finite():
            self._diverge("the state is not finite")
        else:
            self._diverge(f"|q − qd|∞ = {err:.3g} rad exceeds the bound {bound:g} rad")
        return True

    def _diverge(self, reason: str) -> None:
        self.status = "diverged"
        self.diverged_at = self.t
        self.reason = reason

    # -- a whole run ------------------------------------------------------------------------
    def run(self, duration: float | None = None) -> "RunResult":
        duration = self.scenario.duration if duration is None else duration
        steps = int(round(duration / self.dt))
        n = self.robot.nv
        names = ("q", "v", "qd", "qd_dot", "u", "u_applied", "u_total", "r", "r_tilde", "eta_hat")
        records = []
        wall0 = time.perf_counter()
        for _ in range(steps):
            rec = self.step()
            if rec is None:
                break
            records.append(rec)
        done = len(records)
        arrays = {k: np.array([getattr(rec, k) for rec in records]).reshape(done, n) for k in names}
        t = np.array([rec.t for rec in records])
        wall = time.perf_counter() - wall0
        return RunResult(scenario=self.scenario, robot=self.robot.name, status=self.status,
                         diverged_at=self.diverged_at, reason=self.reason, sim_time=done * self.dt,
                         wall_time=wall, t=t, **arrays, extra=self._extra_arrays(records))

    def _extra_arrays(self, records) -> dict:
        return {}


@dataclass
class RunResult:
    scenario: Scenario
    robot: str
    status: str
    diverged_at: float | None
    reason: str
    sim_time: float
    wall_time: float
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    qd: np.ndarray
    qd_dot: np.ndarray
    u: np.ndarray
    u_applied: np.ndarray
    u_total: np.ndarray
    r: np.ndarray
    r_tilde: np.ndarray
    eta_hat: np.ndarray
    extra: dict

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def make_simulation(scenario: Scenario, robot: Robot | None = None) -> Simulation:
    """The simulation a scenario needs (command following and switching have their own)."""
    if scenario.reference.type == "switching-task":
        from .command_sim import CommandSimulation

        return CommandSimulation(scenario, robot)
    return Simulation(scenario, robot)
