"""Robot variants as scenario keys: robot.payload / link_radius / armature / friction, validated, batched apart."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from app.analysis.summary import summarize
from app.config import load_scenario
from app.errors import ScenarioError
from app.sim import group_batches, run_batch, run_scenario
from app.sim.build import load_scenario_robot
from robots import PaperArmParameters

SHORT = ["duration=0.5"]


def _mass(scenario) -> float:
    return pin.computeTotalMass(load_scenario_robot(scenario).model)


def test_payload_and_link_radius_build_the_paper_arm_through_pinocchio():
    """robot.payload adds exactly its change in tip mass; link_radius changes the inertia, not the mass."""
    base = load_scenario("sinusoid", SHORT)
    heavy = load_scenario("sinusoid", SHORT + ["robot.payload=2.0"])
    fat = load_scenario("sinusoid", SHORT + ["robot.link_radius=0.04"])
    assert base.robot == heavy.robot == "paper-arm" and heavy.robot_variant.payload == 2.0
    assert _mass(heavy) - _mass(base) == pytest.approx(2.0 - PaperArmParameters.me, abs=1e-12)
    assert _mass(fat) == pytest.approx(_mass(base), abs=1e-12)
    q = np.zeros(3)
    m_base = pin.crba(load_scenario_robot(base).model, pin.Data(load_scenario_robot(base).model), q)
    m_fat = pin.crba(load_scenario_robot(fat).model, pin.Data(load_scenario_robot(fat).model), q)
    assert m_fat[0, 0] > m_base[0, 0]  # the yaw inertia at the upright pose grows with r²


def test_armature_and_friction_for_a_catalog_robot():
    """One number fills every joint; a list gives one per joint (public order) for ur5 too."""
    sc = load_scenario("sinusoid", SHORT + ["robot=ur5", "robot.armature=0.1", "robot.friction=[0,1,2,3,4,5]"])
    robot = load_scenario_robot(sc)
    np.testing.assert_array_equal(robot.to_public(robot.model.armature), np.full(6, 0.1))
    np.testing.assert_array_equal(robot.friction, np.arange(6.0))


def test_mapping_in_yaml_and_the_name_alone_both_load(tmp_path):
    """robot: NAME and robot: {name: NAME, ...} are both accepted; the mapping's keys become the variant."""
    path = tmp_path / "v.yaml"
    path.write_text("name: v\nduration: 0.5\nrobot: {name: paper-arm, payload: 1.0, friction: [0.1, 0.2, 0.3]}\n"
                    "reference: {type: sinusoid}\n")
    sc = load_scenario(str(path))
    assert sc.robot == "paper-arm" and sc.robot_variant.payload == 1.0
    assert sc.robot_variant.friction == [0.1, 0.2, 0.3]
    assert load_scenario("sinusoid").robot_variant.entry() == {}


BAD = [
    (["robot.payload=-1"], "--set: key 'robot.payload': expected a number >= 0, got -1.0"),
    (["robot.payload=heavy"], "--set: key 'robot.payload': expected a number, got 'heavy'"),
    (["robot.link_radius=0"], "--set: key 'robot.link_radius': expected a number > 0, got 0.0"),
    (["robot.friction=[0.1, -1]"], "--set: key 'robot.friction': expected numbers >= 0, got [0.1, -1.0]"),
    (["robot.armature=lots"], "--set: key 'robot.armature': expected catalog or a list of numbers, got 'lots'"),
    (["robot.mass=1"], "--set: key 'robot.mass': unknown key; allowed here: name, payload, link_radius, armature, "
                       "friction"),
    (["robot=ur5", "robot.payload=1"], "--set: key 'robot.payload': only paper-arm has a payload; got one for 'ur5'"),
    (["robot.name=nope"], "key 'robot': unknown robot 'nope'"),
    (["robot_variant.payload=1"], "key 'robot_variant.payload': unknown key"),
]


@pytest.mark.parametrize("over,message", BAD, ids=[" ".join(o) for o, _ in BAD])
def test_bad_variant_keys_are_scenario_errors_naming_the_key(over, message):
    """Every bad variant value is a ScenarioError whose message names the source and the key."""
    with pytest.raises(ScenarioError) as info:
        load_scenario("sinusoid", over)
    assert message in str(info.value)


def test_a_per_joint_list_of_the_wrong_length_names_the_key():
    """The joint count is known when the model is built: the error names robot.armature."""
    sc = load_scenario("sinusoid", SHORT + ["robot.armature=[1, 2]"])
    with pytest.raises(ScenarioError, match=r"key 'robot.armature': expected one number >= 0 or 3 of them"):
        run_scenario(sc, record_trajectory=False)


def test_variants_do_not_share_a_batch_and_each_equals_its_run_alone():
    """Different variants land in different batches; each run's metrics equal the scenario run alone (1e-9)."""
    scenarios = [load_scenario("sinusoid", SHORT + over) for over in
                 ([], ["robot.payload=0.5"], ["robot.armature=0.01"], ["robot.payload=0.5", "controller.gamma=1e4"])]
    assert sorted(map(sorted, group_batches(scenarios))) == [[0], [1, 3], [2]]
    for sc, res in zip(scenarios, run_batch(scenarios, record_trajectory=False)):
        alone = summarize(run_scenario(sc, record_trajectory=False))
        np.testing.assert_allclose(summarize(res)["rms_error"], alone["rms_error"], rtol=1e-9)


def test_the_default_payload_written_out_is_the_default_arm():
    """robot.payload = 1.25 kg (the paper's) gives exactly the run without a variant."""
    a = summarize(run_scenario(load_scenario("sinusoid", SHORT), record_trajectory=False))
    b = summarize(run_scenario(load_scenario("sinusoid", SHORT + ["robot.payload=1.25"]), record_trajectory=False))
    assert a["rms_error"] == b["rms_error"] and a["max_abs_u"] == b["max_abs_u"]
