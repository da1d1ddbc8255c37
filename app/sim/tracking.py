"""Trajectory tracking: a step or sinusoid reference, no wrist, no external force (Section 4)."""

from __future__ import annotations

import math

import numpy as np

from app.config import Scenario
from controllers import ConstantReference
from robots import Kinematics, Robot

from .build import tracking_reference


class TrackingTask:
    kind = "tracking"
    supervisor = None
    mode = "tracking"
    attached = False

    def __init__(self, scenario: Scenario, robot: Robot, kinematics: Kinematics, q0: np.ndarray):
        self.scenario = scenario
        self.kinematics = kinematics
        self.q0 = np.array(q0)
        self._reference = tracking_reference(scenario, robot, self.q0)

    def initial_reference(self):
        return self._reference(0.0)

    def reference(self, t, q_meas, v_meas):
        return self._reference(t)

    def take_reinit(self) -> bool:
        return False

    def external_torque(self):
        return None

    def sample(self):
        return None

    def build_log(self, samples):
        return None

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

    # -- live ---------------------------------------------------------------------------------
    def set_wrist(self, p_world) -> bool:
        return False  # no wrist in trajectory tracking

    def set_attached(self, attached) -> bool:
        return False

    def set_thresholds(self, f_cr=None, v_cr=None) -> bool:
        return False

    def set_step_alpha(self, alpha: float) -> bool:
        """Move a step reference's target to q(0) + α (the run continues from where it is)."""
        if self.scenario.reference.type != "step":
            return False
        self._reference = ConstantReference(self.q0 + float(alpha))
        return True
