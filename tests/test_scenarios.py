"""Scenarios end to end: the paper's objectives, delay robustness, determinism, strict loading."""

import dataclasses

import numpy as np
import pytest

from app.errors import ScenarioError, UnknownScenario
from app.config import builtin_names, load_scenario
from app.sim import make_simulation
from app.analysis.summary import summarize


def run(name, *overrides):
    return make_simulation(load_scenario(name, list(overrides))).run()


@pytest.mark.parametrize("alpha", [0.5, 1.0, 2.0])
def test_steps_settle_within_5s(alpha):
    """The paper's tuning objective: every joint within 2 % of α for good before 5 s."""
    s = summarize(run("step", f"reference.alpha={alpha}"))
    assert s["status"] == "ok"
    assert max(s["settling_time"]) < 5.0


def test_step_alpha_1_has_no_overshoot():
    """For α = 1 the response does not pass the target (the paper reports zero overshoot)."""
    s = summarize(run("step"))
    assert max(s["overshoot"]) < 1e-3


def test_prediction_error_small_on_sinusoid():
    """After the first second the prediction error r̃ stays two orders below r's scale."""
    res = run("sinusoid")
    late = res.t > 1.0
    assert np.max(np.abs(res.r_tilde[late])) < 5e-3
    assert np.max(np.abs(res.r[late])) > 0.05


def test_l1_beats_pd_and_adapts():
    """The adaptive part matters: L1's sinusoid RMS is several times below pd's, and η̂ is far from 0."""
    l1 = run("sinusoid", "duration=8")
    pd = run("sinusoid", "duration=8", "controller.type=pd")
    assert summarize(l1)["max_rms_error"] < 0.3 * summarize(pd)["max_rms_error"]
    assert np.max(np.abs(l1.eta_hat)) > 1.0


def test_reference_system_bounds_l1_from_below():
    """The Γ → ∞ reference system tracks better than L1 at Γ = 1e5 (it is the limit the adaptation approaches)."""
    l1 = summarize(run("sinusoid", "duration=8"))
    ref = summarize(run("sinusoid", "duration=8", "controller.type=reference-system"))
    assert ref["max_rms_error"] < l1["max_rms_error"]


def test_180ms_delay_on_adaptive_part_stays_bounded():
    """Section 4.2: 180 ms on the adaptive part keeps the sinusoid bounded over 20 s."""
    s = summarize(run("delay"))
    assert s["status"] == "ok"
    assert s["max_rms_error"] < 0.5


def test_delay_far_past_critical_diverges():
    """A 350 ms delay is reported as diverged, with its time."""
    s = summarize(run("delay", "delay.seconds=0.35"))
    assert s["status"] == "diverged"
    assert 0 < s["diverged_at"] < 20


def test_same_seed_same_trajectory_bit_for_bit():
    """Two runs with one seed give identical arrays; another seed gives another trajectory."""
    a = run("velocity-noise", "duration=2")
    b = run("velocity-noise", "duration=2")
    c = run("velocity-noise", "duration=2", "seed=7")
    assert np.array_equal(a.q, b.q) and np.array_equal(a.u, b.u)
    assert not np.array_equal(a.q, c.q)


def test_default_step_matches_quarter_step_on_sinusoid_rms():
    """The default dt and sub-steps give the sinusoid's RMS within 0.5 % of a quarter-step run."""
    sc = load_scenario("sinusoid", ["duration=10"])
    fine = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, dt=sc.sim.dt / 4))
    a = summarize(make_simulation(sc).run())["rms_error"]
    b = summarize(make_simulation(fine).run())["rms_error"]
    np.testing.assert_allclose(a, b, rtol=0.005)


def test_every_builtin_scenario_loads():
    """Each YAML in app/scenarios loads strictly."""
    for name in builtin_names():
        assert load_scenario(name).name == name


def test_unknown_key_in_file_names_file_and_key(tmp_path):
    """A typo in a YAML file is an error naming the file and the dotted key."""
    p = tmp_path / "mine.yaml"
    p.write_text("name: mine\nduration: 1\nreference: {type: step}\ncontroller: {gama: 3}\n")
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(p))
    assert "mine.yaml" in str(err.value) and "controller.gama" in str(err.value)


def test_missing_key_in_file_is_named(tmp_path):
    """A required key absent from the file is named."""
    p = tmp_path / "short.yaml"
    p.write_text("name: short\nreference: {type: step}\n")
    with pytest.raises(ScenarioError, match="'duration': missing key"):
        load_scenario(str(p))


def test_unknown_scenario_lists_builtins():
    """An unknown name lists the built-in scenarios."""
    with pytest.raises(UnknownScenario, match="sinusoid"):
        load_scenario("nope")


def test_velocity_noise_is_uniform_bounded_and_held():
    """Measured q̇ noise stays within ±a, holds for noise.hold, and changes between holds."""
    sim = make_simulation(load_scenario("velocity-noise", ["duration=1"]))
    draws = []
    for _ in range(100):
        sim.step()
        draws.append(sim.engine.noise.value[0].copy())
    draws = np.array(draws)
    assert np.all(np.abs(draws) <= 0.1)
    held = draws.reshape(10, 10, 3)  # 10 holds of 10 periods (0.01 s at 1 ms)
    assert np.all(held == held[:, :1, :])
    assert len({tuple(h[0]) for h in held}) == 10
    assert draws.std() > 0.03  # uniform in ±0.1 has std 0.058


def test_delay_on_total_torque_diverges_at_once():
    """5 ms on the whole u_T (the A_m r part through the delay) diverges within a second; on u alone it does not."""
    total = summarize(run("sinusoid", "duration=2", "delay.seconds=0.005", "delay.applies_to=total"))
    adaptive = summarize(run("sinusoid", "duration=2", "delay.seconds=0.005"))
    assert total["status"] == "diverged" and total["diverged_at"] < 1.0
    assert adaptive["status"] == "ok"


def test_critical_delay_rises_with_lower_filter_bandwidth():
    """As the paper reports (233 → 275 ms), lowering ωc from 12 to 8 raises the critical delay."""
    from app.analysis.experiments import DelaySearchArgs, find_critical_delay

    fast = find_critical_delay(load_scenario("sinusoid"), DelaySearchArgs(12.0, 0.01, 0.4))
    slow = find_critical_delay(load_scenario("sinusoid", ["controller.omega_c=8"]), DelaySearchArgs(12.0, 0.01, 0.4))
    assert 0.15 < fast.bounded_max < slow.bounded_max < 0.4


def test_controller_section_mirrors_l1config():
    """The scenario's controller section has every ControllerConfig field, with the same defaults."""
    import dataclasses as dc

    from app.config import ControllerSpec
    from controllers import ControllerConfig

    spec_fields = {f.name: f.default for f in dc.fields(ControllerSpec) if f.name != "type"}
    assert spec_fields == {f.name: f.default for f in dc.fields(ControllerConfig)}
    assert ControllerSpec().controller_config() == ControllerConfig()
