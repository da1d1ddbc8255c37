"""A single-run controller (the ``JointController`` interface) over a batched law with B = 1."""

from __future__ import annotations

import numpy as np

from .errors import InvalidParameter
from .interface import ControlInput, JointController, frozen
from .controller_config import ControllerConfig


class BatchOfOne(JointController):
    """A single-run controller over a batched law (``batch_class``) with B = 1."""

    batch_class: type

    def __init__(self, config: ControllerConfig, n: int, dt: float):
        self._batch = self.batch_class([config], n, dt)
        super().__init__(config, n, dt)

    def reset(self, r0) -> None:
        super().reset(r0)
        self._batch.reset(np.asarray(r0, dtype=float).reshape(1, self.n))

    def set_config(self, config: ControllerConfig) -> None:
        super().set_config(config)
        self._batch.set_config(0, config)

    def step(self, inp: ControlInput) -> np.ndarray:
        r = self._check_input(inp)
        f_true = None
        if self.needs_true_f:
            if inp.f_true is None:
                raise InvalidParameter("ControlInput.f_true", None, "the true f: the reference-system controller "
                                                                    "needs_true_f (the simulation supplies it)")
            f_true = np.asarray(inp.f_true, dtype=float).reshape(1, self.n)
        u, u_dot = self._batch.step(r[None], f_true=f_true)
        self._eta = frozen(self._batch.eta_hat()[0])
        self._r_tilde = frozen(self._batch.r_tilde[0].copy())
        self._u_rate = frozen(u_dot[0])
        u = self._u = frozen(u[0])
        return u
