"""The L1 controller of ``l1_law`` (eqs. 12–15 of ``docs/model.md``) advanced one sample dt at a time.

One ``step`` per sample: the predictor [12] and the adaptation [13–14] are advanced together in
closed form for r, u and ρ held over the sample (their fast pole a_m − K_sp ≈ −1897 rad/s for
Γ = 1e5 never constrains dt), and C(s) [15] exactly for η̂ held at its new value. The closed
form lives once, in ``l1_batch.L1Batch``: this controller is a batch of one, with the state
shown as an ``L1State``. The controller sees only r: no plant model here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidParameter
from .interface import ControlInput, JointController, frozen
from .l1_batch import L1Batch
from .controller_config import ControllerConfig
from .l1_law import estimate


_FIELDS = ("r_hat", "theta_hat", "sigma_hat", "u", "u_dot")  # in the order of _R .. _UD


@dataclass(frozen=True, eq=False)  # eq on arrays would be ambiguous
class L1State:
    """The L1 controller's state; arrays of shape (n,), copied and read-only.

    C(s)'s state is (u, u̇): its output and that output's rate. ρ is the regressor of the last
    sample (the running maximum's memory). The five arrays are rows of one read-only (5, n) array,
    ``stacked()``, which the closed-form map multiplies without copying.
    """

    r_hat: np.ndarray  # r̂, the predicted r [rad/s]
    theta_hat: np.ndarray  # θ̂, the gain on ρ in η̂ = θ̂ ρ + σ̂
    sigma_hat: np.ndarray  # σ̂, the offset in η̂ [N·m]
    u: np.ndarray  # C(s)'s output, the adaptive torque u [N·m]
    u_dot: np.ndarray  # du/dt [N·m/s]
    rho: float = 0.0  # ρ [rad/s]
    _x: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        rows = [np.asarray(getattr(self, name), dtype=float) for name in _FIELDS]
        shape = rows[0].shape
        for name, row in zip(_FIELDS, rows):
            if row.ndim != 1 or row.shape != shape:
                raise InvalidParameter(f"L1State.{name}", getattr(self, name), f"a 1-D array of shape {shape}")
        self._set_rows(np.array(rows), float(self.rho))  # np.array copies

    def _set_rows(self, x: np.ndarray, rho: float) -> None:
        object.__setattr__(self, "_x", frozen(x))
        for i, name in enumerate(_FIELDS):
            object.__setattr__(self, name, x[i])
        object.__setattr__(self, "rho", rho)

    @classmethod
    def initial(cls, r0: np.ndarray) -> "L1State":
        """r̂(0) = r(0), θ̂ = σ̂ = 0, C(s) at rest, ρ = 0."""
        r0 = np.asarray(r0, dtype=float)
        z = np.zeros(r0.shape)
        return cls(r0, z, z, z, z, 0.0)

    def stacked(self) -> np.ndarray:
        """x = [r̂; θ̂; σ̂; u; u̇], (5, n), read-only."""
        return self._x

    @classmethod
    def _from_stacked(cls, x: np.ndarray, rho: float) -> "L1State":
        """The state whose rows are x's, for a fresh x nobody else holds (frozen here, not copied)."""
        state = object.__new__(cls)
        state._set_rows(x, rho)
        return state


class L1Controller(JointController):
    """State predictor, projection-based adaptation of θ̂, σ̂ and C(s): ``L1Batch`` with B = 1."""

    kind = "l1"

    def __init__(self, config: ControllerConfig, n: int, dt: float):
        self._batch = L1Batch([config], n, dt)
        super().__init__(config, n, dt)

    # -- state ---------------------------------------------------------------------------------
    def reset(self, r0) -> None:
        super().reset(r0)
        self._batch.reset(np.asarray(r0, dtype=float).reshape(1, self.n))

    def reinit_predictor(self, r) -> None:
        self._batch.reinit_predictor(0, np.asarray(r, dtype=float).reshape(self.n))
        self._r_tilde = frozen(np.zeros(self.n))

    @property
    def state(self) -> L1State:
        """The whole state (immutable, a copy)."""
        return L1State._from_stacked(self._batch.x[0].copy(), float(self._batch.rho[0]))

    @state.setter
    def state(self, state: L1State) -> None:
        if not isinstance(state, L1State) or state.r_hat.shape != (self.n,):
            raise InvalidParameter("L1Controller.state", state, f"an L1State of {self.n} joints")
        self._batch.x[0] = state.stacked()
        self._batch.rho[0] = state.rho

    def set_config(self, config: ControllerConfig) -> None:
        super().set_config(config)
        self._batch.set_config(0, config)  # C(s)'s state (u, u̇) carries over: only the dynamics change

    @property
    def r_hat(self) -> np.ndarray:
        return frozen(self._batch.x[0, 0].copy())

    @property
    def theta_hat(self) -> np.ndarray:
        return frozen(self._batch.x[0, 1].copy())

    @property
    def sigma_hat(self) -> np.ndarray:
        return frozen(self._batch.x[0, 2].copy())

    @property
    def eta_hat(self) -> np.ndarray:
        x = self._batch.x[0]
        return frozen(estimate(x[1], x[2], float(self._batch.rho[0])))

    @property
    def rho(self) -> float:
        return float(self._batch.rho[0])

    # -- one sample ----------------------------------------------------------------------------
    def step(self, inp: ControlInput) -> np.ndarray:
        """One sample: r [rad/s] measured now; returns u (read-only) to hold over [t, t + dt)."""
        r = self._check_input(inp)
        u_pred = None if inp.predictor_u is None else np.asarray(inp.predictor_u, dtype=float).reshape(1, self.n)
        u, u_dot = self._batch.step(r[None], u_pred=u_pred)
        self._r_tilde = frozen(self._batch.r_tilde[0])
        self._u_rate = frozen(u_dot[0])
        u = self._u = frozen(u[0])
        return u
