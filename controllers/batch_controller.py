"""The controller interface the engine calls (``app/sim/engine.py``): B runs of one law in lockstep.

Every controller type implements ``BatchController`` (``L1Batch``, ``MRACBatch``, ``L1PCBatch``,
``PDBatch``, ``ReferenceBatch``, ``ComputedTorqueBatch``, ``SlotineLiBatch``); a single run is a
batch of one (B = 1), the same code. A law of your own plugs into the engine by implementing it
(``examples/custom_controller.py``; ``BatchSimulation.set_controller`` takes an instance).

Per control period the engine forms r = ė + Λ e (B, n) [rad/s] and calls ``step``, which returns
the adaptive part u [N m] (B, n) and its rate u̇ [N m/s] to hold (ramped) over [t, t + dt); the
plant closes u_T = u + g r with g = ``servo_gains()`` continuously (eq. 5 of docs/model.md: g = A_m
for L1). What a controller needs beyond r is declared by two flags: ``needs_true_f`` (the engine
passes the true uncertainty f of ṙ = A_m r + u − f, known in simulation only) and ``needs_model``
(the constructor takes a model source, ``dynamics_model.DynamicsSource``, and ``step`` reads the
joint state, a ``JointState``). Arrays that ``step``, ``u_now`` and ``eta_hat`` return are the
caller's: writing to them leaves the controller unchanged and later steps do not change them.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .controller_config import ControllerConfig
from .dynamics_model import JointState
from .errors import InvalidParameter


@runtime_checkable
class BatchController(Protocol):
    """B runs of one controller type, each with its own ``ControllerConfig`` (arrays (B, n))."""

    kind: str  # the type's name (``controller.type``)
    needs_true_f: bool  # True: ``step`` reads ``f_true``, which the engine then supplies
    needs_model: bool  # True: built with a model source; ``step`` reads ``joint``
    B: int  # runs
    n: int  # joints
    dt: float  # [s] the control period
    configs: list[ControllerConfig]  # each run's parameters, as last set
    r_tilde: np.ndarray  # r̃ = r̂ − r [rad/s] of the last sample (B, n); zeros without a predictor

    def reset(self, r0: np.ndarray, runs=slice(None)) -> None:
        """Start ``runs`` over from r(0) = r0 (B, n): estimates and filter states at rest."""

    def reinit_predictor(self, k: int, r: np.ndarray) -> None:
        """Set run k's predicted r̂ = r (n,): a switch to static positioning makes r jump, r̃ must not."""

    def set_config(self, k: int, config: ControllerConfig) -> None:
        """Change run k's parameters live; its estimates and filter state carry over."""

    def step(self, r: np.ndarray, *, u_pred: np.ndarray | None = None, f_true: np.ndarray | None = None,
             active: np.ndarray | None = None, joint: JointState | None = None) -> tuple[np.ndarray, np.ndarray]:
        """One sample of every active run (``active``: a (B,) mask, None: all; the others keep their
        state): r (B, n) measured now → (u, u̇) (B, n). ``u_pred`` (B, n): the u each predictor sees
        (None: its own; the delayed u when the delay is in the predictor)."""

    def u_now(self) -> np.ndarray:
        """The u the next ``step`` returns, (B, n) (the delay line's predictor input reads it)."""

    def eta_hat(self) -> np.ndarray:
        """The estimate η̂ of f [N m] (B, n); zeros for a law without one."""

    def servo_gains(self) -> np.ndarray:
        """g (B,) [N m s/rad]: the torque-level gain on r the plant closes continuously (u_T = u + g r)."""


def check_rows(what: str, a: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """``a`` if it is an array of ``shape`` (B, n), else InvalidParameter naming ``what``."""
    if getattr(a, "shape", None) != shape:
        raise InvalidParameter(what, a, f"an array of shape {shape}")
    return a
