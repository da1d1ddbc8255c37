"""What a simulation produces: one ``StepRecord`` per control period, and a typed ``RunResult``.

``TRAJECTORY_FIELDS`` names the per-joint arrays of a run once; the CSV and NPZ writers and the
recorder all use this list. Command following adds a ``CommandLog`` (arrays of the force sensor
and the wrist, plus the supervisor's switches).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.config import Scenario
from app.errors import RunTooLarge
from controllers import Switch

#: the memory a recorded run may take (records of every period, then the arrays built from them)
RUN_MEMORY_BUDGET_BYTES = 4 * 2**30

#: the per-joint arrays of a trajectory, each (steps, n), in the order the files write them
TRAJECTORY_FIELDS = ("q", "qd", "v", "qd_dot", "u", "u_applied", "u_total", "r", "r_tilde", "eta_hat")
#: the arrays of a command-following log, each (steps, width), in the order the files write them
COMMAND_FIELDS = ("mode", "force", "p_ee", "p_wrist", "p_wrist_hat", "ee_speed")
#: the supervisor's mode as a number in the log
MODE_CODES = {"static": 0.0, "follow": 1.0, "init": -1.0}


@dataclass(slots=True)
class CommandSample:
    """What the command-following task measured in one period (world frame, SI units)."""

    mode: float  # MODE_CODES of the mode after this period's supervisor update
    force: np.ndarray  # F_world [N] acting on the end effector
    p_ee: np.ndarray  # p_world_ee [m]
    p_wrist: np.ndarray  # p_world_wrist [m] (true)
    p_wrist_hat: np.ndarray  # the wrist estimated from the filtered force and joint angles [m]
    ee_speed: float  # |v_world_ee| [m/s] (measured)


@dataclass(slots=True)
class StepRecord:
    """What one control period produced (public joint order, copies)."""

    t: float  # [s] the period's start
    q: np.ndarray  # [rad]
    v: np.ndarray  # [rad/s] true
    qd: np.ndarray
    qd_dot: np.ndarray
    u: np.ndarray  # [N m] adaptive part computed now
    u_applied: np.ndarray  # what reached the plant's feed-forward (delayed)
    u_total: np.ndarray  # u + A_m r with the measured r
    r: np.ndarray
    r_tilde: np.ndarray
    eta_hat: np.ndarray
    command: CommandSample | None = None  # command following only


@dataclass(frozen=True)
class CommandLog:
    """Arrays of a command-following run ((steps, width) each, ``COMMAND_FIELDS``) and its switches."""

    arrays: dict[str, np.ndarray]
    switches: tuple[Switch, ...]
    final_mode: str

    @classmethod
    def from_samples(cls, samples: list[CommandSample], switches, final_mode: str) -> "CommandLog":
        k = len(samples)
        arrays = {name: np.asarray([getattr(s, name) for s in samples], dtype=float).reshape(k, -1)
                  for name in COMMAND_FIELDS}
        return cls(arrays, tuple(switches), final_mode)


@dataclass(frozen=True)
class RunningMetrics:
    """What a run that records no trajectory keeps: enough for the RMS error and the peaks."""

    sum_sq_error: np.ndarray  # Σ (q − qd)² over the periods, per joint [rad²]
    periods: int
    max_abs_u: np.ndarray  # [N m]
    max_abs_u_total: np.ndarray  # [N m]
    max_abs_r_tilde: np.ndarray  # [rad/s]


@dataclass(frozen=True)
class RunResult:
    """A finished run: its status, timing and trajectory (``TRAJECTORY_FIELDS`` arrays and ``t``)."""

    scenario: Scenario
    robot: str
    status: str  # ok | diverged
    diverged_at: float | None  # [s]
    reason: str
    sim_time: float  # [s] simulated
    wall_time: float  # [s]
    t: np.ndarray  # (steps,) [s]
    q: np.ndarray
    qd: np.ndarray
    v: np.ndarray
    qd_dot: np.ndarray
    u: np.ndarray
    u_applied: np.ndarray
    u_total: np.ndarray
    r: np.ndarray
    r_tilde: np.ndarray
    eta_hat: np.ndarray
    command: CommandLog | None = None
    running: RunningMetrics | None = None  # when the trajectory was not recorded

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def bytes_per_recorded_step(n: int, runs: int = 1) -> int:
    """What one period costs while ``runs`` runs record: the preallocated (steps, runs, n) arrays of
    ``TRAJECTORY_FIELDS``, the per-run copies made at the end, and a command sample when following."""
    fields = len(TRAJECTORY_FIELDS) + 1
    return runs * (2 * fields * 8 * n + 400)


def check_run_size(steps: int, n: int, dt: float, runs: int = 1) -> None:
    """Refuse, before it starts, a recorded run over ``RUN_MEMORY_BUDGET_BYTES`` (naming the key and the limit)."""
    need = steps * bytes_per_recorded_step(n, runs)
    if need > RUN_MEMORY_BUDGET_BYTES:
        longest = RUN_MEMORY_BUDGET_BYTES // bytes_per_recorded_step(n, runs) * dt
        raise RunTooLarge(f"duration: {steps * dt:.6g} s at dt = {dt:g} s is {steps:.3g} recorded periods "
                          + (f"x {runs} runs " if runs > 1 else "") +
                          f"(~{need / 2**30:.3g} GiB), over the {RUN_MEMORY_BUDGET_BYTES / 2**30:g} GiB budget "
                          f"of a recorded run: at most ~{longest:.4g} s at this dt")
