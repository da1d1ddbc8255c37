"""A periodic reference's orbit and the one-period maps' Jacobians along it.

The orbit is a settled period of the undelayed run (``settle_orbit``): the run goes on for
``periods`` reference periods with ρ held (its own running max, or the ρ asked for), then one more
period is recorded: the full state at the start of each control period and the signal sent, which
the undelayed plant receives. The reference period T = 2π/ω is rounded to whole control periods
(3π s is 9424.78 periods of 1 ms: the phase slips 0.2 ms a period; ``residual`` says how far the
recorded period is from closing). ``orbit_maps`` then takes the Jacobian of every period of the
orbit by central differences, the perturbed states being the runs of one batch.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from app.config import Scenario
from app.errors import AppError
from app.sim.batch_run import tracking_source
from app.sim.engine import BatchSimulation

from .engine_state import break_loop, get_rho, get_states, projection_active, read_sent, set_rho
from .jacobian import jacobian_from, perturbations, reduction, step_columns
from .settle import NotSettled, live_simulation, undelayed


@dataclasses.dataclass(frozen=True, eq=False)
class Orbit:
    """One recorded period: states Z (P, N) and sent = received signals W (P, m) from period k0 on."""

    Z: np.ndarray
    W: np.ndarray
    k0: int
    dt: float  # [s]
    rho: float
    residual: float  # largest scaled |z(k0 + P) − z(k0)|
    projection_active: bool

    @property
    def steps(self) -> int:
        return self.Z.shape[0]


def period_steps(scenario: Scenario) -> int:
    """The reference period in whole control periods (a step has none: refuse)."""
    ref = scenario.reference
    if ref.type == "switching-task" or ref.omega <= 0.0 or ref.type == "step":
        raise AppError(f"{scenario.name}: not a periodic reference (reference.type {ref.type!r}): "
                       "use the linear method (--method linear) for a static hold")
    return int(round(2.0 * math.pi / ref.omega / scenario.sim.dt))


def settle_orbit(scenario: Scenario, rho: float | None = None, periods: int = 2, steps: int | None = None,
                 robot=None) -> Orbit:
    """Run undelayed ``periods`` periods (ρ held at ``rho`` from the first period on, if given), record one."""
    if scenario.noise.velocity > 0.0 or scenario.base_motion.enabled:
        raise NotSettled(f"{scenario.name}: velocity noise or base motion: no periodic orbit of the reference "
                         "alone (turn them off)", math.nan, 0.0)
    P = period_steps(scenario) if steps is None else int(steps)
    sim = live_simulation(scenario, robot)
    engine = sim.engine
    for _ in range(periods * P):
        sim.step()
        if rho is not None:
            set_rho(engine, rho)
        if sim.status != "ok":
            raise NotSettled(f"{scenario.name}: the undelayed run diverged at t = {sim.t:.3g} s ({sim.reason})",
                             math.nan, sim.t)
    k0 = engine.k
    held = get_rho(engine, 0) if rho is None else float(rho)
    Z, W = [], []
    for _ in range(P):
        Z.append(get_states(engine)[0])
        sim.step()
        set_rho(engine, held)
        W.append(read_sent(engine)[0])
    z_end = get_states(engine)[0]
    residual = float(np.max(np.abs(z_end - Z[0]) / (1.0 + np.abs(Z[0]))))
    return Orbit(np.array(Z), np.array(W), k0, engine.dt, held, residual, projection_active(engine, 0))


@dataclasses.dataclass(frozen=True, eq=False)
class OrbitMaps:
    """The reduced Jacobians of every period of an orbit: A (P, N, N), B (P, N, m), C (P, m, N), D (P, m, m)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float


def orbit_maps(scenario: Scenario, orbit: Orbit, robot=None) -> OrbitMaps:
    """Central differences of each period of ``orbit`` through one batch of 2 (N + m) perturbed runs."""
    N, m = orbit.Z.shape[1], orbit.W.shape[1]
    sc = undelayed(scenario)
    probe = live_simulation(scenario, robot)
    B_runs = 2 * (N + m)
    engine = BatchSimulation([sc] * B_runs, probe.robot, tracking_source(probe.robot), delay_capacity_s=sc.sim.dt)
    break_loop(engine)
    E, R = reduction(engine.kind, engine.n, orbit.rho)
    Nr = E.shape[1]
    As, Bs = np.empty((orbit.steps, Nr, Nr)), np.empty((orbit.steps, Nr, m))
    Cs, Ds = np.empty((orbit.steps, m, Nr)), np.empty((orbit.steps, m, m))
    for k in range(orbit.steps):
        P, h = perturbations(orbit.Z[k], orbit.W[k])
        engine.k = orbit.k0 + k
        Zn, Sn = step_columns(engine, P[:, :N], P[:, N:], orbit.rho)
        J = jacobian_from(np.concatenate((Zn, Sn), axis=1), h)
        As[k], Bs[k] = R @ J[:N, :N] @ E, R @ J[:N, N:]
        Cs[k], Ds[k] = J[N:, :N] @ E, J[N:, N:]
    return OrbitMaps(As, Bs, Cs, Ds, orbit.dt)
