"""The task interface: what differs between trajectory tracking and command following.

A ``Simulation`` advances the plant, the controller, the delay line, noise and base motion; its
task supplies the reference, the external torque (the force sensor's Jᵀ F), what happens at a
switch (the predictor's re-initialisation) and what it logs. Viewers and the dashboard read and
set the task through the same members whatever the task is.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from controllers import Supervisor

from .results import CommandLog, CommandSample


class Task(Protocol):
    kind: str  # "tracking" | "command-following"
    supervisor: Supervisor | None  # the switching supervisor (command following) or None

    # -- what the engine asks, for its B runs (arrays (B, n); command following has B = 1) -------
    def initial_reference(self) -> tuple[np.ndarray, ...]:
        """(qd, q̇d, q̈d) at t = 0, advancing nothing (the controller starts from r(0))."""

    def reference(self, t: float, q_meas: np.ndarray, v_meas: np.ndarray) -> tuple[np.ndarray, ...]:
        """(qd, q̇d, q̈d) for the period starting at t, from the measured state."""

    def take_reinit(self) -> tuple[int, ...]:
        """The runs whose predictor restarts at r (r̂ = r) this period: once after a switch."""

    def external_torque(self) -> np.ndarray | None:
        """τ_ext [N m] on the joints this period (Jᵀ F), or None for none."""

    def sample(self) -> CommandSample | None:
        """What this period logs beside the trajectory (None: nothing)."""

    def build_log(self, samples: list[CommandSample]) -> CommandLog | None:
        """The typed log of a whole run from its samples."""

    # -- what a viewer reads (run 0; arrays (n,)) ----------------------------------------------
    @property
    def mode(self) -> str: ...  # tracking | init | static | follow
    @property
    def attached(self) -> bool: ...
    @property
    def force(self) -> np.ndarray: ...  # F_world [N]

    def ee_position(self, q: np.ndarray) -> np.ndarray: ...  # p_world_ee [m]
    def ee_speed(self, q: np.ndarray, v: np.ndarray) -> float: ...  # |v_world_ee| [m/s]
    def wrist_position(self, t: float) -> np.ndarray | None: ...  # p_world_wrist [m] or None

    # -- what the dashboard sets live (a task ignores what it has no use for, and says so) ------
    def set_wrist(self, p_world: np.ndarray) -> bool: ...
    def set_attached(self, attached: bool) -> bool: ...
    def set_thresholds(self, f_cr: float | None = None, v_cr: float | None = None) -> bool: ...
    def set_step_alpha(self, alpha: float) -> bool: ...
