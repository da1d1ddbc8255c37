"""A simulated run just past the margin, from the equilibrium, against the linear growth rate.

The settled undelayed run is forked, put at the equilibrium (z*, s*) (``linear.equilibrium``), its
delay set to ``delay_s``, started along the dominant root's eigenvector (``kick`` in size), and run for
``periods`` periods of its oscillation; the envelope of ‖r‖∞ (its peak in each period) grows as e^{σ t} with σ the linear
loop's growth rate at that delay while ‖r‖∞ stays below ρ (the running max does not move).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from app.errors import AppError

from scipy.sparse.linalg import eigs

from .delay_register import growth_rate, register_matrix, roots_near
from .engine_state import set_states
from .jacobian import PeriodMap, reduction
from .settle import StaticHold


@dataclasses.dataclass(frozen=True, eq=False)
class Envelope:
    t: np.ndarray  # [s] window ends
    peak: np.ndarray  # [rad/s] max ‖r‖∞ in each window
    rate: float  # [1/s] fitted growth rate of the envelope (log-linear fit of the second half)
    rho_moved: bool  # the running max rose during the run (the linear regime was left)
    linear_rate: float  # [1/s] the linear loop's growth rate of the root the run started along


def simulated_envelope(hold: StaticHold, z_star: np.ndarray, s_star: np.ndarray, pm: PeriodMap, delay_s: float,
                       periods: int = 12, kick: float = 1e-5) -> Envelope:
    """``periods`` periods of the dominant root's oscillation from the equilibrium, started along that
    root's eigenvector (state and delay register) scaled to ``kick``; one window a period."""
    sim = hold.sim.fork()
    engine = sim.engine
    d = int(round(delay_s / sim.dt))
    M = register_matrix(pm, d)
    lam, vecs = eigs(M.astype(complex), k=4, sigma=1.0 + 0.05j, return_eigenvectors=True)
    lam_all = roots_near(pm, d, complex(np.exp(1j * 8.0 * sim.dt)), k=6)
    j = int(np.argmax(np.abs(lam)))
    if np.max(np.abs(lam_all)) > abs(lam[j]) + 1e-9:  # the shift found a smaller root: use the largest near the crossing
        lam, vecs = eigs(M.astype(complex), k=1, sigma=lam_all[np.argmax(np.abs(lam_all))], return_eigenvectors=True)
        j = 0
    v = vecs[:, j] * np.exp(-1j * np.angle(vecs[np.argmax(np.abs(vecs[:, j])), j]))
    v = kick * v.real / np.max(np.abs(v.real))
    Nr, m = pm.A.shape[0], pm.B.shape[1]
    E, _ = reduction(engine.kind, engine.n, float(engine.controller.rho[0]))
    line = engine.delay
    line._buf = np.repeat(s_star[None, None], d + 1, axis=0)
    line.capacity, line._i = d + 1, 0
    sim.set_delay(d * sim.dt)
    for jj in range(1, d + 1):  # s_{k−j} sits where the push j periods ago wrote
        line._buf[(line._i - jj) % line.capacity, 0] = s_star + v[Nr + (jj - 1) * m:Nr + jj * m]
    set_states(engine, (z_star + E @ v[:Nr])[None])
    rho0 = float(engine.controller.rho[0])
    omega = abs(np.angle(lam[j])) / sim.dt
    per = int(round(2.0 * np.pi / omega / sim.dt))
    peaks, times = [], []
    for _ in range(periods):
        peak = 0.0
        for _ in range(per):
            rec = sim.step()
            if rec is None:
                raise AppError(f"growth check: the run diverged at t = {sim.t:.3g} s")
            peak = max(peak, float(np.abs(rec.r).max()))
        peaks.append(peak)
        times.append(sim.t - hold.sim.t)
    t, p = np.array(times), np.array(peaks)
    rate = float(np.polyfit(t[1:], np.log(p[1:]), 1)[0])
    return Envelope(t, p, rate, bool(engine.controller.rho[0] > rho0), growth_rate(lam[j], sim.dt))
