"""The 1 kHz paths on Python floats and the planning layer's tables, against the straightforward
numpy forms of the same equations (bit for bit where they do the same operations) and the ODEs."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import rk4
from test_preview import plans as trajectories  # random DcmTrajectory plans
from dcm_drake import DcmTrajectory, plan_walk
from dcm_drake.method.interpolation import phase_polynomials, polyval
from dcm_drake.method.preview import PhaseTable, backward_iteration, start_dcms
from dcm_drake.method.step_adjustment import StepAdjustment
from dcm_drake.method.swing import SwingParams, evaluate_quintic, quintic_to_rest, quintic_to_rest_at, swing_reference
from dcm_drake.method.swing import swing_reference_floats
from dcm_drake.method.transitions import solve_d2_waypoint, waypoint_boundary_matrix

B = math.sqrt(0.94 / 9.81)


def times_of(traj, n=41):
    return np.linspace(-0.2, traj.duration + 0.2, n).tolist() + traj.phase_start_times.tolist()


def numpy_references(traj, t):
    """(5), (10) and its derivative with numpy 3-vectors, as the paper writes them: the form the
    float path replaced."""
    phi, tl, held = traj.locate(t)
    kind, v0, dv, c = traj._kind[phi], traj._v0[phi], traj._dv[phi], traj._c[phi]
    gamma = math.exp((tl - traj._duration_list[phi]) / traj.b)
    return (v0 + polyval(traj._f[kind], tl) * dv,
            v0 + polyval(traj._sigma[kind], tl) * dv + gamma * c,
            polyval(traj._sigma_dot[kind], tl) * dv + (gamma / traj.b) * c)


@settings(max_examples=40, deadline=None)
@given(trajectories())
def test_evaluate_on_floats_is_the_numpy_form_bit_for_bit(traj):
    for t in times_of(traj):
        fast = traj.evaluate_floats(t)
        assert [np.array(x).tolist() for x in traj.evaluate(t)] == list(fast)
        if not traj.locate(t)[2]:
            assert [x.tolist() for x in numpy_references(traj, t)] == list(fast)
        assert list(fast) == [traj.vrp(t).tolist(), traj.dcm(t).tolist(), traj.dcm_dot(t).tolist()]


@settings(max_examples=25, deadline=None)
@given(trajectories())
def test_com_on_floats_solves_its_ode_and_is_continuous(traj):
    # CoM from a start off the DCM, integrated phase by phase (RK4, independent of the closed form).
    com0 = traj.dcm(0.0) + np.array([0.01, -0.02, 0.003])
    x = com0
    for phi in range(traj.n_phases):
        lo, hi = traj.phase_start_times[phi], traj.phase_start_times[phi + 1]
        times, xs = rk4(lambda t, y: -(y - traj.dcm(t)) / B, x, np.nextafter(lo, np.inf), np.nextafter(hi, 0.0), 250)
        got = np.array([traj.com_and_velocity_floats(t, com0)[0] for t in times])
        np.testing.assert_allclose(got, xs, atol=1e-8 * max(1.0, np.abs(xs).max()))
        x = xs[-1]
    for t in times_of(traj, 13):
        com, com_dot = traj.com_and_velocity_floats(t)
        assert [com, com_dot] == [v.tolist() for v in traj.com_and_velocity(t)]
        # xdot = -(x - xi)/b (2), relative to the largest velocity of random plans
        np.testing.assert_allclose(com_dot, -(np.array(com) - traj.dcm(t)) / B, atol=1e-8 * max(1.0, np.abs(com_dot).max()))


@settings(max_examples=40, deadline=None)
@given(trajectories(), st.integers(0, 2**32 - 1))
def test_moved_references_are_the_weights_applied_to_the_offsets(traj, seed):
    offsets = np.random.default_rng(seed).uniform(-0.1, 0.1, (traj.n_waypoints, 3))
    for t in times_of(traj, 17):
        vrp, dcm, dcm_dot = traj.moved_references(t, offsets)
        np.testing.assert_allclose(vrp, traj.vrp(t) + traj.vrp_weights(t) @ offsets, atol=1e-12)
        np.testing.assert_allclose(dcm, traj.dcm(t) + traj.dcm_weights(t) @ offsets, atol=1e-12)
        held = traj.locate(t)[2]
        np.testing.assert_allclose(dcm_dot, 0.0 if held else (dcm - vrp) / traj.b, atol=1e-12)
    # the same as planning anew through the moved waypoints (27)
    moved = DcmTrajectory(traj.vrp_waypoints + offsets, traj.durations, traj.b, traj.order)
    for t in times_of(traj, 9):
        np.testing.assert_allclose(traj.moved_references(t, offsets)[1], moved.dcm(t), atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(trajectories())
def test_a_table_of_distinct_durations_gives_the_backward_iteration_of_every_phase(traj):
    durations = traj.durations
    distinct, kinds = np.unique(durations, return_inverse=True)
    poly = phase_polynomials(traj.order, distinct, traj.b)
    table = PhaseTable.of(poly, durations, kinds.astype(np.intp))
    wp = traj.vrp_waypoints
    general = backward_iteration(phase_polynomials(traj.order, durations, traj.b), wp)
    np.testing.assert_allclose(np.reshape(table.start_dcms(wp.ravel().tolist()), (-1, 3)), general, atol=1e-12)
    assert start_dcms(poly, wp, 1, kinds.astype(np.intp)) == table.start_dcms(wp[1:].ravel().tolist(), 1)
    fast = DcmTrajectory.from_table(wp, table)
    for t in times_of(traj, 11):
        np.testing.assert_allclose(fast.evaluate_floats(t), traj.evaluate_floats(t), atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(trajectories())
def test_d2_solved_on_floats_is_the_block_system_25(traj):
    if traj.n_phases < 2:
        return
    wp = traj.vrp_waypoints
    rhs = wp.copy()
    rhs[1] = wp[0]  # b_wp = [v_ini; v_ini; v_wp,uc; v_end]
    expected = np.linalg.solve(waypoint_boundary_matrix(traj.durations, traj.b, traj.order), rhs.ravel())
    solved, starts = solve_d2_waypoint(wp.copy(), phase_polynomials(traj.order, traj.durations, traj.b))
    np.testing.assert_allclose(solved.ravel(), expected, atol=1e-9 * max(1.0, np.abs(expected).max()))
    np.testing.assert_allclose(starts[0], solved[0], atol=1e-9 * max(1.0, np.abs(solved).max()))  # D2


@pytest.mark.parametrize("params", [SwingParams(), SwingParams(lift_s=0.1), SwingParams(0.08, 0.1, 0.05)])
def test_swing_reference_on_floats_matches_the_array_form(params):
    start, target = [0.1, 0.2, 0.0, 0.1], [0.45, 0.25, 0.05, -0.2]
    for t in np.linspace(-0.1, 0.9, 51):
        p, v, a, yaw = swing_reference(np.array(start), np.array(target), 0.8, t, params)
        fp, fv, fa, fyaw = swing_reference_floats(start, target, 0.8, t, params)
        assert (p.tolist(), v.tolist(), a.tolist(), yaw) == (fp, fv, fa, fyaw)


def test_quintic_to_rest_on_floats_matches_its_coefficients():
    rng = np.random.default_rng(3)
    for _ in range(20):
        p0, v0, a0, p1 = rng.normal(size=(4, 2))
        duration, t = rng.uniform(0.1, 0.5), rng.uniform(0.0, 0.1)
        expected = evaluate_quintic(quintic_to_rest(p0, v0, a0, p1, duration), t)
        for given_as in (np.asarray, lambda x: np.asarray(x).tolist()):
            got = quintic_to_rest_at(*(given_as(x) for x in (p0, v0, a0, p1)), duration, t)
            np.testing.assert_allclose(got, expected, atol=1e-12)


def test_the_walk_planned_twice_is_the_same_and_shares_only_immutable_parts():
    first, second = plan_walk(10, step_length=0.25), plan_walk(10, step_length=0.25)
    assert first is not second and first.trajectory is not second.trajectory
    def described(phase):
        return (*phase[:4], *(None if step is None else step.pose for step in phase[4:]))

    assert [described(p) for p in first.contact_schedule] == [described(p) for p in second.contact_schedule]
    for name in ("vrp_waypoints", "dcm_phase_start", "dcm_phase_end", "A_xi0"):
        np.testing.assert_array_equal(getattr(first.trajectory, name), getattr(second.trajectory, name))
    for footstep in first.footsteps:
        assert not footstep.position.flags.writeable
        assert footstep.pose == (*footstep.position.tolist(), footstep.yaw)
    assert not first.trajectory.dcm_phase_start.flags.writeable


def test_the_step_adjustment_passes_on_what_it_does_not_change():
    plan = plan_walk(4, step_length=0.2)
    method = StepAdjustment(plan)
    state = method.initial_state()
    swing = method.footsteps[1]
    t = 0.5 * (swing.lift_off_s + swing.touchdown_s)
    state = method.update(state, t, plan.trajectory.dcm(t))  # footstep 0 lands: the state changes
    assert state.k == 1
    later = method.update(state, t + 1e-3, plan.trajectory.dcm(t + 1e-3) + [0.01, 0.0, 0.0])
    assert later.committed is state.committed and later.durations is state.durations
    assert later.handover is state.handover and later.dv is not state.dv
    assert later.dv[0] > 0.0 and state.dv[0] == 0.0  # (and the input state was not changed)


@settings(max_examples=25, deadline=None)
@given(trajectories())
def test_references_into_is_evaluate_and_com_and_velocity(traj):
    """The planner's one compiled call gives the five references of evaluate() and
    com_and_velocity(), bit for bit, before, inside and after the plan; a NaN time is refused."""
    out = np.full((5, 3), np.nan)
    com0 = traj.dcm(0.0) + np.array([0.01, 0.0, -0.002])
    for t in times_of(traj, 17):
        for start in (None, com0):
            traj.references_into(t, out, start)
            expected = [*traj.evaluate(t), *traj.com_and_velocity(t, start)]
            assert out.tolist() == [x.tolist() for x in expected]
    with pytest.raises(ValueError, match="NaN"):
        traj.references_into(float("nan"), out)


_finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
_vec3 = st.lists(_finite, min_size=3, max_size=3).map(np.array)


@settings(max_examples=200, deadline=None)
@given(_vec3, _vec3, _vec3, _vec3, st.floats(1e-4, 1e-2), st.floats(1.0, 200.0),
       st.one_of(st.floats(0.1, 100.0), st.lists(st.sampled_from([0.0, 5.0, 30.0]), min_size=3, max_size=3)))
def test_observer_tick_is_the_recursion_bit_for_bit(p_hat, known, f_hat_last, velocity, dt, mass, gain):
    """The DisturbanceObserver's compiled tick equals (46) then (45) by the numpy functions."""
    from dcm_drake.method.observer import estimate_perturbation, observer_tick, propagate_momentum

    t_last = 0.25
    held = np.r_[p_hat, 1.0, t_last]
    f_hat, held_next = np.empty(3), np.empty(5)
    gain_per_axis = np.broadcast_to(np.asarray(gain, dtype=float), (3,)).copy()
    observer_tick(held, known, f_hat_last, velocity, t_last + dt, mass, gain_per_axis, f_hat, held_next)
    expected_p = propagate_momentum(p_hat, known, f_hat_last, (t_last + dt) - t_last)
    expected_f = estimate_perturbation(expected_p, velocity, mass, np.asarray(gain, dtype=float))
    assert f_hat.tobytes() == expected_f.tobytes()
    assert held_next.tobytes() == np.r_[expected_p, 1.0, t_last + dt].tobytes()


