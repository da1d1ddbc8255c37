"""The simulation engine: B runs of one robot advanced in lockstep, one control period per ``step``.

Per period and per run: measure (velocity noise from the run's own stream), ask the source for
(qd, q̇d, q̈d), check divergence, form r = ė + Λ e, run the controller, pass its command through
the delay line and advance the plant by dt in ``sim.substeps`` sub-steps. The g r part of
u_T = u + g r is closed continuously inside the plant integration (a fast joint servo:
stiffness −g Λ, damping −g on the measured state; g = A_m for L1, −K_D for Slotine–Li, 0 for
computed torque: the controller's ``servo_gains``) unless the run's delay applies to the total
torque, in which case the sampled u_T goes through the delay line (docs/model.md#delay).
The controller is any ``controllers.BatchController`` (the interface this engine calls); the
model-based ones also read the joint state (``JointState``) and are given the robot's dynamics
(``RigidBodyDynamics``, ``dynamics``).

Every array has a leading run axis; a single run is a batch of one (``Simulation``). A run that
diverges is frozen with its status, time and reason; the others go on. Runs in one batch share
the robot, dt, sub-steps, duration and controller type (``batch_key``); everything else may differ.
"""

from __future__ import annotations

import numpy as np

from app.config import Scenario
from app.errors import AppError, quoted
from controllers import BatchController, JointState, make_batch_controller, operand
from robots import BatchPlant, RigidBodyDynamics, Robot, RobotError

from . import _period_kernel
from .batch_parts import BatchBaseMotion, BatchDelayLine, BatchNoise
from .build import initial_q, resolve_joint_spec, robot_key
from .divergence import DivergenceMonitor




def batch_key(scenario: Scenario) -> tuple:
    """What runs of one batch must share (the robot: its name and variant, one model)."""
    return (robot_key(scenario), scenario.sim.dt, scenario.sim.substeps, scenario.duration, scenario.controller.type)


