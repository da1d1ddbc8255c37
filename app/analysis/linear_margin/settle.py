"""The equilibrium of a static hold: the scenario run undelayed until its state stops moving.

At a static hold (a constant reference: the step's target, static positioning) the settled
closed loop is an equilibrium of the one-period map. The run goes on in chunks until the state's
largest change over one period, scaled by (1 + |z|), falls below ``tol`` (``residual``), or
fails with a clear error naming the residual: then it is not a static hold (a moving reference,
noise, base motion, or a run that has not settled by ``max_time``). ``settle_many`` settles many
holds (a map's cells) in one batch.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from app.config import Scenario
from app.errors import AppError
from app.sim.simulation import Simulation

from .engine_state import check_supported, get_rho, get_state, get_states, projection_active, read_sent, set_applied, \
    set_rho, set_states

TOL = 1e-9  # largest scaled change of the state over one period at an equilibrium
CHUNK_S = 0.25  # [s] between checks


class NotSettled(AppError):
    """The run did not reach an equilibrium: carries the residual and the time reached."""

    def __init__(self, message: str, residual: float, t: float):
        super().__init__(message)
        self.residual, self.t = residual, t


def undelayed(scenario: Scenario) -> Scenario:
    return dataclasses.replace(scenario, delay=dataclasses.replace(scenario.delay, seconds=0.0))


def live_simulation(scenario: Scenario, robot=None) -> Simulation:
    """The scenario's simulation, undelayed, keeping one period of command history (so that the
    loop can be broken at the delayed signal: ``engine_state.break_loop``)."""
    check_supported(scenario.controller.type)
    return Simulation(undelayed(scenario), robot, delay_capacity_s=scenario.sim.dt)


def step_residual(sim: Simulation) -> float:
    """The largest scaled change of the full state over one period (steps the simulation once)."""
    z0 = get_state(sim.engine, 0)
    sim.step()
    z1 = get_state(sim.engine, 0)
    return float(np.max(np.abs(z1 - z0) / (1.0 + np.abs(z0))))


@dataclasses.dataclass(frozen=True)
class StaticHold:
    """A settled undelayed run: ``sim`` sits at the equilibrium; ``rho`` its running max of ‖r‖∞."""

    sim: Simulation
    t: float  # [s] time the equilibrium was reached
    residual: float
    rho: float
    projection_active: bool


def _check_static(sc: Scenario) -> None:
    """A scenario that cannot hold still: NotSettled before anything runs."""
    if sc.noise.velocity > 0.0 or sc.base_motion.enabled:
        raise NotSettled(f"{sc.name}: not a static hold (velocity noise or base motion keeps it moving): "
                         "use the periodic method (--method floquet) or turn them off", np.nan, 0.0)


def _diverged(name: str, t: float, reason: str) -> NotSettled:
    return NotSettled(f"{name}: the undelayed run diverged at t = {t:.3g} s ({reason}): "
                      "no equilibrium to linearize about", np.nan, t)


def _moving(name: str, t: float, residual: float) -> NotSettled:
    return NotSettled(f"{name}: not a static hold (the reference moves: |q̇d| > 0 at t = {t:.3g} s): "
                      "use the periodic method (--method floquet)", residual, t)


def _unsettled(name: str, t: float, residual: float, tol: float) -> NotSettled:
    return NotSettled(f"{name}: not a static hold: the undelayed run had not settled by t = {t:.3g} s "
                      f"(largest scaled change of the state over one period {residual:.2g}, expected < {tol:g}): "
                      "use the periodic method (--method floquet) for a moving reference", residual, t)


def settle(scenario: Scenario, robot=None, max_time: float | None = None, tol: float = TOL) -> StaticHold:
    """Run ``scenario`` without delay until settled (at most ``max_time``, default 3 × its duration)."""
    sc = scenario
    _check_static(sc)
    sim = live_simulation(sc, robot)
    limit = 3.0 * sc.duration if max_time is None else float(max_time)
    chunk = max(1, int(round(CHUNK_S / sim.dt)))
    residual = np.inf
    while sim.t < limit:
        for _ in range(chunk - 1):
            if sim.step() is None:
                break
        if sim.status != "ok":
            raise _diverged(sc.name, sim.t, sim.reason)
        moving = np.any(np.abs(sim.last.qd_dot) > 0.0) if sim.last is not None else False
        residual = step_residual(sim)
        if moving:
            raise _moving(sc.name, sim.t, residual)
        if residual < tol:
            engine = sim.engine
            return StaticHold(sim, sim.t, residual, get_rho(engine, 0), projection_active(engine, 0))
    raise _unsettled(sc.name, sim.t, residual, tol)


def settle_many(scenarios: list[Scenario], robot=None, tol: float = TOL) -> list[StaticHold | NotSettled]:
    """``settle`` of many static holds of one batch key (robot, dt, type: a map's cells) in one batch
    run in lockstep; each run's hold (its state, sent signal, ρ and time) is handed to a single-run
    simulation of its own scenario, as ``settle`` would leave it. A run that diverges, whose reference
    moves, or that has not settled by 3 × the duration gets its ``NotSettled`` in its place."""
    from app.sim.batch_run import tracking_source
    from app.sim.engine import BatchSimulation

    for sc in scenarios:
        _check_static(sc)
    sims = [live_simulation(sc, robot) for sc in scenarios]
    robot = sims[0].robot
    batch = BatchSimulation([undelayed(sc) for sc in scenarios], robot, tracking_source(robot),
                            delay_capacity_s=scenarios[0].sim.dt)
    limit = 3.0 * batch.scenarios[0].duration  # one duration per batch (batch_key)
    chunk = max(1, int(round(CHUNK_S / batch.dt)))
    out: list = [None] * len(scenarios)
    residual = np.full(len(scenarios), np.inf)
    while batch.t < limit and any(o is None for o in out):
        for _ in range(chunk - 1):
            batch.step(estimates=False)
        z0 = get_states(batch)
        batch.step(estimates=False)
        z1 = get_states(batch)
        residual = np.max(np.abs(z1 - z0) / (1.0 + np.abs(z0)), axis=1)
        sent = read_sent(batch)
        for k, sim in enumerate(sims):
            if out[k] is not None:
                continue
            if batch.status[k] != "ok":
                out[k] = _diverged(scenarios[k].name, batch.t, batch.reason[k])
            elif np.any(np.abs(batch.last["qd_dot"][k]) > 0.0):
                out[k] = _moving(scenarios[k].name, batch.t, float(residual[k]))
            elif residual[k] < tol:
                engine = sim.engine
                engine.k, engine.t = batch.k, batch.t
                set_states(engine, z1[k:k + 1])
                set_rho(engine, get_rho(batch, k))
                set_applied(engine, sent[k:k + 1])
                out[k] = StaticHold(sim, batch.t, float(residual[k]), get_rho(batch, k), projection_active(batch, k))
    return [o if o is not None else _unsettled(scenarios[k].name, batch.t, float(residual[k]), tol)
            for k, o in enumerate(out)]