@settings(max_examples=200, deadline=None)
@given(st.lists(_finite, min_size=12, max_size=12), _vec3, _vec3, _vec3, st.floats(1.0, 2000.0),
       st.booleans())
def test_bias_and_force_sum_is_the_numpy_form_bit_for_bit(values, perturbation, com, vrp_cmd, force_gain, no_force):
    """The whole-body controller's compiled h and F_des equal the numpy form (damping, F_hat on the
    base's linear rows; ``desired_contact_force``'s arithmetic, and subtracting a zero F_hat changes no bit)."""
    from dcm_drake.control.kernels import bias_and_force_sum

    values = np.array(values)
    damping, v, model_h = values[:4].copy(), values[4:8].copy(), values[8:].copy()
    if no_force:
        perturbation = np.zeros(3)
    weight_force = np.array([0.0, 0.0, 9.81 * 40.0])
    h, force = np.empty(4), np.empty(3)
    bias_and_force_sum(damping, v, model_h, 1, perturbation, com, vrp_cmd, force_gain, weight_force, h, force)
    expected_h = damping * v + model_h
    expected_h[1:4] -= perturbation
    expected_force = force_gain * (com - vrp_cmd) + weight_force
    if not no_force:
        expected_force -= perturbation
    assert h.tobytes() == expected_h.tobytes()
    assert force.tobytes() == expected_force.tobytes()


