"""What every joint controller takes and gives: ``step(ControlInput) -> u``, then u_T = u + A_m r.

The torque split u_T = u + A_m r is eq. 5 of ``docs/model.md``: every controller returns only the
adaptive part u [N·m]; ``total_torque`` adds the A_m r action. Arrays a controller returns (from
``step`` or a property) are read-only and never change afterwards, so a caller may keep them
without copying, and writing to them raises instead of altering the controller.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameter, check_positive
from .controller_config import ControllerConfig


def frozen(a: np.ndarray) -> np.ndarray:
    """``a`` itself, marked read-only (for arrays the controller never writes to again)."""
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)  # eq on arrays would be ambiguous
class ControlInput:
    """What a controller reads at one sample. Arrays are held by reference: controllers only read them."""

    r: np.ndarray
    """Filtered tracking error r = ė + Λ e [rad/s], e = q − qd, measured at this sample (n,)."""

    f_true: np.ndarray | None = None
    """The true uncertainty f of ṙ = A_m r + u − f (n,), known in simulation only; read only by
    controllers with ``needs_true_f`` (the reference system), ignored by the others."""

    predictor_u: np.ndarray | None = None
    """The torque u the state predictor sees (n,), e.g. the delayed u the plant receives;
    None: the predictor sees the controller's own u."""


class JointController(abc.ABC):
    """Common interface: ``step(ControlInput)`` returns the adaptive part u; u_T = u + A_m r.

    The read-only outputs of the last sample: ``u``, ``u_rate``, ``eta_hat``, ``r_tilde``.
    """

    kind = "base"
    needs_true_f: bool = False  # True: step reads ControlInput.f_true, which the caller must supply

    def __init__(self, config: ControllerConfig, n: int, dt: float):
        if int(n) < 1:
            raise InvalidParameter("n", n, "at least one joint")
        self.config = config
        self.n = int(n)
        self.dt = check_positive("dt", dt)  # [s]
        self.reset(np.zeros(self.n))

    def reset(self, r0) -> None:
        """Start over from r(0) = r0: zero estimates and filter state."""
        zeros = frozen(np.zeros(self.n))
        self._u = zeros
        self._u_rate = zeros
        self._eta = zeros
        self._r_tilde = zeros

    def reinit_predictor(self, r) -> None:
        """Set r̂ = r (a switch to static positioning makes r jump; r̃ must not)."""

    def set_config(self, config: ControllerConfig) -> None:
        """Change parameters live, keeping the estimates and filter state."""
        self.config = config

    def total_torque(self, u: np.ndarray, r: np.ndarray) -> np.ndarray:
        """u_T = u + A_m r [5] (a new array)."""
        return u + self.config.a_m * np.asarray(r, dtype=float)

    @property
    def u(self) -> np.ndarray:
        """The adaptive torque u [N·m] returned by the last step (read-only)."""
        return self._u

    @property
    def u_rate(self) -> np.ndarray:
        """du/dt at the sample (C(s)'s output is continuous: the plant may ramp u over the sample)."""
        return self._u_rate

    @property
    def eta_hat(self) -> np.ndarray:
        """η̂, the estimate of f that C(s) filters into u (read-only)."""
        return self._eta

    @property
    def r_tilde(self) -> np.ndarray:
        """Prediction error r̃ = r̂ − r at the last sample (read-only)."""
        return self._r_tilde

    @abc.abstractmethod
    def step(self, inp: ControlInput) -> np.ndarray:
        """One sample: ``inp`` measured now; returns u [N·m] (read-only) to hold over [t, t + dt)."""

    def _check_input(self, inp: ControlInput) -> np.ndarray:
        """inp.r as a float array of shape (n,), or InvalidParameter."""
        if not isinstance(inp, ControlInput):
            raise InvalidParameter("step(inp)", inp, "a ControlInput")
        r = np.asarray(inp.r, dtype=float)
        if r.shape != (self.n,):
            raise InvalidParameter("ControlInput.r", inp.r, f"an array of shape ({self.n},)")
        return r