class BatchSimulation:
    """Explicit state of B runs; ``step()`` advances every active run by one control period.

    ``source`` supplies the references (and, for command following, the external torque and the
    predictor's re-initialisation): ``reference(t, q, v_meas)``, ``take_reinit()``, ``external_torque()``.
    ``delay_capacity_s`` [s]: command history kept, so that a delay raised live reads commands sent.
    """

    def __init__(self, scenarios: list[Scenario], robot: Robot, source_factory, delay_capacity_s: float = 0.0):
        keys = {batch_key(sc) for sc in scenarios}
        if len(keys) != 1:
            raise AppError("one batch needs one robot, dt, sub-steps, duration and controller type; got "
                           f"{quoted(sorted(keys))} (group_batches splits a list of scenarios)")
        self.scenarios = list(scenarios)
        self.robot = robot
        sc0 = scenarios[0]
        self.B, self.n = len(scenarios), robot.nv
        self.dt, self.substeps = sc0.sim.dt, sc0.sim.substeps
        self.q0 = np.array([initial_q(sc, robot) for sc in scenarios])
        self.v0 = np.array([resolve_joint_spec(sc.initial.v, robot, "initial.v") for sc in scenarios])
        self.configs = [sc.controller.controller_config() for sc in scenarios]
        self.kind = sc0.controller.type
        self.plant = BatchPlant(robot, self.q0, self.v0)
        self._models: dict[float, RigidBodyDynamics] = {}
        self.controller = self.new_controller(self.kind)  # sync_servo reads its servo gains
        self.source = source_factory(self)
        self.noise = BatchNoise(scenarios, self.n)
        self.base = BatchBaseMotion(scenarios)
        self.lam = np.array([c.lam for c in self.configs])
        self.a_m = np.array([c.a_m for c in self.configs])
        self.bound = np.array([sc.sim.divergence_bound for sc in scenarios])
        self._bound_min = float(self.bound.min())
        self.divergence = [DivergenceMonitor(b) for b in self.bound]  # widened by live reference jumps
        self.in_predictor = np.array([sc.delay.in_predictor for sc in scenarios], dtype=bool)
        self.applies_total = np.array([sc.delay.applies_to == "total" for sc in scenarios], dtype=bool)
        self.delay_seconds = np.array([sc.delay.seconds for sc in scenarios], dtype=float)
        capacity = int(round(float(delay_capacity_s) / self.dt))
        self.delay = BatchDelayLine(np.round(self.delay_seconds / self.dt).astype(int), 2 * self.n, capacity)
        self.t, self.k = 0.0, 0
        self.active = np.ones(self.B, dtype=bool)
        self.n_active = self.B
        self.status = ["ok"] * self.B
        self.diverged_at: list[float | None] = [None] * self.B
        self.reason = [""] * self.B
        self._done = np.zeros(self.B, dtype=int)  # periods completed, for runs that have ended
        self._u_prev = np.zeros((self.B, self.n))
        self.sync_servo()
        qd, qd_dot, _ = self.source.initial_reference()
        self.controller.reset((self.v0 - qd_dot) + self.lam[:, None] * (self.q0 - qd))
        self.last: dict[str, np.ndarray] | None = None

    def dynamics(self, payload_scale: float = 1.0) -> RigidBodyDynamics:
        """The robot's model for the model-based controllers (``payload_scale`` ≠ 1: a wrong payload), cached."""
        if payload_scale not in self._models:
            try:
                self._models[payload_scale] = RigidBodyDynamics(self.robot, payload_scale)
            except RobotError as exc:
                raise AppError(f"controller.computed_torque.payload_scale: {exc}") from None
        return self._models[payload_scale]

    def new_controller(self, kind: str) -> BatchController:
        """A controller of type ``kind`` for every run's config (the model-based ones get ``dynamics``)."""
        return make_batch_controller(kind, self.configs, self.n, self.dt, dynamics=self.dynamics)

    def set_controller(self, controller: str | BatchController, r0: np.ndarray) -> None:
        """Swap every run's controller, started from r = r0 (B, n), for a new one of the type named
        ``controller`` or for ``controller`` itself (a ``BatchController`` of B runs of n joints, e.g.
        a law of your own: examples/custom_controller.py)."""
        new = self.new_controller(controller) if isinstance(controller, str) else controller
        if not isinstance(new, BatchController) or (new.B, new.n) != (self.B, self.n):
            raise AppError(f"controller: expected a controller type name or a BatchController of {self.B} runs of "
                           f"{self.n} joints, got {quoted(type(new).__name__)}")
        new.reset(r0)
        self.controller, self.kind = new, new.kind
        self.sync_servo()

    @property
    def done(self) -> np.ndarray:
        """Periods completed per run (B,)."""
        return np.where(self.active, self.k, self._done)

    # -- parameters that change live or per run ----------------------------------------------
    def sync_servo(self) -> None:
        """The plant closes g r continuously (stiffness −g Λ, damping −g), g the controller's servo
        gain — A_m for L1 and the model-free baselines, −K_D for Slotine–Li, 0 for computed torque
        (``servo_gains``) — for every run except those whose delay applies to u_T, which is then
        sampled and held. Also the per-run flags the step reads (they change only here: at the
        start, on a live change and on a new controller)."""
        self.servo = np.array(self.controller.servo_gains(), dtype=float)  # [N m s/rad] (B,)
        # Λ, g and −g per run as (B, n) arrays: an operation on arrays of one shape takes numpy's fast
        # loop, one that broadcasts a (B, 1) column costs about twice as much (same bits either way)
        shape = (self.B, self.n)
        self._lam2 = np.broadcast_to(self.lam[:, None], shape).copy()
        self._g2 = np.broadcast_to(self.servo[:, None], shape).copy()
        self._neg_g2 = -self._g2
        delayed = self.delay.steps > 0
        self.total_through_delay = self.applies_total & delayed
        self._any_total = bool(self.total_through_delay.any())
        self._fed = self.in_predictor & delayed & ~self.total_through_delay  # predictors fed the delayed u
        self._any_fed = bool(self._fed.any())
        self._push = self._any_total or bool(delayed.any()) or self.delay.keeps_history
        gain = np.where(self.total_through_delay, 0.0, -self.servo)[:, None] * np.ones(self.n)
        self.plant.set_servo(gain * self.lam[:, None], gain)

    def set_config(self, k: int, config) -> None:
        self.configs[k] = config
        self.controller.set_config(k, config)
        self.lam[k], self.a_m[k] = config.lam, config.a_m
        self.sync_servo()

    def set_delay(self, k: int, seconds: float, applies_to: str | None = None) -> None:
        self.delay_seconds[k] = max(0.0, float(seconds))
        if applies_to is not None:
            self.applies_total[k] = applies_to == "total"
        self.delay.set_steps(k, int(round(self.delay_seconds[k] / self.dt)))
        self.sync_servo()

    # -- one control period --------------------------------------------------------------------
    def _f_true(self, r_true, qd_ddot, qd_dot, v_true) -> np.ndarray:
        """f = A_m r + u − ṙ with ṙ = q̈ − q̈d + Λ (q̇ − q̇d), from the plant's current q̈."""
        r_dot = (self.plant.a - qd_ddot) + self.lam[:, None] * (v_true - qd_dot)
        return self.a_m[:, None] * r_true + self._u_prev - r_dot

    def _check_divergence(self, e: np.ndarray, v: np.ndarray) -> None:
        """Freeze the active runs whose state diverged at the start of this period: a non-finite
        state, or |q − qd|∞ past the bound (widened for a while by a live reference jump:
        ``DivergenceMonitor``; without one the rule is exactly the scenario's bound). Called when
        the period kernel's fast check (every run within the smallest bound, v finite) fails."""
        abs_e = np.abs(e)
        err, v_sum = abs_e.max(axis=1), v.sum(axis=1)
        ok = (err + 0.0 * v_sum) <= self.bound  # a non-finite v makes the sum NaN, which fails
        if ok.all():
            return
        finite = self.plant.is_finite()
        for k in np.flatnonzero(self.active & ~ok):
            monitor = self.divergence[k]
            if not finite[k]:
                reason = "the state is not finite"
            elif monitor.exceeded(self.t, err[k]) or not np.isfinite(v_sum[k]):
                reason = f"|q − qd|∞ = {err[k]:.3g} rad exceeds the bound {monitor.limit:g} rad"
            else:
                continue  # inside the bound a live reference jump widened
            self.active[k] = False
            self.n_active -= 1
            self._done[k] = self.k
            self.status[k], self.diverged_at[k], self.reason[k] = "diverged", self.t, reason

    def step(self, estimates: bool = True) -> dict[str, np.ndarray] | None:
        """One control period of every active run; the period's arrays (B, n) by name, or None once
        every run has ended. ``estimates=False`` leaves η̂ out (runs that record no trajectory)."""
        n, dt, t = self.n, self.dt, self.t
        source, controller, plant = self.source, self.controller, self.plant
        q, v = plant.state()  # read-only, never written again: the period's record holds them
        noisy = self.noise.any_active
        noise = self.noise.sample(t) if noisy else None
        v_meas = v + noise if noisy else v
        qd, qd_dot, qd_ddot = source.reference(t, q, v_meas)
        lam, g = self._lam2, self._g2  # g: the servo gain (A_m unless the controller says otherwise)
        # r = (v_meas − q̇d) + Λ (q − qd), and whether every run is within the smallest bound with v finite
        r = None
        if qd_ddot.__class__ is np.ndarray and qd_ddot.shape == q.shape:
            try:
                r, inside = _period_kernel.errors(q, v_meas, v, qd, qd_dot, lam, self._bound_min)
            except (TypeError, ValueError):
                pass
        if r is None:  # a source's reference of another type, shape or layout (a list, one (n,) row, a number):
            # every operand as C-contiguous (B, n) rows, as numpy's arithmetic would broadcast them
            q, v_meas, v, qd, qd_dot, qd_ddot = (operand(a, (self.B, n)) for a in (q, v_meas, v, qd, qd_dot, qd_ddot))
            r, inside = _period_kernel.errors(q, v_meas, v, qd, qd_dot, lam, self._bound_min)
        if not inside:
            self._check_divergence(q - qd, v)
        everyone = self.n_active == self.B
        if not everyone and self.n_active == 0:
            return None
        active = None if everyone else self.active
        for k in source.take_reinit():  # a switch to static positioning restarts the predictor at r
            controller.reinit_predictor(k, r[k])
        f_true = self._f_true((v - qd_dot) + lam * (q - qd), qd_ddot, qd_dot, v) if controller.needs_true_f else None
        u_pred = None
        if self._any_fed:  # the u the plant receives this period, for the runs whose predictor sees it
            u_pred = np.where(self._fed[:, None], self.delay.peek()[:, :n], controller.u_now())
        joint = JointState(q, v_meas, qd, qd_dot, qd_ddot) if controller.needs_model else None
        u, u_rate = controller.step(r, u_pred=u_pred, f_true=f_true, active=active, joint=joint)
        tau_ext = source.external_torque()
        if tau_ext is not None:
            plant.set_external_torque(tau_ext)
        if self.base.any_enabled:
            plant.set_base_acceleration(self.base.acceleration(t + 0.5 * dt))
        if self._push:
            total = self.total_through_delay[:, None]
            sent = np.concatenate((np.where(total, u + g * r, u), np.where(total, 0.0, u_rate)), axis=1)
            out = self.delay.push(sent)
            u_applied, rate_applied = np.ascontiguousarray(out[:, :n]), np.ascontiguousarray(out[:, n:])
        else:
            u_applied, rate_applied = u, u_rate
        # u_T = u + g r = u + g (v + n − q̇d + Λ (q − qd)): the plant gets the feed-forward u − g (q̇d + Λ qd)
        # (+ g n) ramped by its rate, and closes −g (v + Λ q) itself (the period kernel's ``feedforward``)
        try:
            u_total, ff, ff_rate = _period_kernel.feedforward(u, u_applied, rate_applied, r, g, self._neg_g2, lam, qd,
                                                              qd_dot, qd_ddot, noise)
        except (TypeError, ValueError):  # a controller's command that is a view or a row (another law's): (B, n) rows
            u, u_applied, rate_applied, qd, qd_dot, qd_ddot = (operand(a, (self.B, n)) for a in
                                                               (u, u_applied, rate_applied, qd, qd_dot, qd_ddot))
            noise = None if noise is None else operand(noise, (self.B, n))
            u_total, ff, ff_rate = _period_kernel.feedforward(u, u_applied, rate_applied, r, g, self._neg_g2, lam, qd,
                                                              qd_dot, qd_ddot, noise)
        if self._any_total:  # the sampled u_T, held over each period
            total = self.total_through_delay[:, None]
            ff = np.where(total, u_applied, ff)
            ff_rate = np.where(total, 0.0, ff_rate)
        plant.step(dt, ff, ff_rate, self.substeps, active)
        self._u_prev = u
        self.last = last = {"t": t, "q": q, "v": v, "qd": qd, "qd_dot": qd_dot, "u": u, "u_applied": u_applied,
                            "u_total": u_total, "r": r, "r_tilde": controller.r_tilde,
                            "eta_hat": controller.eta_hat() if estimates else None}
        self.k = k = self.k + 1
        self.t = k * dt
        return last
