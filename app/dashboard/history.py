"""The live run's bounded history: what was shown (frames), and enough to rebuild its exact state at
any of those frames (snapshots and the inputs applied since).

- Frames: one per plot sample (``PLOT_SAMPLE_S`` of simulated time) over the last ``HISTORY_S``:
  the poses of the arm and the ghost, the wrist and the force, as the scene draws them.
- Snapshots: a ``Simulation.fork`` every ``SNAPSHOT_S`` of simulated time (and at each restart).
- Inputs: every call the loop makes on the main run between periods (a wrist position, the wrist
  attached or not, a live settings change, a step of the delay ramp), as a function of the run, with
  the period it was applied at and the settings in force after it.

The run is deterministic given its inputs, so ``state_at(k)`` forks the last snapshot at or before
period k and steps it to k, applying the logged inputs at their periods: bit for bit the state the
live run had there. Memory: at most ``HISTORY_S / SNAPSHOT_S + 2`` snapshots (a fork of the paper
arm's run holds ~21 kB of arrays, the panda's ~48 kB), the inputs since the oldest, and 1500
frames; the arrays measured after 40 s (``memory_bytes``): 0.72 MB for the paper arm, 1.6 MB for
the panda; the bound tested is 5 MB. Reaching a frame re-simulates at most ``SNAPSHOT_S``.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Callable

import numpy as np

from app.errors import AppError
from app.sim import Simulation

from .plot_buffer import PLOT_SAMPLE_S, Snapshot

HISTORY_S = 30.0  # [s] of simulated time one can rewind
SNAPSHOT_S = 1.0  # [s] between full-state snapshots: at most this much is re-simulated to reach a frame


@dataclass(frozen=True)
class Frame:
    """What the scene showed at period ``k`` (``snap``), and the settings then in force.

    The snapshot is the state after step k (``snap.t`` = k dt); the plot sample taken with it is the
    record of period k − 1 (q at its start, the u applied during it), stamped (k − 1) dt as in
    ``l1arm run``'s CSV. So a rewound chart ends one control period (1 ms) before the arm's time: both
    are exact, the record is of the period that led to the state shown.
    """

    k: int
    snap: Snapshot
    settings: object


@dataclass(frozen=True)
class _Input:
    seq: int
    k: int
    apply: Callable[[Simulation], None]
    settings: object  # in force after it


@dataclass(frozen=True)
class _Fork:
    seq: int  # inputs numbered from here on are not in it
    sim: Simulation
    settings: object


class History:
    """Explicit state: the frames, snapshots and inputs of the last ``HISTORY_S`` of the live run."""

    def __init__(self, history_s: float = HISTORY_S, snapshot_s: float = SNAPSHOT_S):
        self.history_s, self.snapshot_s = float(history_s), float(snapshot_s)
        self.frames: deque[Frame] = deque(maxlen=int(math.ceil(history_s / PLOT_SAMPLE_S)) + 1)  # and ≤ history_s
        self._forks: deque[_Fork] = deque()
        self._inputs: deque[_Input] = deque()
        self._seq = 0

    def restart(self, sim: Simulation, settings) -> None:
        """A new run (Reset, a new task or robot, a branch): forget everything, keep its start."""
        self.frames.clear()
        self._forks.clear()
        self._inputs.clear()
        self._fork(sim, settings)

    # -- recording (the simulation thread) -----------------------------------------------------------
    def applied(self, sim: Simulation, apply: Callable[[Simulation], None], settings) -> None:
        """Log an input the loop applies to ``sim`` now (call it after applying it)."""
        self._inputs.append(_Input(self._seq, sim.k, apply, settings))
        self._seq += 1

    def before_step(self, sim: Simulation, settings) -> None:
        """A snapshot if the last is ``snapshot_s`` old (call before stepping ``sim``)."""
        if not self._forks or (sim.k - self._forks[-1].sim.k) * sim.dt >= self.snapshot_s - 1e-9:
            self._fork(sim, settings)

    def add_frame(self, k: int, snap: Snapshot, settings) -> None:
        if self.frames and k <= self.frames[-1].k:
            return
        self.frames.append(Frame(k, snap, settings))
        while self.frames[0].snap.t < snap.t - self.history_s - 1e-9:
            self.frames.popleft()
        self._trim()

    def _fork(self, sim: Simulation, settings) -> None:
        self._forks.append(_Fork(self._seq, sim.fork(), settings))
        self._trim()

    def _trim(self) -> None:
        """Keep the last snapshot at or before the oldest frame, and the inputs after it."""
        oldest = self.frames[0].k if self.frames else self._forks[-1].sim.k
        while len(self._forks) > 1 and self._forks[1].sim.k <= oldest:
            self._forks.popleft()
        while self._inputs and self._inputs[0].seq < self._forks[0].seq:
            self._inputs.popleft()

    # -- rewinding ---------------------------------------------------------------------------------
    def frame_at(self, t: float) -> Frame | None:
        """The last frame at or before ``t`` [s] (the first one if ``t`` is older)."""
        if not self.frames:
            return None
        times = np.fromiter((f.snap.t for f in self.frames), float, len(self.frames))
        return self.frames[max(0, int(np.searchsorted(times, t + 1e-9)) - 1)]

    def state_at(self, k: int) -> tuple[Simulation, object]:
        """(a new Simulation in the exact state of period ``k``, the settings in force there)."""
        base = next((f for f in reversed(self._forks) if f.sim.k <= k), None)
        if base is None:
            raise AppError(f"history: expected a period at or after {self._forks[0].sim.k}, got {k}")
        sim, settings = base.sim.fork(), base.settings
        pending = [i for i in self._inputs if i.seq >= base.seq and i.k < k]
        at = 0
        while True:
            while at < len(pending) and pending[at].k == sim.k:
                pending[at].apply(sim)
                settings = pending[at].settings
                at += 1
            if sim.k >= k:
                return sim, settings
            sim.step()

    def inputs_after(self, k: int) -> list[tuple[int, Callable[[Simulation], None]]]:
        """The inputs applied at period ``k`` or later, in order: (period, function of the run)."""
        return [(i.k, i.apply) for i in self._inputs if i.k >= k]

    def truncate(self, k: int) -> None:
        """Forget what came after period ``k`` (a branch replaces it)."""
        while self.frames and self.frames[-1].k > k:
            self.frames.pop()
        while len(self._forks) > 1 and self._forks[-1].sim.k > k:
            self._forks.pop()
        while self._inputs and self._inputs[-1].k >= k:
            self._inputs.pop()

    @property
    def span_s(self) -> float:
        """[s] how far back one can rewind now."""
        return self.frames[-1].snap.t - self.frames[0].snap.t if len(self.frames) > 1 else 0.0

    def memory_bytes(self) -> int:
        """[B] the arrays the history holds (snapshots' arrays counted by walking each fork)."""
        total = 0
        for f in self._forks:
            total += _array_bytes(f.sim, f.sim.robot)
        per_frame = sum(a.nbytes for a in _snap_arrays(self.frames[-1].snap)) if self.frames else 0
        return total + per_frame * len(self.frames)


def _snap_arrays(snap: Snapshot) -> list[np.ndarray]:
    return [a for a in (snap.q_pin, snap.p_ee, snap.p_wrist, snap.force, snap.ghost_q_pin) if a is not None]


def _array_bytes(obj, skip, seen=None) -> int:
    seen = set() if seen is None else seen
    if id(obj) in seen or obj is skip:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    items = list(vars(obj).values()) if hasattr(obj, "__dict__") else \
        list(obj.values()) if isinstance(obj, dict) else list(obj) if isinstance(obj, (list, tuple, deque)) else []
    return sum(_array_bytes(v, skip, seen) for v in items)
