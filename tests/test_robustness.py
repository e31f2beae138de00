"""The controller on a robot that is not its model: mass and CoM errors, sensor noise, latency and
slippery ground, each alone and all together (issue: robust beyond a perfect model).

Everything is judged on the simulated robot's own state: the fall monitor, the DCM computed from
the plant's state with the simulated (erroneous) plant, the soles' landing and slip."""

import numpy as np
import pytest

from dcm_drake.fieldpath import with_fields
from dcm_drake.scenarios import Scenario, load_scenario
from dcm_drake.simulation import simulate

NOISE = {
    "sensing.joint_position_noise_rad": 0.001,
    "sensing.joint_velocity_noise_rad_s": 0.05,
    "sensing.base_orientation_noise_rad": 0.002,
}
#: Each factor of the issue, alone.
FACTORS = {
    "mass +10 %": {"model_error.mass_scale": 1.1},
    "mass -10 %": {"model_error.mass_scale": 0.9},
    "torso CoM 3 cm forward": {"model_error.torso_com_offset_m": [0.03, 0.0, 0.0]},
    "friction 0.5": {"friction": 0.5},
    "noise": NOISE,
    "latency 2 ticks": {"sensing.latency_ticks": 2},
}
ALL_HEAVY = {k: v for factor in FACTORS.values() for k, v in factor.items() if k != "model_error.mass_scale"}
ALL = {"all, mass +10 %": {**ALL_HEAVY, "model_error.mass_scale": 1.1},
       "all, mass -10 %": {**ALL_HEAVY, "model_error.mass_scale": 0.9}}


def scenario_with(name: str, fields: dict) -> Scenario:
    return with_fields(load_scenario(name), fields)


def planned_distance(result) -> float:
    steps = result.plan.footsteps
    return float(np.linalg.norm(steps[-1].position[:2] - steps[0].position[:2]))


def check_survived_walking(result):
    assert not result.fell, f"fell at {result.fall_time_s} s"
    com = result.true_centroidal[0]
    walked = np.linalg.norm(com[-1, :2] - com[0, :2])
    assert walked > 0.8 * planned_distance(result), f"walked {walked:.2f} m of a {planned_distance(result):.2f} m plan"


def test_walk_forward_with_everything_at_once_tracks_lands_and_holds():
    """Mass +10 %, torso CoM 3 cm forward, friction 0.5, the noises, 2 ticks of latency."""
    result = simulate(scenario_with("walk_forward", ALL["all, mass +10 %"]))
    check_survived_walking(result)
    rms, _ = result.dcm_error()
    assert rms <= 0.02, f"DCM RMS {rms * 100:.2f} cm"
    assert result.landing_errors().max() <= 0.01
    assert result.stance_slip() < 0.01
    # The estimate the controller worked from is not the truth (its model is wrong).
    assert not np.allclose(result.logs["com"], result.true_centroidal[0], atol=1e-3)


@pytest.mark.slow
def test_walk_forward_with_everything_at_once_and_a_lighter_robot():
    result = simulate(scenario_with("walk_forward", ALL["all, mass -10 %"]))
    check_survived_walking(result)
    assert result.dcm_error()[0] <= 0.02
    assert result.landing_errors().max() <= 0.01
    assert result.stance_slip() < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("label", list(ALL))
def test_walk_push_lateral_survives_everything_at_once(label):
    check_survived_walking(simulate(scenario_with("walk_push_lateral", ALL[label])))


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["walk_forward", "walk_push_lateral"])
@pytest.mark.parametrize("label", list(FACTORS))
def test_survives_each_factor_alone(scenario, label):
    check_survived_walking(simulate(scenario_with(scenario, FACTORS[label])))


def test_a_noisy_run_is_deterministic_for_its_seed():
    fields = {**NOISE, "sensing.latency_ticks": 1, "sensing.seed": 3}
    first = simulate(scenario_with("stand_push", fields), duration_s=1.5)
    again = simulate(scenario_with("stand_push", fields), duration_s=1.5)
    np.testing.assert_array_equal(first.logs["plant_state"], again.logs["plant_state"])
    other = simulate(scenario_with("stand_push", {**fields, "sensing.seed": 4}), duration_s=1.5)
    assert not np.array_equal(first.logs["plant_state"], other.logs["plant_state"])