@settings(max_examples=200, deadline=None)
@given(_vec3, _vec3, _vec3, _vec3, st.booleans(), st.floats(-1e-2, -1e-5), st.lists(st.booleans(), min_size=3, max_size=3))
def test_commanded_vrp_into_is_the_numpy_law_bit_for_bit(vrp_ref, dcm_ref, dcm, force, shifted, shift_factor, axes):
    """The tracking system's compiled (24) on the references shifted by (47)-(49) equals the numpy form."""
    from dcm_drake.method.tracking import commanded_vrp, commanded_vrp_into, tracking_gain

    gain, mask, out = tracking_gain(np.array([2.0, 3.0, 5.0]), 0.31), np.array(axes, dtype=float), np.empty(3)
    commanded_vrp_into(vrp_ref, dcm_ref, dcm, gain, shifted, shift_factor, mask, force, out)
    if shifted:
        shift = shift_factor * (mask * force)
        vrp_ref, dcm_ref = vrp_ref + shift, dcm_ref + shift
    assert out.tobytes() == commanded_vrp(vrp_ref, dcm_ref, dcm, gain).tobytes()


@settings(max_examples=40, deadline=None)
@given(trajectories(), st.integers(0, 2**32 - 1))
def test_moved_references_into_is_moved_references_and_dcm_weights(traj, seed):
    """The step adjuster's compiled references of a moved plan (and the DCM's weights, for d_phi
    (35)) are those of the float path, bit for bit, before, inside and after the plan (where numpy's
    BLAS sums the end map's product as ``kernels._row_times`` does, as on our machine)."""
    offsets = np.random.default_rng(seed).uniform(-0.1, 0.1, (traj.n_waypoints, 3))
    out, weights = np.full((3, 3), np.nan), np.full(traj.n_waypoints, np.nan)
    for t in times_of(traj, 17):
        traj.moved_references_into(t, offsets, out, weights)
        assert out.tolist() == [x.tolist() for x in traj.moved_references(t, offsets)]
        assert weights.tolist() == traj.dcm_weights(t).tolist()
    with pytest.raises(ValueError, match="NaN"):
        traj.moved_references_into(float("nan"), offsets, out, weights)


