"""The horizon-free delay margins (app/analysis/linear_margin) against the engine they linearize."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from app.analysis.critical_search import bracket_search
from app.analysis.delay_search_args import DelaySearchArgs
from app.analysis.linear_margin.delay_register import register_matrix
from app.analysis.linear_margin.engine_state import get_states, read_sent, set_rho
from app.analysis.linear_margin.floquet import monodromy
from app.analysis.linear_margin.growth_check import simulated_envelope
from app.analysis.linear_margin.lifted import lift, operator
from app.analysis.linear_margin.jacobian import reduction, step_columns
from app.analysis.linear_margin.linear import equilibrium, sampled_margin
from app.analysis.linear_margin.margin import compute_margin
from app.analysis.linear_margin.orbit import Orbit, orbit_maps
from app.analysis.linear_margin.settle import NotSettled, settle
from app.config import load_scenario
from app.errors import AppError

STEP_1MS = ["sim.dt=0.001"]


@pytest.fixture(scope="module")
def step_hold():
    scenario = load_scenario("step", STEP_1MS)
    hold = settle(scenario, tol=1e-3)
    z, w, pm, engine, residual = equilibrium(hold.sim)
    return scenario, hold, z, w, pm, engine


def test_the_jacobian_predicts_the_engines_response(step_hold):
    """A random perturbation of (state, delayed signal) moves the engine's next period as A δx + B δw, s as C δx + D δw."""
    _, _, z, w, pm, engine = step_hold
    rho = float(engine.controller.rho[0])
    E, R = reduction(engine.kind, engine.n, rho)
    rng = np.random.default_rng(0)
    dy, dw = rng.standard_normal(pm.A.shape[0]) * 1e-5, rng.standard_normal(pm.B.shape[1]) * 1e-5
    plus = step_columns(engine, (z + E @ dy)[None], (w + dw)[None], rho)
    minus = step_columns(engine, (z - E @ dy)[None], (w - dw)[None], rho)
    got_x, got_s = R @ (plus[0][0] - minus[0][0]) / 2, (plus[1][0] - minus[1][0]) / 2
    want_x, want_s = pm.A @ dy + pm.B @ dw, pm.C @ dy + pm.D @ dw
    assert np.max(np.abs(got_x - want_x)) < 1e-6 * np.max(np.abs(want_x))
    assert np.max(np.abs(got_s - want_s)) < 1e-6 * np.max(np.abs(want_s))


def test_the_equilibrium_is_a_fixed_point_of_the_engine(step_hold):
    """At the refined equilibrium one period of the engine changes neither the state nor the signal sent."""
    _, _, z, w, _, engine = step_hold
    z1, s1 = step_columns(engine, z[None], w[None], float(engine.controller.rho[0]))
    assert np.max(np.abs(s1[0] - w)) < 1e-9
    assert np.max(np.abs(z1[0, :6] - z[:6])) < 1e-9


def test_linear_margin_lies_below_the_search_and_a_longer_horizon_comes_closer(step_hold):
    """The simulated critical delay approaches the linear margin from above as the horizon grows."""
    scenario, _, _, _, pm, _ = step_hold
    linear = sampled_margin(pm, ()).margin
    short = bracket_search(scenario, DelaySearchArgs(4.0, 0.002, 0.3)).found.bounded_max
    long = bracket_search(scenario, DelaySearchArgs(8.0, 0.002, 0.3)).found.bounded_max
    assert linear < long < short


def test_a_run_just_past_the_margin_grows_at_the_linear_rate(step_hold):
    """From the equilibrium, 10 % past the margin, the simulated envelope of ‖r‖∞ grows at the dominant root's rate."""
    _, hold, z, w, pm, _ = step_hold
    margin = sampled_margin(pm, ()).margin
    env = simulated_envelope(hold, z, w, pm, 1.1 * margin, periods=6)
    assert not env.rho_moved
    assert env.linear_rate > 0
    assert abs(env.rate - env.linear_rate) < 0.03 * env.linear_rate  # peaks sampled once a period


