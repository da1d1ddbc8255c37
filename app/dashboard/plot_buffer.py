"""What the views draw: a snapshot of the scene, and a sliding window of samples for the live plots."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

PLOT_WINDOW_S = 10.0
PLOT_SAMPLE_S = 0.02  # one plot point per 20 ms of simulated time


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


class PlotBuffer:
    """A sliding window of decimated samples for the live plots."""

    def __init__(self, n: int):
        self.n = n
        size = int(PLOT_WINDOW_S / PLOT_SAMPLE_S)
        self.t = deque(maxlen=size)
        self.q = deque(maxlen=size)
        self.qd = deque(maxlen=size)
        self.u = deque(maxlen=size)
        self.r_tilde = deque(maxlen=size)
        self.force = deque(maxlen=size)
        self.speed = deque(maxlen=size)
        self._next = -math.inf

    def maybe_add(self, sim) -> None:
        rec = sim.last
        if rec is None or rec.t < self._next:
            return
        self._next = rec.t + PLOT_SAMPLE_S
        self.t.append(rec.t)
        self.q.append(rec.q)
        self.qd.append(rec.qd)
        self.u.append(rec.u)
        self.r_tilde.append(rec.r_tilde)
        self.force.append(float(np.linalg.norm(sim.force)))
        self.speed.append(sim.ee_speed)

    def arrays(self) -> dict[str, np.ndarray]:
        k = len(self.t)
        z = np.zeros((0, self.n))
        return {"t": np.array(self.t), "q": np.array(self.q).reshape(k, self.n) if k else z,
                "qd": np.array(self.qd).reshape(k, self.n) if k else z,
                "u": np.array(self.u).reshape(k, self.n) if k else z,
                "r_tilde": np.array(self.r_tilde).reshape(k, self.n) if k else z,
                "force": np.array(self.force), "speed": np.array(self.speed)}
