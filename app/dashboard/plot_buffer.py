"""What the views draw: a snapshot of the scene, and a bounded ring of samples for the live plots.

The ring holds the longest plot window (``MAX_WINDOW_S``) at one sample per ``PLOT_SAMPLE_S`` of
simulated time, whatever the run's length: the dashboard's live state never grows. What is sent
to a browser is a window of it decimated to at most ``MAX_POINTS`` points, as float32. The
ghost's tracking error and torque are columns of the same ring (NaN where no ghost ran).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

import numpy as np

WINDOWS_S = (5.0, 10.0, 30.0)  # the plot window choices [s]
MAX_WINDOW_S = max(WINDOWS_S)
PLOT_SAMPLE_S = 0.02  # [s] one ring sample per 20 ms of simulated time
MAX_POINTS = 200  # points per series sent to a browser, whatever the window
PLOT_UPDATE_BYTES = 14_000  # [B] float32 payload of one update of all the charts (t sent once per chart)


def points_for(n: int, ghost: bool = False) -> int:
    """Points per series for an n-joint arm: the charts carry 8 + 4 n float32 columns in all
    (q/qd 1 + 2n, u 1 + n, force 5, r̃ 1 + n), 9 + 7 n with the ghost (its u: n more; the error
    chart 1 + 2n), kept to ``PLOT_UPDATE_BYTES`` per update (at least 100)."""
    columns = 9 + 7 * n if ghost else 8 + 4 * n
    return int(min(MAX_POINTS, max(100, PLOT_UPDATE_BYTES // (4 * columns))))


@dataclass
class Snapshot:
    """What the views draw (all copies; public joint order unless named _pin)."""

    t: float
    q_pin: np.ndarray
    p_ee: np.ndarray
    p_wrist: np.ndarray | None
    force: np.ndarray
    attached: bool
    mode: str
    ghost_q_pin: np.ndarray | None = None  # the ghost's pose (None: no ghost)
    push: np.ndarray | None = None  # [N] the push under way at the end effector (None: none)
    pull: tuple[np.ndarray, np.ndarray] | None = None  # (p_grab [m], F [N]) of a Ctrl-drag under way


class PlotBuffer:
    """A fixed-size ring of decimated samples: t, q, qd, u, r̃ (n each), |F|, |v_ee|, and the ghost's
    q − qd and u (n each)."""

    def __init__(self, n: int):
        self.n = n
        self.size = int(round(MAX_WINDOW_S / PLOT_SAMPLE_S))
        self._cols = 1 + 4 * n + 2 + 2 * n  # t | q | qd | u | r̃ | |F| | |v_ee| | ghost q − qd | ghost u
        self._ring = np.zeros((self.size, self._cols))
        self._count = 0  # samples written so far (the ring keeps the last ``size``)
        self._next = -math.inf

    def __len__(self) -> int:
        return min(self._count, self.size)

    def maybe_add(self, sim, ghost=None) -> bool:
        """Sample the main run (and ``ghost``, a Simulation in lockstep, where it has this period);
        whether a sample was taken."""
        rec = sim.last
        if rec is None or rec.t < self._next:
            return False
        self._next = rec.t + PLOT_SAMPLE_S
        n = self.n
        row = self._ring[self._count % self.size]
        row[0] = rec.t
        row[1:1 + n] = rec.q
        row[1 + n:1 + 2 * n] = rec.qd
        row[1 + 2 * n:1 + 3 * n] = rec.u
        row[1 + 3 * n:1 + 4 * n] = rec.r_tilde
        f = sim.force
        row[1 + 4 * n] = math.sqrt(float(f @ f))
        row[2 + 4 * n] = sim.ee_speed
        g = ghost.last if ghost is not None else None
        if g is not None and g.t == rec.t:
            row[3 + 4 * n:3 + 5 * n] = g.q - g.qd
            row[3 + 5 * n:] = g.u
        else:  # no ghost, or a frozen one: a gap in its lines
            row[3 + 4 * n:] = math.nan
        self._count += 1
        return True

    def truncate(self, t: float) -> None:
        """Forget the samples after ``t`` [s] (a branch of the run replaces them)."""
        rows = self._ordered()
        rows = rows[rows[:, 0] <= t].copy()
        self._ring[:len(rows)] = rows
        self._count = len(rows)
        self._next = (rows[-1, 0] if len(rows) else -math.inf) + PLOT_SAMPLE_S

    def _ordered(self) -> np.ndarray:
        k = len(self)
        if self._count <= self.size:
            return self._ring[:k]
        start = self._count % self.size
        return np.concatenate((self._ring[start:], self._ring[:start]))

    def window(self, window_s: float, max_points: int | None = MAX_POINTS,
               end: float | None = None) -> dict[str, np.ndarray]:
        """The last ``window_s`` [s] (up to ``end`` [s] if given: a rewound instant), every ``stride``-th
        sample so that at most ``max_points`` remain (None: all), as float32 columns: t, q, qd, u,
        r_tilde, ghost_e, ghost_u (k × n), force, speed (k)."""
        rows = self._ordered()
        if end is not None:
            rows = rows[rows[:, 0] <= end + 1e-9]
        if len(rows):
            rows = rows[rows[:, 0] >= rows[-1, 0] - window_s]
        if max_points is not None and len(rows) > max_points:
            stride = math.ceil(len(rows) / max_points)
            rows = rows[::-1][::stride][::-1]  # keep the newest sample
        n = self.n
        a = rows.astype(np.float32)
        return {"t": a[:, 0], "q": a[:, 1:1 + n], "qd": a[:, 1 + n:1 + 2 * n], "u": a[:, 1 + 2 * n:1 + 3 * n],
                "r_tilde": a[:, 1 + 3 * n:1 + 4 * n], "force": a[:, 1 + 4 * n], "speed": a[:, 2 + 4 * n],
                "ghost_e": a[:, 3 + 4 * n:3 + 5 * n], "ghost_u": a[:, 3 + 5 * n:]}

    def csv_text(self, window_s: float) -> str:
        """The window at full ring resolution as CSV, one header line naming every column and unit."""
        rows = self._ordered()
        if len(rows):
            rows = rows[rows[:, 0] >= rows[-1, 0] - window_s]
        n = self.n
        names = (["t [s]"] + [f"q{j + 1} [rad]" for j in range(n)] + [f"qd{j + 1} [rad]" for j in range(n)]
                 + [f"u{j + 1} [N m]" for j in range(n)] + [f"r_tilde{j + 1} [rad/s]" for j in range(n)]
                 + ["|F| [N]", "|v_ee| [m/s]"] + [f"ghost_e{j + 1} [rad]" for j in range(n)]
                 + [f"ghost_u{j + 1} [N m]" for j in range(n)])
        out = io.StringIO()
        out.write(",".join(names) + "\n")
        np.savetxt(out, rows, delimiter=",", fmt="%.9g")
        return out.getvalue()