def test_floquet_multipliers_on_a_static_orbit_are_the_linear_roots_to_the_period(step_hold):
    """Along a constant orbit the monodromy's multipliers are the delayed loop's roots z^P (= e^{s P dt})."""
    scenario, _, z, w, pm, engine = step_hold
    P, d = 30, 4
    orbit = Orbit(np.tile(z, (P, 1)), np.tile(w, (P, 1)), engine.k, engine.dt, float(engine.controller.rho[0]),
                  0.0, False)
    maps = orbit_maps(scenario, orbit)
    mult = np.linalg.eigvals(monodromy(maps, d))
    roots = np.linalg.eigvals(register_matrix(pm, d).toarray()) ** P
    top = lambda x: np.sort(np.abs(x))[::-1][:8]  # noqa: E731
    assert np.allclose(top(mult), top(roots), rtol=1e-6, atol=1e-12)


def test_the_lifted_monodromy_is_the_formed_one(step_hold):
    """The monodromy over blocks of periods (lifted.operator) maps any vector as the formed monodromy does."""
    scenario, _, z, w, pm, engine = step_hold
    P, d = 30, 7
    rng = np.random.default_rng(1)
    orbit = Orbit(np.tile(z, (P, 1)), np.tile(w, (P, 1)), engine.k, engine.dt, float(engine.controller.rho[0]),
                  0.0, False)
    maps = orbit_maps(scenario, orbit)
    maps = dataclasses.replace(maps, A=maps.A * (1 + 0.01 * rng.standard_normal(maps.A.shape)))  # periods differ
    M = monodromy(maps, d)
    v = rng.standard_normal(M.shape[0])
    for block in (3, 7):  # a short last block (30 = 10 × 3, 4 × 7 + 2) and the longest allowed
        assert np.allclose(operator(lift(maps, block), d).matvec(v), M @ v, rtol=1e-10, atol=1e-14)
    with pytest.raises(ValueError, match="at least 8 periods"):
        operator(lift(maps, 8), d)


def test_the_reference_system_has_a_margin_without_a_rho():
    """The reference system (no adaptation, no ρ) is linearized: a finite margin at ρ = NaN, near its continuous limit."""
    res = compute_margin(load_scenario("step", [*STEP_1MS, "controller.type=reference-system", "duration=4"]), "linear")
    assert math.isnan(res.rho) and res.as_json()["rho"] is None and res.as_json()["margin_by_rho"][0][0] is None
    json.dumps(res.as_json(), allow_nan=False)  # the CLI's --json
    assert 0.0 < res.margin < 0.5 and len(res.margin_by_rho) == 1
    assert abs(res.margin - res.continuous_margin) < 0.05 * res.continuous_margin


def test_the_sampled_margin_tends_to_the_continuous_one_as_dt_shrinks():
    """MRAC's sampled margin approaches its continuous limit (same ρ, same hold) as dt goes 1 → 0.5 → 0.25 ms."""
    gaps = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        sc = load_scenario("step", [f"sim.dt={dt}", "controller.type=mrac", "controller.gamma=1e4", "duration=4"])
        res = compute_margin(sc, "linear", rho=1.15)
        gaps.append(abs(res.margin - res.continuous_margin))
    assert gaps[0] > gaps[1] > gaps[2]


def test_a_moving_reference_is_not_a_static_hold():
    """The linear method refuses the sinusoid with an error that points to the periodic method."""
    with pytest.raises(NotSettled, match="floquet"):
        settle(load_scenario("sinusoid", []), max_time=1.0)


def test_controllers_without_a_linearization_say_why():
    """slotine-li is refused with the reason; pd has no delayed adaptive part."""
    with pytest.raises(AppError, match="parameter estimate"):
        compute_margin(load_scenario("step", ["controller.type=slotine-li"]), "linear")
    with pytest.raises(AppError, match="pd has no adaptive part"):
        compute_margin(load_scenario("step", ["controller.type=pd"]), "linear")


def test_settling_many_holds_refuses_a_moving_reference_in_its_place_as_settle_does():
    """In a batch of holds, a run whose reference moves (the sinusoid) gets settle's "reference moves"
    NotSettled in its place; the others are unaffected and settle as alone."""
    from app.analysis.linear_margin.settle import NotSettled, settle, settle_many
    from app.config import load_scenario

    sinus = load_scenario("sinusoid", ["duration=2"])
    still = dataclasses.replace(sinus, name="held", reference=dataclasses.replace(sinus.reference, amplitude=0.0))
    with pytest.raises(NotSettled, match="the reference moves"):
        settle(sinus)
    moving, held = settle_many([sinus, still])
    assert isinstance(moving, NotSettled) and "the reference moves" in str(moving)
    alone = settle(still)
    assert not isinstance(held, NotSettled) and held.t == alone.t and held.rho == alone.rho
