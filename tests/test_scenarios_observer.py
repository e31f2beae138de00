"""The disturbance observer in simulation: estimate, lean, feet (on the plant's own state)."""

import numpy as np
import pytest

from dcm_drake.scenarios import load_scenario
from dcm_drake.simulation import simulate


def settled(result, start, end):
    return (result.times > start) & (result.times < end)


def test_stand_tug_leans_back_and_estimates_the_pull():
    result = simulate(load_scenario("stand_tug"))
    assert not result.fell
    push = result.scenario.pushes[0]
    hold = settled(result, push.start_s + push.ramp_s + 2.0, push.start_s + push.duration_s - push.ramp_s)
    applied = result.logs["push_force"][hold]
    estimate = result.logs["perturbation_force"][hold]
    # the estimate's horizontal part is within 10 % of the applied force once settled; the vertical
    # channel carries a bias of its own (see the next test)
    error = np.linalg.norm(estimate[:, :2] - applied[:, :2], axis=1) / np.linalg.norm(applied, axis=1)
    assert error.max() < 0.10, error.max()
    # pulled forward (+x), the robot leans back: its CoM goes behind its feet by ~(b^2/m) F ...
    b2_over_m = result.scenario.controller.b ** 2 / 75.6
    com = result.logs["com"][hold]
    np.testing.assert_allclose(com[:, 0], -b2_over_m * applied[:, 0], atol=0.03)
    assert com[:, 0].max() < -0.1
    # ... and the feet did not slide
    assert result.stance_slip() < 2e-3


@pytest.mark.xfail(strict=True, reason="known: the observer also estimates ~18 N of vertical force "
                   "(12 % of the pull) that no one applies: the whole-body QP's commanded contact force "
                   "is not what the plant realises (its task accelerations are not realised)")
def test_stand_tug_estimate_has_no_vertical_bias():
    scenario = load_scenario("stand_tug")
    scenario.duration_s = 8.0
    result = simulate(scenario)
    hold = settled(result, 5.0, 8.0)
    assert np.abs(result.logs["perturbation_force"][hold, 2]).max() < 0.10 * 148.3


def test_without_the_observer_the_same_pull_topples_the_robot():
    scenario = load_scenario("stand_tug")
    scenario.disturbance_observer = False
    scenario.duration_s = 6.0
    assert simulate(scenario).fell


@pytest.mark.slow
def test_sustained_lateral_push_while_walking():
    result = simulate(load_scenario("walk_sustained_lateral"))
    assert not result.fell
    assert result.landing_errors().max() < 0.01
    assert result.stance_slip() < 2e-3
    # leaning against a +y push: the CoM walks to the right of the footsteps' centre line
    walking = (result.times > 4.0) & (result.times < 10.0)
    assert result.logs["com"][walking, 1].mean() < -0.03
