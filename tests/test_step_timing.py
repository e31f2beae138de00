"""Step-timing adaptation and the reference hand-over (beyond the paper), on the linear model."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dcm_drake import FootstepLimits, plan_from_footsteps, plan_walk
from dcm_drake.method.step_adjustment import (
    StepAdjustment,
    StepTiming,
    adjustment,
    clamped_adjustment,
    dcm_error,
    handover_fade,
    handover_offset,
    hurried_plan,
    modifiable_footsteps,
    next_step_catches,
    reachable_adjustment,
    shortened_durations,
)
from dcm_drake.method.tracking import dcm_tracking_law
from dcm_drake.method.walking_plan import Footstep, retimed

TIMING = StepTiming()


@pytest.fixture(scope="module")
def plan():
    return plan_walk(6, step_length=0.2)


def swing_of(plan, k):
    """(lift-off, touchdown) of footstep k's swing, from the trajectory's phase times."""
    starts = plan.trajectory.phase_start_times
    return starts[2 * k + 2], starts[2 * k + 3]


def test_retimed_with_the_same_durations_is_the_same_plan(plan):
    same = retimed(plan, plan.trajectory.durations)
    for t in np.linspace(-0.5, plan.duration + 0.5, 97):
        for a, b in zip(same.trajectory.evaluate(t), plan.trajectory.evaluate(t)):
            np.testing.assert_allclose(a, b, atol=1e-12)
    assert same.contact_schedule == plan.contact_schedule


def test_a_retimed_plan_obeys_the_dcm_dynamics_and_ends_at_rest(plan):
    durations = shortened_durations(plan.trajectory.durations, 2, swing_of(plan, 2)[0] + 0.2, 1.0, TIMING)
    fast = retimed(plan, durations)
    traj, b = fast.trajectory, fast.b
    assert traj.duration < plan.duration
    # (3) by central differences, away from the phase boundaries
    for t in np.linspace(0.01, traj.duration - 0.01, 211):
        h = 1e-4  # smaller steps meet the rounding of the 0.05 s double support
        xi_dot = (traj.dcm(t + h) - traj.dcm(t - h)) / (2 * h)
        np.testing.assert_allclose(xi_dot, (traj.dcm(t) - traj.vrp(t)) / b, atol=1e-5)
    # terminal constraint (17): at rest on the final VRP; continuous DCM at every phase boundary
    np.testing.assert_allclose(traj.dcm(traj.duration), traj.vrp_waypoints[-1], atol=1e-12)
    for t in traj.phase_start_times[1:-1]:
        np.testing.assert_allclose(traj.dcm(t - 1e-9), traj.dcm(t + 1e-9), atol=1e-6)
    # the contact schedule follows the new phase times, footsteps and waypoints unchanged
    for phase in fast.contact_schedule[1:]:
        assert phase.start_s in traj.phase_start_times
    np.testing.assert_array_equal(traj.vrp_waypoints, plan.trajectory.vrp_waypoints)


def test_retimed_rejects_bad_durations(plan):
    durations = plan.trajectory.durations
    with pytest.raises(ValueError, match="phase durations expected"):
        retimed(plan, durations[:-1])
    for bad in (0.0, -0.1, np.nan):
        changed = durations.copy()
        changed[5] = bad
        with pytest.raises(ValueError, match="finite and positive"):
            retimed(plan, changed)
    changed = durations.copy()
    changed[0] += 0.1
    with pytest.raises(ValueError, match="initial transfer"):
        retimed(plan, changed)


@settings(max_examples=60, deadline=None)
@given(k=st.integers(0, 4), into=st.floats(-0.15, 0.75), fraction=st.floats(0.0, 1.0))
def test_shortened_durations_stay_within_the_minima(plan, k, into, fraction):
    durations = plan.trajectory.durations
    lift_off, _ = swing_of(plan, k)
    t = lift_off + into
    shorter = shortened_durations(durations, k, t, fraction, TIMING)
    swing = 2 * k + 2
    changed = np.flatnonzero(shorter != durations)
    assert set(changed) <= {swing, swing + 1, swing + 2}
    assert np.all(shorter <= durations + 1e-12)
    # never below the minima, nor landing sooner than min_remaining_swing_s from now
    assert shorter[swing] >= min(durations[swing], TIMING.min_single_support_s) - 1e-12
    assert lift_off + shorter[swing] >= min(lift_off + durations[swing], t + TIMING.min_remaining_swing_s) - 1e-12
    assert shorter[swing + 1] >= TIMING.min_double_support_s - 1e-12
    assert shorter[swing + 2] >= TIMING.min_single_support_s - 1e-12
    if fraction == 0.0:
        np.testing.assert_array_equal(shorter, durations)


def inward_error(plan, k, size):
    """A DCM error of ``size`` m towards footstep k's stance side."""
    stance_side = "left" if plan.footsteps[k].side == "right" else "right"
    return np.array([0.0, size if stance_side == "left" else -size, 0.0])


