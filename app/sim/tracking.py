"""Trajectory tracking: step or sinusoid references, no wrist, no external force (Section 4).

``TrackingTask`` supplies the references of B runs at once (``build.batch_reference``) and,
for a live single run, answers the viewer's questions the way every task does.
"""

from __future__ import annotations

import math

import numpy as np

from app.config import Scenario
from robots import Kinematics, Robot

from .build import batch_reference

_NONE: tuple[int, ...] = ()


class TrackingTask:
    kind = "tracking"
    supervisor = None
    mode = "tracking"
    attached = False

    def __init__(self, scenarios: list[Scenario], robot: Robot, kinematics: Kinematics, q0: np.ndarray):
        self.scenarios = scenarios
        self.kinematics = kinematics
        self.q0 = np.array(q0)  # (B, n)
        self._reference = batch_reference(scenarios, robot, self.q0)

    # -- the engine's source ----------------------------------------------------------------------
    def initial_reference(self):
        return self._reference(0.0)

    def reference(self, t, q_meas, v_meas):
        return self._reference(t)

    def take_reinit(self):
        return _NONE

    def external_torque(self):
        return None

    def sample(self):
        return None

    def build_log(self, samples):
        return None

    # -- what a viewer reads (run 0) ---------------------------------------------------------------
    @property
    def force(self) -> np.ndarray:
        return np.zeros(3)

    def ee_position(self, q) -> np.ndarray:
        return self.kinematics.ee_position(q)

    def ee_speed(self, q, v) -> float:
        v_ee = self.kinematics.ee_jacobian(q) @ v
        return math.sqrt(float(v_ee @ v_ee))

    def wrist_position(self, t):
        return None

    # -- live (run 0) ------------------------------------------------------------------------------
    def set_wrist(self, p_world) -> bool:
        return False  # no wrist in trajectory tracking

    def set_attached(self, attached) -> bool:
        return False

    def set_thresholds(self, f_cr=None, v_cr=None) -> bool:
        return False

    def set_step_alpha(self, alpha: float) -> bool:
        """Move a step reference's target to q(0) + α (the run continues from where it is)."""
        if self.scenarios[0].reference.type != "step":
            return False
        self._reference.set_offset(0, self.q0[0] + float(alpha))
        return True
