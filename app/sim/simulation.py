"""Simulation: one run, live — the engine (``engine.BatchSimulation``) with a batch of one and a task.

The task (``TrackingTask`` or ``CommandFollowingTask``) supplies what differs between trajectory
tracking and command following: the reference, the external torque (the force sensor's Jᵀ F),
the predictor's re-initialisation at a switch, and what it logs. The dashboard reads and sets
the run through this class and ``task``, whatever the task is; everything is in public joint
order, arrays of shape (n,). Same seed, same trajectory.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from app.config import Scenario
from robots import Kinematics, Robot, load_robot

from .batch_run import record
from .command_following import CommandFollowingTask
from .engine import BatchSimulation
from .results import RunResult, StepRecord
from .tracking import TrackingTask


def make_task(scenario: Scenario, robot: Robot, kinematics: Kinematics, q0: np.ndarray, dt: float):
    """The task a scenario's reference asks for (q0: the run's initial joint angles, (n,))."""
    if scenario.reference.type == "switching-task":
        return CommandFollowingTask(scenario, robot, kinematics, q0, dt)
    return TrackingTask([scenario], robot, kinematics, q0[None])


class _PlantView:
    """The one run's plant state (public order, copies), as a viewer reads it."""

    def __init__(self, engine: BatchSimulation):
        self._engine = engine

    @property
    def q(self) -> np.ndarray:
        return self._engine.plant.q[0]

    @property
    def v(self) -> np.ndarray:
        return self._engine.plant.v[0]

    @property
    def q_pin(self) -> np.ndarray:
        return self._engine.plant.q_pin[0]

    def is_finite(self) -> bool:
        return bool(self._engine.plant.is_finite()[0])


class Simulation:
    """One run: explicit state; ``step()`` advances one control period; ``run()`` records a whole run.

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
        sc = self.scenario
        self.task = None

        def source(engine: BatchSimulation):
            self.task = make_task(sc, self.robot, self.kinematics, engine.q0[0], self.dt)
            return self.task

        self.engine = BatchSimulation([sc], self.robot, source, self.delay_capacity_s)
        self.plant = _PlantView(self.engine)
        self.divergence = self.engine.divergence[0]  # the dashboard widens it at a live reference jump
        self.q0 = self.engine.q0[0]
        self.last: StepRecord | None = None

    def fork(self) -> "Simulation":
        """An independent copy of this run's whole state (plant, controller, delay line and its history,
        noise streams, base motion, divergence monitor, task with its supervisor, estimator and wrist),
        sharing only the robot and its Pinocchio models (read-only here). Stepped alike, it goes on
        bit for bit as this run would; nothing of this run changes."""
        r = self.robot
        return copy.deepcopy(self, {id(r): r, id(r.model): r.model, id(r.visual_model): r.visual_model})

    # -- state ------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.engine.t

    @property
    def k(self) -> int:
        return self.engine.k

    @property
    def status(self) -> str:
        return self.engine.status[0]

    @property
    def diverged_at(self) -> float | None:
        return self.engine.diverged_at[0]

    @property
    def reason(self) -> str:
        return self.engine.reason[0]

    @property
    def config(self):
        return self.engine.configs[0]

    @property
    def controller(self):
        return self.engine.controller

    @property
    def delay_seconds(self) -> float:
        return float(self.engine.delay_seconds[0])

    @property
    def delay_steps(self) -> int:
        return int(self.engine.delay.steps[0])

    # -- what a viewer reads (the task answers; the simulation knows no task) ----------------------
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
        self.engine.set_config(0, config)

    def set_controller_type(self, kind: str) -> None:
        """Swap the controller (any of ``CONTROLLER_TYPES``) live; the new one starts from r̂ = r."""
        engine = self.engine
        if kind == engine.kind:
            return
        engine.set_controller(kind, (self.last.r if self.last is not None else np.zeros(engine.n))[None])

    def set_delay(self, seconds: float, applies_to: str | None = None) -> None:
        """Change the delay live; a longer delay reads the commands really sent (within the capacity)."""
        self.engine.set_delay(0, seconds, applies_to)

    def set_noise(self, amplitude: float) -> None:
        self.engine.noise.set_amplitude(0, amplitude)

    def set_base_motion(self, enabled: bool) -> None:
        engine = self.engine
        engine.base.set_enabled(0, enabled)
        if not enabled:
            engine.plant.set_base_acceleration(np.zeros((1, 3)))

    # -- one control period ------------------------------------------------------------------
    def step(self) -> StepRecord | None:
        """One control period; None (and status ``diverged``) if the state at its start has diverged."""
        last = self.engine.step()
        if last is None:
            return None
        rec = StepRecord(last["t"], last["q"][0], last["v"][0], last["qd"][0], last["qd_dot"][0], last["u"][0],
                         last["u_applied"][0], last["u_total"][0], last["r"][0], last["r_tilde"][0],
                         last["eta_hat"][0], self.task.sample())
        self.last = rec
        return rec

    def run(self, duration: float | None = None, record_trajectory: bool = True) -> RunResult:
        """Run to ``duration`` (default: the scenario's) or divergence; see ``batch_run.record``."""
        duration = self.scenario.duration if duration is None else duration
        samples = []

        def log() -> None:
            sample = self.task.sample()
            if sample is not None and record_trajectory:
                samples.append(sample)

        result = record(self.engine, int(round(duration / self.dt)), record_trajectory, log)[0]
        command = self.task.build_log(samples)
        if command is None:
            return result
        return dataclasses.replace(result, command=command)


def make_simulation(scenario: Scenario, robot: Robot | None = None, delay_capacity_s: float = 0.0) -> Simulation:
    """The live simulation of a scenario (its task chosen by ``reference.type``)."""
    return Simulation(scenario, robot, delay_capacity_s)
