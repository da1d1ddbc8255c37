"""The baselines for B runs in lockstep (``docs/model.md``): pd (u = 0) and the reference system
(u = C(s) f with the true f), each a ``BatchController`` (controllers/batch_controller.py)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .batch_controller import check_rows
from .errors import InvalidParameter
from .filters import SecondOrderLowPass
from .controller_config import ControllerConfig


class BaselineBatch:
    """What a batched controller without a predictor shares: no η̂ (zeros), no r̃, nothing to
    re-initialise, the servo gain A_m (u_T = u + A_m r)."""

    kind = "base"
    needs_true_f = False
    needs_model = False  # True: the constructor takes ``dynamics`` and step reads ``joint`` (a JointState)

    def __init__(self, configs: Sequence[ControllerConfig], n: int, dt: float):
        if not configs:
            raise InvalidParameter("configs", configs, "at least one ControllerConfig")
        self.B, self.n, self.dt = len(configs), int(n), float(dt)
        self.configs = list(configs)
        self._shape = (self.B, self.n)
        self._servo = np.array([c.a_m for c in self.configs], dtype=float)
        self.r_tilde = np.zeros((self.B, self.n))
        self._eta = np.zeros((self.B, self.n))
        self.reset(np.zeros((self.B, self.n)))

    def reset(self, r0, runs=slice(None)) -> None:
        self._eta[runs] = 0.0

    def reinit_predictor(self, k: int, r) -> None:
        """No predictor to re-initialise."""

    def set_config(self, k: int, config: ControllerConfig) -> None:
        self.configs[k] = config
        self._servo[k] = config.a_m

    def servo_gains(self) -> np.ndarray:
        """A_m per run: the plant closes A_m r continuously."""
        return self._servo.copy()

    def eta_hat(self) -> np.ndarray:
        return self._eta.copy()

    def u_now(self) -> np.ndarray:
        """The u the next step returns, (B, n)."""
        return np.zeros((self.B, self.n))


class PDBatch(BaselineBatch):
    """u = 0: the torque is A_m r alone."""

    kind = "pd"

    def step(self, r, *, u_pred=None, f_true=None, active=None, joint=None):
        check_rows("r", r, self._shape)
        z = np.zeros((self.B, self.n))
        return z, z.copy()


class ReferenceBatch(BaselineBatch):
    """η = the true f, supplied by the simulation: u = C(s) f, the Γ → ∞ limit [17–19]."""

    kind = "reference-system"
    needs_true_f = True

    def __init__(self, configs: Sequence[ControllerConfig], n: int, dt: float):
        self._Ad = np.zeros((len(configs), 2, 2))
        self._Bd = np.zeros((len(configs), 2))
        self._x = np.zeros((len(configs), 2, int(n)))  # C(s)'s state (u, u̇) per run
        super().__init__(configs, n, dt)
        for k, c in enumerate(configs):
            self.set_config(k, c)

    def reset(self, r0, runs=slice(None)) -> None:
        super().reset(r0, runs)
        self._x[runs] = 0.0

    def u_now(self) -> np.ndarray:
        return self._x[:, 0].copy()

    def set_config(self, k: int, config: ControllerConfig) -> None:
        super().set_config(k, config)  # C(s)'s state carries over: only its dynamics change
        self._Ad[k], self._Bd[k] = SecondOrderLowPass(config.omega_c, config.zeta, self.dt, 1).transition

    def step(self, r, *, u_pred=None, f_true=None, active=None, joint=None):
        check_rows("r", r, self._shape)
        if f_true is None:
            raise InvalidParameter("f_true", None, "the true f: the reference-system controller needs_true_f "
                                                   "(the simulation supplies it)")
        u, u_dot = self._x[:, 0].copy(), self._x[:, 1].copy()  # C(s)'s output before this sample's update
        new = np.matmul(self._Ad, self._x) + self._Bd[:, :, None] * f_true[:, None, :]
        if active is None:
            self._x, self._eta = new, np.array(f_true, dtype=float)
        else:
            self._x[active], self._eta[active] = new[active], f_true[active]
        return u, u_dot