def test_two_footsteps_cancel_the_error_at_the_first_touchdown(plan):
    """The look-ahead's prediction, checked against plans re-built with the moved footsteps: with
    footstep k clamped and footstep k+1 moved as :func:`next_step_catches` assumes, the re-planned
    DCM reference at footstep k's touchdown is the nominal one plus the error (31)."""
    k = 2
    footsteps = modifiable_footsteps(plan)
    lift_off, touchdown = swing_of(plan, k)
    t = lift_off + 0.3
    xi_err = inward_error(plan, k, 0.08)
    zero = np.zeros((len(footsteps), 3))
    dv_k = reachable_adjustment(plan, footsteps, k, adjustment(footsteps[k], xi_err), zero, FootstepLimits())
    assert abs(dv_k[1]) < abs(xi_err[1] / footsteps[k].s) - 0.01  # clamped: no crossing
    rest = xi_err - footsteps[k].s * dv_k
    influence = plan.trajectory.boundary_maps[0][footsteps[k].phi_ta] @ footsteps[k + 1].weights
    dv_next = rest / influence
    moved = list(plan.footsteps)
    moved[k] = Footstep(moved[k].side, moved[k].position + dv_k, moved[k].yaw)
    moved[k + 1] = Footstep(moved[k + 1].side, moved[k + 1].position + dv_next, moved[k + 1].yaw)
    rebuilt = plan_from_footsteps(moved, plan.initial_feet["left"], plan.initial_feet["right"], plan.timing,
                                  plan.dz_vrp, plan.trajectory.order, limits=None)
    np.testing.assert_allclose(rebuilt.trajectory.dcm(touchdown) - plan.trajectory.dcm(touchdown), xi_err,
                               atol=1e-9)


def catches(plan, footsteps, k, t, dcm, adjustments, limits, margin):
    """:func:`next_step_catches` for the measured ``dcm``, as the adjuster asks it."""
    xi_err, dv = clamped_adjustment(plan, footsteps, k, t, dcm, adjustments, limits)
    return next_step_catches(plan, footsteps, k, xi_err, dv, adjustments, limits, margin)


def hurry(plan, footsteps, k, t, dcm, adjustments, limits, timing):
    """:func:`hurried_plan` for the measured ``dcm``, as the adjuster asks it."""
    xi_err, dv = clamped_adjustment(plan, footsteps, k, t, dcm, adjustments, limits)
    return hurried_plan(plan, footsteps, k, t, xi_err, dv, adjustments, limits, timing)


def test_an_inward_error_hurries_the_steps_and_a_small_one_does_not(plan):
    k = 2
    footsteps = modifiable_footsteps(plan)
    lift_off, touchdown = swing_of(plan, k)
    t = lift_off + 0.2
    zero = np.zeros((len(footsteps), 3))
    xi_ref = plan.trajectory.dcm(t)
    limits = FootstepLimits()
    small = xi_ref + inward_error(plan, k, 0.005)
    assert catches(plan, footsteps, k, t, small, zero, limits, TIMING.reach_margin)
    assert hurry(plan, footsteps, k, t, small, zero, limits, TIMING) is None
    # an outward error the step itself can take: no hurry either
    outward = xi_ref - inward_error(plan, k, 0.03)
    assert hurry(plan, footsteps, k, t, outward, zero, limits, TIMING) is None

    pushed = xi_ref + inward_error(plan, k, 0.07)
    assert not catches(plan, footsteps, k, t, pushed, zero, limits, TIMING.reach_margin)
    fast, fast_footsteps = hurry(plan, footsteps, k, t, pushed, zero, limits, TIMING)
    durations = fast.trajectory.durations
    np.testing.assert_allclose(durations, shortened_durations(plan.trajectory.durations, k, t, 1.0, TIMING))
    assert fast_footsteps[k].touchdown_s == pytest.approx(t + TIMING.min_remaining_swing_s)
    # hurried, the next footstep has more influence at the first touchdown, so it needs less
    assert fast_footsteps[k].touchdown_s < touchdown
    influence = lambda p, f: p.trajectory.boundary_maps[0][f[k].phi_ta] @ f[k + 1].weights  # noqa: E731
    assert influence(fast, fast_footsteps) > 3 * influence(plan, footsteps)
    # disabled, or at the last footstep: never
    off = dataclasses.replace(TIMING, enabled=False)
    assert hurry(plan, footsteps, k, t, pushed, zero, limits, off) is None
    last = len(footsteps) - 1
    assert hurry(plan, footsteps, last, swing_of(plan, last)[0] + 0.2, pushed, zero, limits, TIMING) is None


def test_the_hurried_error_is_measured_against_the_hurried_reference(plan):
    k = 2
    footsteps = modifiable_footsteps(plan)
    t = swing_of(plan, k)[0] + 0.2
    zero = np.zeros((len(footsteps), 3))
    dcm = plan.trajectory.dcm(t) + inward_error(plan, k, 0.07)
    fast, fast_footsteps = hurry(plan, footsteps, k, t, dcm, zero, FootstepLimits(), TIMING)
    np.testing.assert_allclose(dcm_error(fast, fast_footsteps, t, dcm, zero), dcm - fast.trajectory.dcm(t), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(values=st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12), k_xi=st.floats(0.5, 10.0),
       b=st.floats(0.2, 0.4))
