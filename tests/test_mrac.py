"""MRAC (u = η̂, C(s) bypassed): the L1 predictor and adaptation reused, and the delay margin it gives up."""

from __future__ import annotations

import numpy as np

from app.analysis.summary import summarize
from app.config import load_scenario
from app.sim import run_batch
from controllers import L1Batch, ControllerConfig, MRACBatch, make_batch_controller

# dt = 0.25 ms: at Γ = 1e5 MRAC is stable without delay only below ~0.5 ms (at 1 ms it diverges in
# 0.07 s: the adaptation loop's bandwidth reaches the yaw joint's 5e-4 kg m² unfiltered), and at
# Γ = 1e6 it diverges at zero delay at both periods. Γ = 1e5 at 0.25 ms is therefore the largest
# Γ where both laws have a margin to compare: L1 stays bounded to ~220 ms there, MRAC below 10 ms.
SETTING = ["controller.gamma=1e5", "sim.dt=0.00025", "duration=3"]


def _run(kind: str, *over: str):
    return [summarize(r) for r in run_batch([load_scenario("sinusoid", SETTING + [f"controller.type={kind}", o])
                                             for o in over], record_trajectory=False)]


def test_mrac_u_is_the_estimate_of_the_last_sample():
    """After every sample, the u the next sample returns is η̂ = θ̂ ρ + σ̂ (u̇ = 0): no filter."""
    ctrl = make_batch_controller("mrac", [ControllerConfig()], 3, 0.001)
    rng = np.random.default_rng(0)
    for _ in range(20):
        u = ctrl.step(rng.normal(0.0, 0.3, (1, 3)))[0]
        np.testing.assert_allclose(ctrl.u_now(), ctrl.eta_hat(), rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(ctrl.x[:, 4], 0.0)
    assert ctrl.kind == "mrac" and u.shape == (1, 3)


def test_mrac_predictor_and_adaptation_are_l1s():
    """Fed the same r and the same predictor input u, MRAC's r̂, θ̂, σ̂ equal L1's to rounding."""
    configs = [ControllerConfig(), ControllerConfig(gamma=1e3, regressor="instantaneous")]
    l1, mrac = L1Batch(configs, 3, 0.001), MRACBatch(configs, 3, 0.001)
    rng = np.random.default_rng(1)
    for _ in range(50):
        r, u_pred = rng.normal(0.0, 0.2, (2, 3)), rng.normal(0.0, 1.0, (2, 3))
        l1.step(r, u_pred=u_pred)
        mrac.step(r, u_pred=u_pred)
        np.testing.assert_allclose(mrac.x[:, :3], l1.x[:, :3], rtol=1e-12, atol=1e-12)


def test_mrac_runs_the_sinusoid_and_tracks_without_delay():
    """Without delay MRAC tracks the paper's sinusoid, closer than L1 at the same Γ (the filter's cost)."""
    mrac, = _run("mrac", "delay.seconds=0")
    l1, = _run("l1", "delay.seconds=0")
    assert mrac["status"] == "ok" and mrac["controller"] == "mrac"
    assert mrac["max_rms_error"] < 0.1
    assert mrac["max_rms_error"] < l1["max_rms_error"]


def test_mrac_time_delay_margin_is_smaller_than_l1s():
    """At Γ = 1e5 a 20 ms delay makes MRAC diverge while L1 stays bounded at 20 ms and at 150 ms."""
    mrac = _run("mrac", "delay.seconds=0", "delay.seconds=0.02")
    l1 = _run("l1", "delay.seconds=0.02", "delay.seconds=0.15")
    assert [s["status"] for s in mrac] == ["ok", "diverged"]
    assert [s["status"] for s in l1] == ["ok", "ok"]


def test_at_gamma_1e6_and_1_ms_mrac_has_no_margin_left():
    """Γ = 1e6 at the default 1 ms: MRAC diverges without delay, L1 stays bounded with 100 ms."""
    over = ["controller.gamma=1e6", "duration=3"]
    mrac, l1 = (summarize(r) for r in run_batch([
        load_scenario("sinusoid", over + ["controller.type=mrac"]),
        load_scenario("sinusoid", over + ["controller.type=l1", "delay.seconds=0.1"])], record_trajectory=False))
    assert mrac["status"] == "diverged" and mrac["diverged_at"] < 0.1
    assert l1["status"] == "ok"
