"""Standing scenarios in simulation, judged on the plant's own state (not the controller's belief)."""

import numpy as np
import pytest

from conftest import ScenarioRuns

from dcm_drake.scenarios import Push, Scenario, builtin_scenarios, load_scenario


@pytest.fixture(scope="module")
def results():
    return ScenarioRuns()


def foot_travel(result, body):
    """Largest horizontal distance of a foot from where it started, and its height range [m]."""
    p = result.body_positions(body)
    return np.linalg.norm(p[:, :2] - p[0, :2], axis=1).max(), p[:, 2] - p[0, 2]


def test_builtin_scenarios_load():
    for name in ("stand", "stand_push", "stand_one_leg"):
        assert name in builtin_scenarios()
        assert load_scenario(name).name == name
    with pytest.raises(ValueError, match="unknown scenario"):
        load_scenario("no_such_scenario")
    with pytest.raises(FileNotFoundError, match="missing.yaml"):
        load_scenario("/tmp/missing.yaml")
    with pytest.raises(ValueError, match="ramp_s"):
        Scenario(pushes=[Push(duration_s=0.1, ramp_s=0.2)]).validate()


def test_yaml_overrides_nested_fields(tmp_path):
    path = tmp_path / "custom.yaml"
    path.write_text(
        "name: custom\nduration_s: 2.5\ncontroller:\n  k_xi: [2.0, 2.5, 3.0]\n  whole_body:\n    pelvis_kp: 55.0\n"
        "pushes:\n  - {body: torso, start_s: 0.5, force_N: [10.0, 0.0, 0.0], ramp_s: 0.02}\n"
    )
    scenario = load_scenario(path)
    assert scenario.duration_s == 2.5 and scenario.controller.k_xi == [2.0, 2.5, 3.0]
    assert scenario.controller.whole_body.pelvis_kp == 55.0
    assert scenario.controller.whole_body.torso_kp == Scenario().controller.whole_body.torso_kp
    assert scenario.pushes[0].body == "torso" and scenario.pushes[0].duration_s == 0.1


def test_stand_holds_ten_seconds_with_the_com_still(results):
    result = results("stand")
    assert not result.fell and result.simulated_s == pytest.approx(10.0)
    com = result.logs["com"]
    drift = np.linalg.norm(com[:, :2] - com[0, :2], axis=1).max()
    assert drift < 5e-3, drift
    for foot in ("l_foot", "r_foot"):
        travel, height = foot_travel(result, foot)
        assert travel < 1e-3 and np.abs(height).max() < 1e-3
    assert result.logs["qp_failures"][-1, 0] == 0
    assert np.all(np.isfinite(result.logs["joint_torques"]))


def test_stand_push_recovers_without_a_step(results):
    result = results("stand_push")
    assert not result.fell
    impulses = [np.asarray(p.force_N) * p.duration_s for p in result.scenario.pushes]
    assert np.linalg.norm(impulses[0]) == pytest.approx(15.0) and np.linalg.norm(impulses[1]) == pytest.approx(20.0)
    # the push did move the robot (this test can fail the other way too) ...
    com = result.logs["com"]
    assert np.abs(com[:, 0] - com[0, 0]).max() > 0.01 and np.abs(com[:, 1] - com[0, 1]).max() > 0.01
    # ... yet no foot moved more than 5 mm or left the ground, and the CoM came back
    for foot in ("l_foot", "r_foot"):
        travel, height = foot_travel(result, foot)
        assert travel < 5e-3 and height.max() < 5e-3, (foot, travel, height.max())
    assert np.linalg.norm(com[-1, :2] - com[0, :2]) < 5e-3


def test_stand_one_leg_lifts_the_right_foot_and_puts_it_down(results):
    result = results("stand_one_leg")
    assert not result.fell and result.simulated_s == pytest.approx(result.scenario.duration_s)
    plan_start = result.scenario.walking.start_s
    single = [p for p in result.plan.contact_schedule if p.support != "double"][0]
    hold = (result.times > plan_start + single.start_s + 1.2) & (result.times < plan_start + single.end_s - 1.2)
    _, right_height = foot_travel(result, "r_foot")
    np.testing.assert_allclose(right_height[hold], 0.05, atol=0.01)
    assert abs(right_height[-1]) < 1e-3  # put back down
    left_travel, left_height = foot_travel(result, "l_foot")
    assert left_travel < 2e-3 and np.abs(left_height).max() < 1e-3
    # the CoM went over the left foot (y = +0.10) while the right foot was up
    assert result.logs["com"][hold, 1].min() > 0.08
