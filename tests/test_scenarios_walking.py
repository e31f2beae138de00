"""Walking scenarios in simulation, judged on the plant's own state and the logged signals."""

import numpy as np
import pytest

from conftest import ScenarioRuns, per_tick_change, worst_jump

from dcm_drake.scenarios import Scenario, WalkingConfig, load_scenario
from dcm_drake.simulation import simulate


FLOORS = {"vrp_cmd": 1e-5, "contact_force_cmd": 0.05, "joint_torques": 0.01}  # m, N, N m per tick


def test_the_jump_detector_finds_a_jump():
    t = np.linspace(0, 1, 1001)
    smooth = 0.2 * np.column_stack([np.sin(t), np.cos(t), t])  # ~0.3 mm a tick, like a walking VRP
    window = np.ones(t.size, bool)
    assert worst_jump(smooth, window, 1e-5) < 2.0
    jumped = smooth.copy()
    jumped[500:, 0] += 0.005  # a 5 mm step
    assert worst_jump(jumped, window, 1e-5) > 10.0


@pytest.fixture(scope="module")
def short_walk():
    walking = WalkingConfig(n_steps=3, step_length=0.2, start_s=0.5)
    return simulate(Scenario(name="short_walk", duration_s=6.5, walking=walking))


def test_starting_and_stopping_cause_no_jumps(short_walk):
    """Around the start and the end of walking, the commanded VRP, contact forces and torques
    change per tick by no more than they do while walking smoothly in the middle."""
    result = short_walk
    assert not result.fell
    plan, t = result.plan, result.times
    start = result.scenario.walking.start_s
    first_swing = next(p for p in plan.contact_schedule if p.swing_side)
    last_swing = [p for p in plan.contact_schedule if p.swing_side][-1]
    windows = {
        "start": (t > start - 0.2) & (t < start + first_swing.start_s - 0.05),
        "stop": (t > start + last_swing.end_s + 0.05) & (t < start + plan.duration + 0.5),
    }
    for name, floor in FLOORS.items():
        for label, window in windows.items():
            ratio = worst_jump(result.logs[name], window, floor)
            assert ratio < 4.0, (name, label, ratio)
    # and the commanded VRP moves less than 2 mm a tick (2 m/s) there
    change = per_tick_change(result.logs["vrp_cmd"])
    assert change[(windows["start"] | windows["stop"])[1:]].max() < 2e-3


WALKS = ("walk_forward", "walk_turn", "walk_sideways", "stairs_up")


@pytest.fixture(scope="module")
def walks():
    return ScenarioRuns()


@pytest.mark.parametrize("name", WALKS)
def test_walks_complete_land_accurately_and_track_the_dcm(walks, name):
    result = walks(name)
    assert not result.fell, result.summary()
    assert result.simulated_s == pytest.approx(result.scenario.duration_s)
    landing = result.landing_errors()
    assert landing.size == len(result.plan.footsteps)
    assert landing.max() < 0.01, landing  # every foot lands within 1 cm of its footstep
    rms, _ = result.dcm_error()
    assert rms < 0.02, rms
    assert result.stance_slip() < 0.002
    assert result.logs["qp_failures"][-1, 0] == 0
    # the robot ends standing where the plan ends (CoM over the middle of the final feet)
    final = result.plan.final_feet
    middle = 0.5 * (final["left"].position + final["right"].position)
    np.testing.assert_allclose(result.logs["com"][-1, :2], middle[:2], atol=0.01)


def test_turn_ends_facing_left(walks):
    result = walks("walk_turn")
    pelvis = result.plant.GetBodyByName("pelvis")
    context = result.plant.CreateDefaultContext()
    result.plant.SetPositionsAndVelocities(context, result.logs["plant_state"][-1])
    rotation = result.plant.EvalBodyPoseInWorld(context, pelvis).rotation().matrix()
    assert np.degrees(np.arctan2(rotation[1, 0], rotation[0, 0])) == pytest.approx(90.0, abs=3.0)


def test_stairs_end_on_the_top_stair(walks):
    result = walks("stairs_up")
    soles = [result.sole_positions(side, slice(-1, None))[0] for side in ("left", "right")]
    for sole in soles:
        assert sole[2] == pytest.approx(0.3, abs=0.005)
    assert result.logs["com"][-1, 2] == pytest.approx(0.3 + result.scenario.controller.dz_vrp, abs=0.01)


@pytest.mark.slow
def test_walk_long_sixty_seconds_without_a_fall_or_drift():
    result = simulate(load_scenario("walk_long"))
    assert not result.fell, result.summary()
    assert result.simulated_s >= 60.0
    assert result.landing_errors().max() < 0.01
    assert result.stance_slip() < 0.002
    rms, _ = result.dcm_error()
    assert rms < 0.02
