"""The disturbance observer in simulation: estimate, lean, feet (on the plant's own state)."""

import numpy as np
import pytest

from dcm_drake.scenarios import load_scenario
from dcm_drake.simulation import simulate


def settled(result, start, end):
    return (result.times > start) & (result.times < end)


def estimate_error(result, hold):
    """``|F_hat - F| / |F|`` over the samples ``hold``: all three components (no one pushes
    vertically, so a vertical estimate is error too)."""
    applied, estimate = result.logs["push_force"][hold], result.logs["perturbation_force"][hold]
    return np.linalg.norm(estimate - applied, axis=1) / np.linalg.norm(applied, axis=1)


def test_stand_tug_leans_back_and_estimates_the_pull():
    result = simulate(load_scenario("stand_tug"))
    assert not result.fell
    push = result.scenario.pushes[0]
    hold = settled(result, push.start_s + push.ramp_s + 2.0, push.start_s + push.duration_s - push.ramp_s)
    applied = result.logs["push_force"][hold]
    # the estimate is within 10 % of the applied force once settled
    error = estimate_error(result, hold)
    assert error.max() < 0.10, error.max()
    # pulled forward (+x), the robot leans back: its CoM goes behind its feet by ~(b^2/m) F ...
    b2_over_m = result.scenario.controller.b ** 2 / result.robot.mass
    com = result.logs["com"][hold]
    np.testing.assert_allclose(com[:, 0], -b2_over_m * applied[:, 0], atol=0.03)
    assert com[:, 0].max() < -0.1
    # ... and the feet did not slide
    assert result.stance_slip() < 2e-3


@pytest.mark.parametrize("direction_deg", [0, 90, 180, 270])
def test_sustained_push_in_four_directions(direction_deg):
    """The paper's test, 15 % of the weight ramped over 6 s, in each horizontal direction: survived,
    the settled estimate within 10 % of the applied force, the CoM leaning against it, feet still."""
    scenario = load_scenario("stand_sustained_push")
    scenario.duration_s = 11.0  # to the end of the 4 s hold
    angle = np.radians(direction_deg)
    force = 0.15 * 75.6 * 9.81
    scenario.pushes[0].force_N = [force * np.cos(angle), force * np.sin(angle), 0.0]
    result = simulate(scenario)
    assert not result.fell
    hold = settled(result, 8.0, 11.0)
    error = estimate_error(result, hold)
    assert error.max() < 0.10, error.max()
    lean = result.logs["com"][hold, :2] @ [np.cos(angle), np.sin(angle)]  # along the force
    assert lean.max() < -0.1, lean.max()  # ~(b^2/m) F = 0.14 m against it
    assert result.stance_slip() < 2e-3


def test_a_pull_at_the_torso_is_estimated_too():
    """The whole-body QP models the estimate as acting on the pelvis; a pull 9 cm higher, at the
    torso, is still estimated within 10 % (and leaned against without a fall)."""
    scenario = load_scenario("stand_tug")
    scenario.duration_s = 8.0
    scenario.pushes[0].body = "torso"
    result = simulate(scenario)
    assert not result.fell
    hold = settled(result, 5.0, 8.0)
    error = estimate_error(result, hold)
    assert error.max() < 0.10, error.max()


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