def test_the_handover_keeps_the_commanded_vrp(values, k_xi, b):
    xi_old, v_old, xi_new, v_new = np.reshape(values, (4, 3))
    dcm = np.array([0.3, -0.2, 0.9])
    offset = handover_offset((xi_old, v_old), (xi_new, v_new), k_xi, b)
    before = dcm_tracking_law(v_old, xi_old, dcm, k_xi, b)
    after = dcm_tracking_law(v_new + offset, xi_new, dcm, k_xi, b)
    np.testing.assert_allclose(after, before, atol=1e-12)


def test_the_handover_fades_smoothly():
    duration = 0.05
    taus = np.linspace(0.0, duration, 501)
    fade = np.array([handover_fade(tau, duration) for tau in taus])
    assert fade[0] == 1.0 and handover_fade(duration, duration) == 0.0 and handover_fade(1.0, duration) == 0.0
    assert np.all(np.diff(fade) <= 0.0)
    # slope zero at both ends, peak slope of the quintic smoothstep 15 / (8 T)
    slope = np.diff(fade) / np.diff(taus)
    assert abs(slope[0]) < 0.05 / duration and abs(slope[-1]) < 0.05 / duration
    assert np.max(-slope) == pytest.approx(15.0 / 8.0 / duration, rel=1e-3)


def test_step_timing_rejects_bad_values():
    for field, bad in (("min_remaining_swing_s", 0.0), ("min_double_support_s", -1.0),
                       ("min_single_support_s", np.nan), ("reach_margin", 0.0), ("reach_margin", 1.5)):
        with pytest.raises(ValueError, match=field):
            StepTiming(**{field: bad})



SOLE_HALF = np.array([0.11, 0.055])  # our model's sole: 0.22 m x 0.11 m


def lip_walk(push_y, timing, phase=0.2, k_xi=3.0, dt=1e-3):
    """The linear model through a walk with a DCM jump ``push_y`` [m] at ``phase`` of the 4th swing
    (a left one): each tick :class:`StepAdjustment` decides, the VRP follows (41) but stays in
    the support (the stance sole, or the box around both soles in double support), and the DCM
    follows (3) exactly for the tick. Returns (largest distance of the DCM outside the support,
    final DCM, final support); stops once that distance passes 0.5 m (fallen)."""
    plan = plan_walk(8, step_length=0.2)
    method = StepAdjustment(plan, freeze_s=0.1, shift_following=True, timing=timing,
                            blend_s=0.05 if timing else 0.0, k_xi=k_xi)
    index = {id(step): k for k, step in enumerate(plan.footsteps)}
    swing = [p for p in plan.contact_schedule if p.swing_side][3]
    push_tick = round((swing.start_s + phase * swing.duration_s) / dt)
    state, xi, worst = method.initial_state(), plan.trajectory.dcm(0.0).copy(), 0.0
    for tick in range(round((plan.duration + 1.0) / dt)):
        t = tick * dt
        if tick == push_tick:
            xi[1] += push_y
        state = method.update(state, t, xi)
        out = method.outputs(state, t)
        followed, _ = method.plan_for(state.durations)
        offsets = out["footstep_offsets"].reshape(-1, 3)
        feet = {side: step.position[:2] + (offsets[index[id(step)], :2] if id(step) in index else 0.0)
                for side, step in followed.feet_at(t).items()}
        stance = [feet[side] for side in ("left", "right") if followed.contact_phase_at(t).in_contact(side)]
        low, high = np.min(stance, axis=0) - SOLE_HALF, np.max(stance, axis=0) + SOLE_HALF
        v = dcm_tracking_law(out["vrp_adj"], out["dcm_adj"], xi, k_xi, plan.b)
        v[:2] = np.clip(v[:2], low, high)
        xi = v + (xi - v) * np.exp(dt / plan.b)
        worst = max(worst, float(np.linalg.norm(np.maximum(np.maximum(low - xi[:2], xi[:2] - high), 0.0))))
        if worst > 0.5:
            break
    return worst, xi, (low, high)


@pytest.mark.parametrize("push", [0.07, 0.09])
def test_on_the_linear_model_hurried_steps_catch_an_inward_push_that_fixed_timing_cannot(push):
    """A DCM jump towards the stance side, 20 % into a left swing (the stance foot on the right):
    with the paper's fixed timing the DCM runs off the feet; hurried, the walk ends at rest."""
    worst, _, _ = lip_walk(-push, None)
    assert worst > 0.5
    worst, xi, (low, high) = lip_walk(-push, StepTiming())
    assert worst < 0.5
    assert np.all(xi[:2] > low) and np.all(xi[:2] < high)  # at rest over the final feet