def _float_path_tick(method, state, t, dcm):
    """One tick of ``method`` (a StepAdjustment) by its Python float and numpy functions, the forms
    the compiled calls of ``step`` replaced: ``(dv, outputs)``."""
    from dcm_drake.method import step_adjustment as sa

    plan, footsteps = method.plan_for(state.durations)
    k = state.k
    if k < len(footsteps) and t < footsteps[k].touchdown_s - method.freeze_s:
        _, dv = sa.clamped_adjustment(plan, footsteps, k, t, dcm, state.committed, method.limits,
                                      method.shift_following)
    else:
        dv = state.dv
    adjustments = sa._all_adjustments(state.committed, k, dv)
    vrp, xi, xi_dot = sa.references(plan.trajectory, t, sa.waypoint_offsets(footsteps, adjustments))
    delta = sa.adaptation(plan.trajectory, footsteps[k], t) if k < len(footsteps) else 0.0
    moved = sa.footstep_positions_offsets(adjustments, method.shift_following)
    return dv, [xi, vrp, xi_dot, delta * np.diag([1.0, 1.0, 0.0]).ravel(), moved.ravel()]


@pytest.mark.parametrize("shift_following", [False, True])
def test_the_step_adjusters_compiled_tick_is_its_float_path(shift_following):
    """StepAdjustment.step (compiled calls and numpy's dot of (34)) decides and outputs what the
    Python float functions and numpy's products give, bit for bit, through a walk with a pushed
    DCM: clamped and unclamped adjustments, a step near the end, the frozen windows and the
    touchdowns. (Bit for bit where numpy's BLAS sums the products as the kernels do: OpenBLAS's
    x86-64 kernels, our machine's; elsewhere they may differ in the last bits.)"""
    from dcm_drake.method.walking_plan import FootstepLimits

    plan = plan_walk(4, step_length=0.2)
    method = StepAdjustment(plan, FootstepLimits(), shift_following=shift_following)
    state, rng = method.initial_state(), np.random.default_rng(3)
    push = np.zeros(3)
    for tick in range(int(plan.trajectory.duration / 2e-3) + 50):  # (past the end: held on the last waypoint)
        t = tick * 2e-3
        push = push + rng.normal(0.0, 2e-3, 3) * [1.0, 1.0, 0.1]  # a random walk of the DCM error
        dcm = plan.trajectory.dcm(t) + push
        decided, outputs = method.step(state, t, dcm, t)
        if decided.k == state.k:  # (the float path does not commit touchdowns)
            dv, expected = _float_path_tick(method, state, t, dcm)
            assert decided.dv.tolist() == dv.tolist()
            assert [x.tolist() for x in outputs] == [np.asarray(x, dtype=float).tolist() for x in expected]
        assert [x.tolist() for x in outputs] == [x.tolist() for x in method.outputs(decided, t).values()]
        state = decided


