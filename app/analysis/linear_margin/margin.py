"""The library call behind ``l1arm margin``: the horizon-free delay margin of a scenario.

``method``: ``linear`` (a static hold: ``linear``), ``floquet`` (a periodic reference: ``floquet``)
or ``auto`` (linear for a constant reference, floquet for a periodic one). ``margin`` is the
sampled loop's at the scenario's dt; ``continuous_margin`` its dt → 0 limit (linear only: the
Floquet monodromy is of the sampled loop). ``margin_by_rho`` lists [ρ, margin]: the margin is one
*at a given ρ* (the running max of ‖r‖∞ held), valid while ρ does not grow.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from app.config import Scenario
from app.errors import AppError, UsageError
from robots import RigidBodyDynamics

from .continuous import continuous_loop
from .engine_state import UnsupportedController, check_supported, get_state
from .floquet import floquet_margin
from .jacobian import period_map
from .linear import LoopMargin, continuous_margin, equilibrium, sampled_margin
from .orbit import orbit_maps, settle_orbit
from .settle import NotSettled, StaticHold, settle, settle_many

METHODS = ("auto", "linear", "floquet")
SETTLE_TOL = 1e-3  # the run settles this far (scaled change per period), Newton's method does the rest


@dataclasses.dataclass(frozen=True)
class MarginResult:
    """The margin of one scenario (the JSON of ``l1arm margin``) and what explains it (``notes``)."""

    scenario: str
    method: str
    margin: float  # [s]
    continuous_margin: float | None  # [s]
    crossover_frequency: float | None  # [rad/s]
    rho: float
    mode: str
    margin_by_rho: tuple  # ((ρ, margin [s]), ...)
    wall_time: float  # [s]
    dt: float = 0.0  # [s]
    notes: tuple = ()
    growth: tuple = ()  # ((delay [s], growth rate [1/s], frequency [rad/s]), ...)
    loop: object = None  # the PeriodMap (linear) for figures

    def as_json(self) -> dict:
        fin = lambda x: None if x is None or not math.isfinite(x) else float(x)  # noqa: E731
        return {"scenario": self.scenario, "method": self.method, "margin": fin(self.margin),
                "continuous_margin": fin(self.continuous_margin), "crossover_frequency": fin(self.crossover_frequency),
                "rho": fin(self.rho), "mode": self.mode,
                "margin_by_rho": [[fin(r), fin(m)] for r, m in self.margin_by_rho], "wall_time": self.wall_time}


def pick_method(scenario: Scenario, method: str) -> str:
    if method not in METHODS:
        raise UsageError(f"--method: expected one of {', '.join(METHODS)}, got {method!r}")
    if method != "auto":
        return method
    ref = scenario.reference
    return "floquet" if ref.type not in ("step", "switching-task") and ref.omega > 0.0 else "linear"


def rho_values(rho: float | None, rho_range: tuple | None) -> list[float] | None:
    if rho_range is None:
        return None if rho is None else [float(rho)]
    a, b, n = rho_range
    if not (0.0 < a <= b and int(n) >= 1):
        raise UsageError(f"--rho-range: expected 0 < A <= B and N >= 1, got {a!r} {b!r} {n!r}")
    return [float(x) for x in np.linspace(a, b, int(n))]


def _same(a: float, b: float) -> bool:
    """ρ values equal, NaN (no ρ: the reference system) equal to NaN."""
    return a == b or (a != a and b != b)


def _mode(lm: LoopMargin, joints) -> str:
    if lm.crossing is None:
        return lm.checked
    return f"eigen-loop led by {joints[lm.crossing.joint]} (u channel), crossing at {lm.crossing.omega:.3g} rad/s"


def linear_result(scenario: Scenario, rho: float | None = None, rho_range=None, robot=None,
                  continuous: bool = True, hold: StaticHold | None = None) -> MarginResult:
    """The linear margin at the scenario's hold (``hold``: settled already, e.g. by ``settle_many``)."""
    t0 = time.perf_counter()
    check_supported(scenario.controller.type)
    hold = settle(scenario, robot, tol=SETTLE_TOL) if hold is None else hold
    sim = hold.sim
    z, w, pm, engine, residual = equilibrium(sim)
    joints = sim.robot.joint_names
    notes = [f"equilibrium at t = {hold.t:.3g} s of the undelayed run, refined by Newton (residual {residual:.1g})",
             f"ρ = {hold.rho:.4g} held (the run's running max of ‖r‖∞)" if hold.rho == hold.rho
             else f"no ρ ({scenario.controller.type} has no adaptation)"]
    if hold.projection_active:
        notes.append("the projection is ACTIVE at the equilibrium: the linearization holds its scale factors")
    rhos = rho_values(rho, rho_range)
    main_rho = hold.rho if rho is None else float(rho)
    if not _same(main_rho, hold.rho):
        pm = period_map(engine, z, w, main_rho)
    lm = sampled_margin(pm)
    notes.append(lm.checked)
    by_rho = [(main_rho, lm.margin)]
    if rhos:
        by_rho = [(r, lm.margin if _same(r, main_rho) else sampled_margin(period_map(engine, z, w, r), ()).margin)
                  for r in rhos]
    cont = None
    if continuous and scenario.controller.type in ("l1", "mrac", "reference-system"):
        total = scenario.delay.applies_to == "total"
        q = get_state(engine, 0)[: engine.n]
        A, B, C, D = continuous_loop(scenario.controller.type, engine.configs[0], RigidBodyDynamics(sim.robot), q,
                                     main_rho, total, scenario.delay.in_predictor)
        cont = continuous_margin(A, B, C, D).margin
    elif continuous:
        notes.append(f"no continuous limit for {scenario.controller.type}")
    omega = lm.crossing.omega if lm.crossing is not None else None
    return MarginResult(scenario.name, "linear", lm.margin, cont, omega, main_rho, _mode(lm, joints), tuple(by_rho),
                        time.perf_counter() - t0, scenario.sim.dt, tuple(notes), lm.growth, pm)


