"""The delay margin at a static hold: the sampled loop's Jacobian at its equilibrium, the delay
appended as a shift register, and its continuous-time limit.

``static_margin(scenario)``: settle the undelayed run (``settle``), refine the equilibrium by
Newton's method on the one-period map (the settled run approaches it only as e^{−t/1 s}), take the
map's Jacobian there (``jacobian``), find the first gain crossing of the broken loop's eigen-loops
(``eigenloops``), and check it with the roots of the loop at the two whole-period delays around it
(``delay_register``: bisection on d when the check fails).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from app.errors import AppError

from .delay_register import DENSE_MAX, growth_rate, root_newton, roots_near, spectral_radius
from .eigenloops import Crossing, crossings, first_crossing, grid
from .engine_state import break_loop, get_rho, get_state, read_sent
from .jacobian import PeriodMap, period_map, reduction

NEWTON_STEPS = 5


@dataclasses.dataclass(frozen=True)
class LoopMargin:
    """The delay margin of one linear loop: sampled (dt [s]) or continuous (dt None)."""

    margin: float  # [s] (inf: no crossing up to the grid's end; 0: unstable undelayed)
    crossing: Crossing | None
    undelayed_radius: float  # spectral radius (sampled) or largest real part [1/s] (continuous) without delay
    checked: str = ""  # how the crossing was checked against the loop's roots
    growth: tuple = ()  # ((delay [s], growth rate [1/s], frequency [rad/s]), ...)


def sampled_margin(pm: PeriodMap, growth_at=(1.05, 1.25)) -> LoopMargin:
    """The sampled loop's margin (``eigenloops``), checked at the whole-period delays around it."""
    dt = pm.dt
    rad0 = float(np.max(np.abs(np.linalg.eigvals(pm.closed()))))
    if rad0 >= 1.0:
        return LoopMargin(0.0, None, rad0, "unstable without delay")
    first = first_crossing(crossings(pm.A, pm.B, pm.C, pm.D, grid(dt), dt))
    if first is None:
        return LoopMargin(math.inf, None, rad0, "no gain crossing below the Nyquist frequency")
    d_star = first.delay / dt
    z0 = complex(np.exp(1j * first.omega * dt))

    def root(d: int) -> complex:
        """The root that crossed: Newton from the crossing point (shift-invert where Newton fails)."""
        z = root_newton(pm, d, z0)
        if z is None:
            near = roots_near(pm, d, z0)
            z = near[np.argmax(np.abs(near))]
        return z

    def radius(d: int) -> float:
        if pm.A.shape[0] + d * pm.B.shape[1] <= DENSE_MAX:
            return spectral_radius(pm, d)
        return abs(root(d))

    lo, hi = math.floor(d_star), math.floor(d_star) + 1
    r_lo, r_hi = radius(lo), radius(hi)
    how = "all roots" if pm.A.shape[0] + hi * pm.B.shape[1] <= DENSE_MAX else "the crossing root, by Newton"
    checked = f"spectral radius {r_lo:.6f} at {lo} periods, {r_hi:.6f} at {hi} ({how})"
    margin = first.delay
    if not (r_lo < 1.0 <= r_hi):  # the crossing does not bracket: bisection on d by the roots
        lo, hi = 0, max(hi, 1)
        while radius(hi) < 1.0:
            lo, hi = hi, 2 * hi
            if hi * dt > 5.0:
                return LoopMargin(math.inf, first, rad0, "bounded up to 5 s of delay (bisection)")
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
        margin = lo * dt
        checked = f"crossing did not bracket; bisection on d: stable at {lo}, unstable at {hi} periods"
    rates = []
    for f in growth_at:
        d = max(1, int(round(margin * f / dt)))
        zmax = root(d)
        rates.append((d * dt, growth_rate(zmax, dt), float(abs(np.angle(zmax)) / dt)))
    return LoopMargin(margin, first, rad0, checked, tuple(rates))


def continuous_margin(A, B, C, D) -> LoopMargin:
    """The continuous loop's margin: τ = mod(arg λ_i, 2π) / ω at the first gain crossing."""
    re0 = float(np.max(np.linalg.eigvals(A + B @ np.linalg.solve(np.eye(D.shape[0]) - D, C)).real))
    if re0 >= 0.0:
        return LoopMargin(0.0, None, re0, "unstable without delay")
    first = first_crossing(crossings(A, B, C, D, grid(None), None))
    if first is None:
        return LoopMargin(math.inf, None, re0, "no gain crossing up to 1e4 rad/s")
    return LoopMargin(first.delay, first, re0, "continuous: eigen-loop crossing")


def equilibrium(sim, steps: int = NEWTON_STEPS, tol: float = 1e-12):
    """(z*, w*, PeriodMap, broken engine, residual) of ``sim``'s settled state, refined by Newton's
    method on the fixed point of the one-period map in reduced coordinates."""
    engine = sim.fork().engine
    break_loop(engine)
    z = get_state(engine, 0)
    w = read_sent(engine)[0]  # the period just stepped sent s*, which the undelayed plant received
    rho = get_rho(engine, 0)
    kind, n = engine.kind, engine.n
    E, R = reduction(kind, n, rho)
    from .jacobian import step_columns  # noqa: PLC0415 - (one module: the map and its Jacobian)
    residual = math.inf
    for _ in range(steps + 1):
        pm = period_map(engine, z, w, rho)
        z1, s1 = step_columns(engine, z[None], w[None], rho)
        dy = np.concatenate((R @ (z1[0] - z), s1[0] - w))
        residual = float(np.max(np.abs(dy)))
        if residual < tol:
            break
        Nr, m = pm.A.shape[0], pm.B.shape[1]
        J = np.block([[pm.A, pm.B], [pm.C, pm.D]])
        step = np.linalg.solve(np.eye(Nr + m) - J, dy)
        z = z + E @ step[:Nr]
        w = w + step[Nr:]
    if residual > 1e-6:
        raise AppError(f"margin: the equilibrium did not converge (residual {residual:.2g} after Newton)")
    return z, w, pm, engine, residual
