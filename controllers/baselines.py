"""The baselines the L1 controller is compared with (``docs/model.md``): pd and the reference system."""

from __future__ import annotations

import numpy as np

from .errors import InvalidParameter
from .filters import SecondOrderLowPass
from .interface import ControlInput, JointController, frozen
from .l1_config import L1Config


class PDController(JointController):
    """u = 0: the torque is A_m r alone (the arm without the adaptive part)."""

    kind = "pd"

    def step(self, inp: ControlInput) -> np.ndarray:
        self._check_input(inp)
        return self._u


class ReferenceSystemController(JointController):
    """η = the true f, supplied by the simulation: u = C(s) f, the Γ → ∞ limit [17–19]."""

    kind = "reference-system"
    needs_true_f = True

    def __init__(self, config: L1Config, n: int, dt: float):
        self._filter = SecondOrderLowPass(config.omega_c, config.zeta, dt, n)
        super().__init__(config, n, dt)

    def reset(self, r0) -> None:
        super().reset(r0)
        self._filter.reset()

    def set_config(self, config: L1Config) -> None:
        super().set_config(config)
        self._filter = self._filter.retuned(config.omega_c, config.zeta)

    def step(self, inp: ControlInput) -> np.ndarray:
        self._check_input(inp)
        if inp.f_true is None:
            raise InvalidParameter("ControlInput.f_true", None,
                                   "the true f: the reference-system controller needs_true_f (the simulation supplies it)")
        self._eta = frozen(np.array(inp.f_true, dtype=float))
        u = self._u = frozen(self._filter.output)  # a copy of C(s)'s output before this sample's update
        self._u_rate = frozen(self._filter.state[1])
        self._filter.update(self._eta)
        return u