def floquet_result(scenario: Scenario, rho: float | None = None, rho_range=None, robot=None) -> MarginResult:
    t0 = time.perf_counter()
    check_supported(scenario.controller.type)
    orbit = settle_orbit(scenario, robot=robot)
    notes = [f"orbit: period {orbit.steps} × {orbit.dt:g} s from t = {orbit.k0 * orbit.dt:.3g} s, closes to "
             f"{orbit.residual:.1g} (scaled); ρ = {orbit.rho:.4g} is the undelayed run's running max"]
    if orbit.projection_active:
        notes.append("the projection is ACTIVE on the orbit: the linearization holds its scale factors")
    main_rho = orbit.rho if rho is None else float(rho)
    rhos = rho_values(rho, rho_range) or [main_rho]
    if not any(_same(main_rho, r) for r in rhos):
        rhos = [main_rho] + rhos
    by_rho, main, guess = [], None, 0.2
    for r in rhos:
        orb = orbit if _same(r, orbit.rho) else settle_orbit(scenario, rho=r, robot=robot)
        fm = floquet_margin(orbit_maps(scenario, orb, robot), guess_s=guess)
        if math.isfinite(fm.margin) and fm.margin > 0:
            guess = fm.margin
        by_rho.append((r, fm.margin))
        if _same(r, main_rho):
            main = fm
    notes.append(f"largest multiplier just past the margin {main.multiplier:.4g} (|μ| = {abs(main.multiplier):.4f}), "
                 f"{main.evaluations} monodromies")
    notes.append("continuous limit not computed for a periodic orbit (the monodromy is the sampled loop's)")
    mode = f"largest Floquet multiplier, angle {np.angle(main.multiplier):.3g} rad per period"
    return MarginResult(scenario.name, "floquet", main.margin, None, None, main_rho, mode,
                        tuple(sorted(by_rho)), time.perf_counter() - t0, scenario.sim.dt, tuple(notes))


def compute_margin(scenario: Scenario, method: str = "auto", rho: float | None = None, rho_range=None,
                   robot=None) -> MarginResult:
    """The horizon-free delay margin of ``scenario`` (see the module doc)."""
    if rho is not None and rho_range is not None:
        raise UsageError("--rho and --rho-range: expected one of them, got both")
    if rho is not None and not rho > 0:
        raise UsageError(f"--rho: expected a number > 0, got {rho!r}")
    kind = scenario.controller.type
    if kind == "pd":
        raise UnsupportedController("margin: pd has no adaptive part, so a delay on u delays nothing (margin ∞)")
    chosen = pick_method(scenario, method)
    if chosen == "linear":
        return linear_result(scenario, rho, rho_range, robot)
    return floquet_result(scenario, rho, rho_range, robot)


def linear_results(scenarios: list[Scenario], robot=None) -> list[MarginResult | AppError]:
    """The linear margins of many static holds sharing robot, dt and controller type (a map's cells):
    their settling runs in one batch (``settle_many``), then each linearization; a cell's error in its place.
    A cell's ``wall_time`` is its linearization's (the shared settling is not in it)."""
    for sc in scenarios:
        check_supported(sc.controller.type)
    holds = settle_many(scenarios, robot, tol=SETTLE_TOL)
    out: list = []
    for sc, hold in zip(scenarios, holds):
        if isinstance(hold, NotSettled):
            out.append(hold)
            continue
        try:
            out.append(linear_result(sc, robot=robot, hold=hold))
        except AppError as exc:
            out.append(exc)
    return out
