"""From footsteps and timing to VRP waypoints and a contact schedule."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dcm_drake import Footstep, GaitTiming, plan_from_footsteps, plan_walk


def test_walk_starts_and_ends_at_rest_between_the_feet():
    plan = plan_walk(10, step_length=0.25)
    traj = plan.trajectory
    mid0 = 0.5 * (plan.initial_feet["left"].position + plan.initial_feet["right"].position)
    mid1 = 0.5 * (plan.final_feet["left"].position + plan.final_feet["right"].position)
    lift = np.array([0, 0, plan.dz_vrp])
    np.testing.assert_allclose(traj.vrp(0.0), mid0 + lift, atol=1e-12)
    np.testing.assert_allclose(traj.dcm(0.0), mid0 + lift, atol=1e-9)
    np.testing.assert_allclose(traj.dcm_dot(0.0), 0.0, atol=1e-9)
    np.testing.assert_allclose(traj.dcm(traj.duration), mid1 + lift, atol=1e-12)
    np.testing.assert_allclose(traj.vrp_dot(traj.duration), 0.0, atol=1e-12)
    assert plan.b == pytest.approx(math.sqrt(0.94 / 9.81))
    # 9 advancing steps and a closing step: feet side by side at 9 * 0.25 m
    assert len(plan.footsteps) == 10
    np.testing.assert_allclose(plan.final_feet["left"].position, [2.25, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(plan.final_feet["right"].position, [2.25, -0.1, 0.0], atol=1e-12)


def test_contact_schedule_covers_the_plan_and_vrp_sits_on_the_stance_foot():
    timing = GaitTiming(single_support_s=0.7, double_support_s=0.15, initial_transfer_s=0.8, final_transfer_s=1.2)
    plan = plan_walk(6, step_length=0.2, timing=timing, ss_vrp_travel=0.04)
    schedule = plan.contact_schedule
    assert schedule[0].start_s == 0.0
    assert schedule[-1].end_s == pytest.approx(plan.duration)
    for a, b in zip(schedule, schedule[1:]):
        assert a.end_s == pytest.approx(b.start_s)
    singles = [p for p in schedule if p.support != "double"]
    assert [p.swing_side for p in singles] == ["right", "left"] * 3
    for phase in singles:
        assert phase.duration_s == pytest.approx(0.7)
        stance = plan.feet_at(phase.start_s)[phase.support]
        for t in np.linspace(phase.start_s, phase.end_s, 5):
            vrp = plan.trajectory.vrp(t)
            local, _ = Footstep(phase.support, vrp - [0, 0, plan.dz_vrp]).in_frame_of(stance)
            assert abs(local[1]) < 1e-9 and abs(local[2]) < 1e-9 and abs(local[0]) <= 0.02 + 1e-9
        assert plan.contact_phase_at(0.5 * (phase.start_s + phase.end_s)) is phase
        assert not phase.in_contact(phase.swing_side) and phase.in_contact(phase.support)


def test_turn_stairs_and_sideways():
    turn = plan_walk(6, step_length=0.1, turn_per_step=math.pi / 10)
    assert turn.footsteps[0].side == "left"  # turning left: the left foot leads
    assert turn.final_feet["left"].yaw == pytest.approx(5 * math.pi / 10)
    stairs = plan_walk(4, step_length=0.25, step_height=0.1)
    heights = [f.position[2] for f in stairs.footsteps]
    np.testing.assert_allclose(heights, [0.1, 0.2, 0.3, 0.3])
    # the VRP follows the footstep height during single support (3-D VRP)
    last_single = [p for p in stairs.contact_schedule if p.support != "double"][-1]
    assert stairs.trajectory.vrp(last_single.start_s + 0.1)[2] == pytest.approx(0.3 + 0.94)
    side = plan_walk(4, step_length=0.0, lateral_step=0.1, step_width=0.25)
    assert side.footsteps[0].side == "left"
    assert side.final_feet["left"].position[1] == pytest.approx(0.3 + 0.125)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 12),
    length=st.floats(-0.2, 0.35),
    turn=st.floats(-0.3, 0.3),
    height=st.floats(-0.1, 0.1),
    order=st.sampled_from([1, 3, 5]),
)
def test_random_walks_are_continuous_and_at_rest_at_both_ends(n, length, turn, height, order):
    plan = plan_walk(n, step_length=length, turn_per_step=turn, step_height=height, step_width=0.22, order=order)
    traj = plan.trajectory
    np.testing.assert_allclose(traj.dcm_dot(0.0), 0.0, atol=1e-8)
    np.testing.assert_allclose(traj.dcm(traj.duration), traj.vrp(traj.duration), atol=1e-9)
    for tb in traj.phase_start_times[1:-1]:
        np.testing.assert_allclose(traj.vrp(tb - 1e-9), traj.vrp(tb + 1e-9), atol=1e-6)
        np.testing.assert_allclose(traj.dcm(tb - 1e-9), traj.dcm(tb + 1e-9), atol=1e-6)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_steps": 0}, "n_steps"),
        ({"n_steps": 2.5}, "n_steps"),
        ({"n_steps": 4, "step_length": float("nan")}, "step_length"),
        ({"n_steps": 4, "step_width": 0.0}, "step_width"),
        ({"n_steps": 4, "step_length": 0.9}, "unreachable.*max_forward"),
        ({"n_steps": 4, "step_width": 0.05}, "unreachable.*min_width"),
        ({"n_steps": 4, "turn_per_step": 1.2}, "unreachable.*max_turn"),
        ({"n_steps": 4, "step_height": 0.4}, "unreachable.*max_rise"),
        ({"n_steps": 4, "first_swing": "middle"}, "side"),
        ({"n_steps": 4, "dz_vrp": -0.9}, "dz_vrp"),
    ],
)
def test_bad_walks_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        plan_walk(**kwargs)


def test_bad_timing_and_footsteps_raise():
    with pytest.raises(ValueError, match="single_support_s"):
        GaitTiming(single_support_s=0.0)
    with pytest.raises(ValueError, match="double_support_s"):
        GaitTiming(double_support_s=float("nan"))
    with pytest.raises(ValueError, match="finite 3-vector"):
        Footstep("left", [0.0, np.inf, 0.0])
    left, right = Footstep("left", [0, 0.1, 0]), Footstep("right", [0, -0.1, 0])
    with pytest.raises(ValueError, match="empty plan"):
        plan_from_footsteps([], left, right)
    with pytest.raises(ValueError, match="alternate"):
        plan_from_footsteps([Footstep("right", [0.2, -0.1, 0]), Footstep("right", [0.4, -0.1, 0])], left, right)
