"""The batched engine: run k of a mixed batch is the scenario run alone, a diverging run is frozen
without touching the others, and runs that need no trajectory keep only their metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.analysis.summary import summarize
from app.config import load_scenario
from app.sim import group_batches, run_batch, run_scenario
from controllers import CONTROLLER_TYPES

CLOCK = ("wall_time", "real_time_factor")


def _assert_metrics_close(a: dict, b: dict, rel: float = 1e-9) -> None:
    """Every metric of a equals b's to ``rel`` relative (exactly for strings and None)."""
    assert a.keys() == b.keys()
    for key in a:
        if key in CLOCK:
            continue
        x, y = a[key], b[key]
        if isinstance(x, list):
            assert len(x) == len(y), key
            for xi, yi in zip(x, y):
                assert (xi is None and yi is None) or math.isclose(xi, yi, rel_tol=rel, abs_tol=1e-14), (key, x, y)
        elif isinstance(x, float):
            assert math.isclose(x, y, rel_tol=rel, abs_tol=1e-14), (key, x, y)
        else:
            assert x == y, key


SINUSOID_FAMILY = [
    ("sinusoid", ["controller.gamma=1e4"]),
    ("sinusoid", ["controller.omega_c=8"]),
    ("delay", []),  # 180 ms on u
    ("delay", ["delay.in_predictor=true", "controller.gamma=3e5"]),
    ("sinusoid", ["delay.seconds=0.05", "delay.applies_to=total"]),
    ("base-motion", []),
    ("velocity-noise", ["seed=3"]),
    ("velocity-noise", ["seed=11", "noise.velocity=0.05", "controller.regressor=instantaneous"]),
]


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_run_k_of_a_mixed_batch_equals_the_run_alone(kind):
    """Mixed Γ, ωc, delay (where it acts, in the predictor or not), base motion, noise seed and
    amplitude, regressor: every run's metrics equal the same scenario run alone to 1e-9 relative."""
    scenarios = [load_scenario(name, over + ["duration=3", f"controller.type={kind}"])
                 for name, over in SINUSOID_FAMILY]
    assert len(group_batches(scenarios)) == 1
    batch = run_batch(scenarios)
    for sc, res in zip(scenarios, batch):
        _assert_metrics_close(summarize(res), summarize(run_scenario(sc)))


def test_steps_of_different_alpha_in_one_batch_equal_the_runs_alone():
    """Steps α ∈ {0.5, 1, 1.5, −2} batched: settling time, overshoot, RMS equal the runs alone."""
    scenarios = [load_scenario("step", [f"reference.alpha={a}", "duration=3"]) for a in (0.5, 1.0, 1.5, -2.0)]
    for sc, res in zip(scenarios, run_batch(scenarios)):
        _assert_metrics_close(summarize(res), summarize(run_scenario(sc)))


def test_a_diverging_run_is_frozen_and_the_others_go_on_as_if_it_were_not_there():
    """A delay far past critical diverges at the same time as alone; its NaNs reach no other run."""
    calm = [load_scenario("sinusoid", ["duration=8"]), load_scenario("velocity-noise", ["duration=8", "seed=2"])]
    wild = load_scenario("sinusoid", ["duration=8", "delay.seconds=0.45", "controller.omega_c=30"])
    alone = run_scenario(wild)
    assert alone.status == "diverged"
    batch = run_batch([calm[0], wild, calm[1]])
    assert batch[1].status == "diverged" and batch[1].diverged_at == alone.diverged_at
    assert batch[1].reason == alone.reason and len(batch[1].t) == len(alone.t)
    for sc, res in zip(calm, (batch[0], batch[2])):
        assert res.status == "ok" and np.all(np.isfinite(res.q))
        _assert_metrics_close(summarize(res), summarize(run_scenario(sc)))


def test_runs_without_a_trajectory_keep_the_same_metrics():
    """record_trajectory=False holds no arrays, yet its RMS error and peaks are the recorded run's."""
    scenarios = [load_scenario("sinusoid", ["duration=2"]), load_scenario("delay", ["duration=2"])]
    full = run_batch(scenarios)
    bare = run_batch(scenarios, record_trajectory=False)
    for f, b in zip(full, bare):
        assert b.q.shape[0] == 0 and b.running is not None
        sf, sb = summarize(f), summarize(b)
        for key in ("rms_error", "max_abs_u", "max_abs_u_total", "max_abs_prediction_error", "status", "sim_time"):
            if isinstance(sf[key], list):
                np.testing.assert_allclose(sb[key], sf[key], rtol=1e-12)
            else:
                assert sb[key] == sf[key]


def test_scenarios_are_grouped_by_what_a_batch_must_share():
    """Robot, dt, sub-steps, duration and controller type split batches; everything else does not."""
    a = load_scenario("sinusoid")
    b = load_scenario("sinusoid", ["controller.gamma=1e6", "delay.seconds=0.1", "seed=4"])
    c = load_scenario("sinusoid", ["controller.type=pd"])
    d = load_scenario("step")
    e = load_scenario("sinusoid", ["duration=5"])
    assert group_batches([a, b, c, d, e]) == [[0, 1], [2], [3], [4]]


def test_set_controller_takes_a_protocol_instance_and_refuses_anything_else():
    """The engine takes a BatchController of its B runs and n joints, and refuses another object or a
    controller of another batch size with an AppError naming what it expected and what came."""
    from app.errors import AppError
    from app.sim import make_simulation
    from controllers import ControllerConfig, PDBatch
    sim = make_simulation(load_scenario("sinusoid", ["duration=0.1"]))
    engine = sim.engine
    engine.set_controller(PDBatch([ControllerConfig()], engine.n, engine.dt), np.zeros((1, engine.n)))
    assert engine.kind == "pd" and engine.step() is not None
    for bad in (object(), PDBatch([ControllerConfig()] * 2, engine.n, engine.dt)):
        with pytest.raises(AppError, match=r"^controller: expected a controller type name or a BatchController "
                                           r"of 1 runs of 3 joints, got '(object|PDBatch)'$"):
            engine.set_controller(bad, np.zeros((1, engine.n)))


class _LooseSource:
    """A source whose references are what a user's own source might return: qd a list of rows, q̇d one
    (n,) row shared by every run, q̈d the number 0 (the step's references, in those forms)."""

    def __init__(self, source):
        self.source = source

    def __getattr__(self, name):
        return getattr(self.source, name)

    def reference(self, t, q, v):
        qd, qd_dot, _ = self.source.reference(t, q, v)
        return qd.tolist(), qd_dot[0].copy(), 0.0


def test_a_source_may_return_lists_rows_and_numbers_as_numpy_would_broadcast_them():
    """The engine's compiled arithmetic takes (B, n) float arrays; references of another type or shape go
    through the same kernels as broadcast rows: the runs are bit for bit those of the source's own arrays."""
    from app.sim.batch_run import tracking_source
    from app.sim.build import load_scenario_robot
    from app.sim.engine import BatchSimulation

    scenarios = [load_scenario("step", ["duration=0.3", f"controller.gamma={g}"]) for g in (1e4, 1e5)]
    robot = load_scenario_robot(scenarios[0])
    plain = BatchSimulation(scenarios, robot, tracking_source(robot))
    loose = BatchSimulation(scenarios, robot, tracking_source(robot))
    loose.source = _LooseSource(loose.source)
    for _ in range(300):
        a, b = plain.step(), loose.step()
    for name in ("q", "v", "u", "u_total", "r", "qd"):
        np.testing.assert_array_equal(np.broadcast_to(b[name], a[name].shape), a[name], err_msg=name)
