"""The piecewise-constant L1 law (l1-pc): its first estimate on a constant disturbance is the closed
form, it converges to the disturbance, it tracks the paper's sinusoid like l1, and its pole is validated."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.analysis.summary import summarize
from app.config import load_scenario
from app.errors import ScenarioError
from app.sim import run_scenario
from controllers import ControllerConfig, make_batch_controller


def _against_constant_disturbance(f: np.ndarray, samples: int, dt: float = 0.001):
    """The controller closed around ṙ = a_m r + u − f, each sample solved exactly for u held."""
    cfg = ControllerConfig()
    ctrl = make_batch_controller("l1-pc", [cfg], len(f), dt)
    r = np.zeros((1, len(f)))
    ctrl.reset(r)
    etas = []
    a, e = cfg.a_m, math.exp(cfg.a_m * dt)
    for _ in range(samples):
        u = ctrl.step(r)[0]
        etas.append(ctrl.eta_hat()[0])
        r = e * r + (e - 1.0) / a * (u - f)  # exact for u and f held over the sample
    return ctrl, etas, cfg


def test_first_estimate_matches_its_closed_form_on_a_constant_disturbance():
    """r(T) = −φ_m f with φ_m = (e^{a_m T} − 1)/a_m (u = 0 in the first sample), r̂(T) = 0, so
    η̂(T) = Φ⁻¹ e^{A_s T} (r̂ − r) = e^{A_s T} α/(e^{A_s T} − 1) · φ_m f."""
    f = np.array([1.5, -0.7])
    dt = 0.001
    _, etas, cfg = _against_constant_disturbance(f, 2, dt)
    alpha, a = cfg.pc_pole, cfg.a_m
    phi_m = math.expm1(a * dt) / a
    expected = math.exp(alpha * dt) * alpha / math.expm1(alpha * dt) * phi_m * f
    np.testing.assert_allclose(etas[1], expected, rtol=1e-12)
    assert np.all(etas[0] == 0.0)


def test_estimate_and_u_converge_to_a_constant_disturbance():
    f = np.array([1.5, -0.7])
    ctrl, etas, _ = _against_constant_disturbance(f, 3000)
    np.testing.assert_allclose(etas[-1], f, rtol=2e-2)
    np.testing.assert_allclose(ctrl.u_now()[0], f, rtol=2e-2)


def test_l1_pc_tracks_the_sinusoid_comparably_to_l1():
    """On the paper's sinusoid l1-pc's max RMS error is at most l1's (it nears the reference system)."""
    l1 = summarize(run_scenario(load_scenario("sinusoid", ["duration=10"])))
    pc = summarize(run_scenario(load_scenario("sinusoid", ["duration=10", "controller.type=l1-pc"])))
    ref = summarize(run_scenario(load_scenario("sinusoid", ["duration=10", "controller.type=reference-system"])))
    assert pc["status"] == "ok"
    assert pc["max_rms_error"] <= l1["max_rms_error"]
    assert pc["max_rms_error"] < 1.3 * ref["max_rms_error"]


@pytest.mark.parametrize("value", ["0", "5", "nan", "abc"])
def test_pc_pole_must_be_negative(value):
    with pytest.raises(ScenarioError, match="controller.pc_pole"):
        load_scenario("sinusoid", ["controller.type=l1-pc", f"controller.pc_pole={value}"])