def _rounding_bound(terms_abs_sum, n):
    """A bound on the difference of two float sums of ``n`` products in any order (with or without
    fused multiply-adds): ``2 n eps`` times the sum of the products' magnitudes."""
    return 2.0 * n * np.finfo(float).eps * terms_abs_sum


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 14), st.integers(2, 30), st.integers(0, 2**32 - 1), st.booleans())
def test_the_compiled_products_of_the_step_adjusters_tick_are_numpys(n_steps, n_wp, seed, shift_following):
    """The step adjuster's compiled products, S_adj^T dv (29), a row of the end map (23) times the
    waypoint offsets and |dv - wanted|, equal numpy's to rounding (bit for bit where OpenBLAS sums
    as they do, as on our machine: the tick test above checks that), for any sizes."""
    from dcm_drake.method import kernels

    rng = np.random.default_rng(seed)
    weights = rng.uniform(-1.0, 1.0, (n_steps, n_wp)) * (rng.random((n_steps, n_wp)) < 0.6)
    committed, dv = rng.uniform(-0.1, 0.1, (n_steps, 3)), rng.uniform(-0.1, 0.1, 3)
    k = int(rng.integers(0, n_steps + 1))  # (n_steps: no modifiable footstep)
    adjustments, moved, offsets = (np.full(shape, np.nan) for shape in [(n_steps, 3), (n_steps, 3), (n_wp, 3)])
    kernels.adjusted_waypoint_offsets(committed, k, dv, shift_following, weights, adjustments, moved, offsets)
    expected = committed.copy()
    if k < n_steps:
        expected[k] += dv
    assert adjustments.tolist() == expected.tolist()
    assert moved.tolist() == (np.cumsum(expected, axis=0) if shift_following else expected).tolist()
    bound = _rounding_bound(np.abs(weights).T @ np.abs(expected), n_steps)
    assert np.all(np.abs(offsets - weights.T @ expected) <= bound)

    row = rng.uniform(-1.0, 1.0, n_wp)
    for i in range(3):
        value = kernels._row_times(row, offsets, i)
        assert abs(value - (row @ offsets)[i]) <= _rounding_bound(np.abs(row) @ np.abs(offsets[:, i]), n_wp)
    a, b = rng.uniform(-1.0, 1.0, 3), rng.uniform(-1.0, 1.0, 3)
    assert abs(kernels.squared_distance(a, b) - (a - b).dot(a - b)) <= _rounding_bound((a - b).dot(a - b), 3)
