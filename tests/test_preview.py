"""The multi-step preview (11)-(23) and the closed-form CoM, against independent evidence."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import rk4
from dcm_drake import DcmTrajectory
from dcm_drake.method.interpolation import SUPPORTED_ORDERS, phase_weights

B = math.sqrt(0.94 / 9.81)


def zigzag(n_wp=7, seed=0):
    rng = np.random.default_rng(seed)
    waypoints = np.column_stack(
        [np.linspace(0, 1.2, n_wp), 0.1 * (-1.0) ** np.arange(n_wp), 0.94 + 0.05 * rng.standard_normal(n_wp)]
    )
    durations = rng.uniform(0.15, 0.9, n_wp - 1)
    return waypoints, durations


@st.composite
def plans(draw):
    n_wp = draw(st.integers(2, 12))
    coords = st.floats(-1.0, 1.0, allow_nan=False)
    waypoints = np.array(draw(st.lists(st.tuples(coords, coords, coords), min_size=n_wp, max_size=n_wp)))
    durations = np.array(draw(st.lists(st.floats(0.05, 1.5), min_size=n_wp - 1, max_size=n_wp - 1)))
    order = draw(st.sampled_from(SUPPORTED_ORDERS))
    return DcmTrajectory(waypoints, durations, B, order)


def integrate_phase_by_phase(traj, rhs, y0, backwards, steps=400):
    """RK4 over each phase's open interval, so no step straddles a VRP jump (order 0) or a kink.

    Returns all sample times and states, the state carried from phase to phase.
    """
    starts = traj.phase_start_times
    phases = range(traj.n_phases - 1, -1, -1) if backwards else range(traj.n_phases)
    y, all_t, all_y = np.asarray(y0, dtype=float), [], []
    for phi in phases:
        lo, hi = np.nextafter(starts[phi], np.inf), np.nextafter(starts[phi + 1], 0.0)
        times, ys = rk4(rhs, y, hi, lo, steps) if backwards else rk4(rhs, y, lo, hi, steps)
        all_t.append(times)
        all_y.append(ys)
        y = ys[-1]
    return np.concatenate(all_t), np.concatenate(all_y)


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_dcm_solves_its_ode_over_the_whole_plan(order):
    """Backward RK4 of xi_dot = (xi - v)/b from the terminal constraint reproduces dcm(t) everywhere."""
    traj = DcmTrajectory(*zigzag(), B, order)
    times, xs = integrate_phase_by_phase(
        traj, lambda t, x: (x - traj.vrp(t)) / B, traj.vrp_waypoints[-1], backwards=True
    )
    np.testing.assert_allclose(traj.dcm(times), xs, atol=1e-9)


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_dcm_dot_matches_finite_differences_and_the_ode(order):
    traj = DcmTrajectory(*zigzag(), B, order)
    times = np.linspace(0.01, traj.duration - 0.01, 97)
    h = 1e-6
    fd = (traj.dcm(times + h) - traj.dcm(times - h)) / (2 * h)
    # skip samples that straddle a phase boundary (order 0: the VRP jumps there)
    away = np.min(np.abs(times[:, None] - traj.phase_start_times[None, :]), axis=1) > 2 * h
    np.testing.assert_allclose(traj.dcm_dot(times)[away], fd[away], atol=1e-6)
    np.testing.assert_allclose(traj.dcm_dot(times), (traj.dcm(times) - traj.vrp(times)) / B, atol=1e-12)
    fd_v = (traj.vrp(times + h) - traj.vrp(times - h)) / (2 * h)
    np.testing.assert_allclose(traj.vrp_dot(times)[away], fd_v[away], atol=1e-6)


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_continuity_at_every_phase_boundary(order):
    traj = DcmTrajectory(*zigzag(), B, order)
    eps = 1e-9
    for tb in traj.phase_start_times[1:-1]:
        before, after = tb - eps, tb + eps
        np.testing.assert_allclose(traj.dcm(before), traj.dcm(after), atol=1e-7)
        jumps = [np.linalg.norm(fn(after) - fn(before)) for fn in (traj.vrp, traj.vrp_dot, traj.vrp_ddot)]
        continuous = {0: 0, 1: 1, 3: 2, 5: 3}[order]  # VRP, velocity, acceleration
        for k, jump in enumerate(jumps):
            if k < continuous:
                assert jump < 1e-5, (order, k, tb, jump)
    if order == 0:  # the test above can fail: order 0 jumps
        assert any(np.linalg.norm(traj.vrp(t + eps) - traj.vrp(t - eps)) > 1e-3 for t in traj.phase_start_times[1:-1])


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_terminal_constraint(order):
    traj = DcmTrajectory(*zigzag(), B, order)
    np.testing.assert_allclose(traj.dcm(traj.duration), traj.vrp_waypoints[-1], atol=1e-12)
    np.testing.assert_allclose(traj.dcm_phase_end[-1], traj.vrp_waypoints[-1], atol=1e-15)
    np.testing.assert_array_equal(traj.dcm(traj.duration + 5.0), traj.vrp_waypoints[-1])
    np.testing.assert_array_equal(traj.dcm_dot(traj.duration + 5.0), np.zeros(3))


def independent_start_map(traj):
    """(20) assembled as the paper writes it: (I - A_gamma A_BWI)^-1 (A_alpha_beta + A_gamma A_TC)."""
    n_phi, n_wp = traj.n_phases, traj.n_waypoints
    A_gamma, A_ab = np.zeros((n_phi, n_phi)), np.zeros((n_phi, n_wp))
    for phi, T in enumerate(traj.durations):
        alpha0, beta0, gamma0 = phase_weights(0.0, T, traj.b, traj.order)
        A_gamma[phi, phi] = gamma0
        A_ab[phi, phi], A_ab[phi, phi + 1] = alpha0, beta0
    A_bwi = np.eye(n_phi, k=1)  # xi_T,phi = xi_0,phi+1
    A_tc = np.zeros((n_phi, n_wp))
    A_tc[-1, -1] = 1.0  # xi_T,n_phi = v_wp,n_wp
    start = np.linalg.solve(np.eye(n_phi) - A_gamma @ A_bwi, A_ab + A_gamma @ A_tc)
    end = A_bwi @ start + A_tc
    return np.kron(start, np.eye(3)), np.kron(end, np.eye(3))


@settings(max_examples=60, deadline=None)
@given(plans())
def test_matrices_reproduce_the_recursion(traj):
    v_wp = traj.vrp_waypoints.ravel()
    assert traj.A_xi0.shape == traj.A_xiT.shape == (3 * traj.n_phases, 3 * traj.n_waypoints)
    np.testing.assert_allclose(traj.A_xi0 @ v_wp, traj.dcm_phase_start.ravel(), atol=1e-9)
    np.testing.assert_allclose(traj.A_xiT @ v_wp, traj.dcm_phase_end.ravel(), atol=1e-9)
    start, end = independent_start_map(traj)
    np.testing.assert_allclose(traj.A_xi0, start, atol=1e-9)
    np.testing.assert_allclose(traj.A_xiT, end, atol=1e-9)
    for t in np.linspace(-0.1, traj.duration + 0.1, 23):
        A = traj.A_xi(t)
        assert A.shape == (3, 3 * traj.n_waypoints)
        np.testing.assert_allclose(A @ v_wp, traj.dcm(t), atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(plans())
def test_random_plans_are_consistent(traj):
    """DCM continuity, the ODE and the terminal constraint on random plans."""
    for tb in traj.phase_start_times[1:-1]:
        np.testing.assert_allclose(traj.dcm(tb - 1e-10), traj.dcm(tb + 1e-10), atol=1e-6)
    ts = np.linspace(0, traj.duration, 31)
    # Velocities: (dcm - vrp)/b cancels O(1 m) terms over b ~ 0.3 s, and random plans (2 m waypoint
    # jumps in 0.05 s phases) reach several m/s: compare relative to the largest velocity, to 1e-8.
    dcm_dot = traj.dcm_dot(ts)
    np.testing.assert_allclose(dcm_dot, (traj.dcm(ts) - traj.vrp(ts)) / traj.b, atol=1e-8 * max(1.0, np.abs(dcm_dot).max()))
    np.testing.assert_allclose(traj.dcm(traj.duration), traj.vrp_waypoints[-1], atol=1e-9)
    com_dot = traj.com_dot(ts)
    np.testing.assert_allclose(com_dot, (traj.dcm(ts) - traj.com(ts)) / traj.b, atol=1e-8 * max(1.0, np.abs(com_dot).max()))


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_com_closed_form_against_forward_integration(order):
    traj = DcmTrajectory(*zigzag(), B, order)
    com0 = traj.dcm(0.0) + np.array([0.02, -0.01, 0.005])
    times, xs = integrate_phase_by_phase(traj, lambda t, x: -(x - traj.dcm(t)) / B, com0, backwards=False)
    np.testing.assert_allclose(traj.com(times, com0=com0), xs, atol=1e-9)
    # after the end the DCM rests on the last waypoint and the CoM converges to it
    times, xs = rk4(lambda t, x: -(x - traj.dcm(t)) / B, xs[-1], times[-1], traj.duration + 1.0, 500)
    np.testing.assert_allclose(traj.com(times, com0=com0), xs, atol=1e-9)
    np.testing.assert_allclose(traj.com_dot(times, com0=com0), -(xs - traj.dcm(times)) / B, atol=1e-8)
    # default: starts at the DCM, i.e. at rest
    np.testing.assert_allclose(traj.com(0.0), traj.dcm(0.0))


def test_evaluate_returns_the_three_references():
    traj = DcmTrajectory(*zigzag(), B, 5)
    vrp, dcm, dcm_dot = traj.evaluate(1.234)
    np.testing.assert_array_equal(vrp, traj.vrp(1.234))
    np.testing.assert_array_equal(dcm, traj.dcm(1.234))
    np.testing.assert_array_equal(dcm_dot, traj.dcm_dot(1.234))
    assert traj.vrp(1.0).shape == (3,) and traj.com(np.array([0.1, 0.2])).shape == (2, 3)


GOOD_WP, GOOD_T = np.zeros((3, 3)), np.ones(2)


@pytest.mark.parametrize(
    "waypoints, durations, b, order, match",
    [
        (np.full((3, 3), np.nan), GOOD_T, B, 5, "finite"),
        (np.array([[0, 0, np.inf], [0, 0, 0], [1, 1, 1]]), GOOD_T, B, 5, "finite"),
        (GOOD_WP, [1.0, 0.0], B, 5, "positive"),
        (GOOD_WP, [1.0, -0.2], B, 5, "positive"),
        (GOOD_WP, [1.0, np.nan], B, 5, "positive"),
        (GOOD_WP, [1.0], B, 5, "shape"),
        (GOOD_WP, [1.0, 1.0, 1.0], B, 5, "shape"),
        (np.zeros((3, 2)), GOOD_T, B, 5, "shape"),
        (np.zeros((0, 3)), [], B, 5, "empty"),
        (np.zeros((1, 3)), [], B, 5, "empty"),
        (GOOD_WP, GOOD_T, B, 4, "order"),
        (GOOD_WP, GOOD_T, -0.3, 5, "time constant"),
        (GOOD_WP, GOOD_T, 0.0, 5, "time constant"),
        (GOOD_WP, GOOD_T, np.nan, 5, "time constant"),
    ],
)
def test_bad_input_raises_value_error(waypoints, durations, b, order, match):
    with pytest.raises(ValueError, match=match):
        DcmTrajectory(waypoints, durations, b, order)


def test_bad_times_and_com0_raise():
    traj = DcmTrajectory(GOOD_WP, GOOD_T, B)
    with pytest.raises(ValueError, match="NaN"):
        traj.dcm(float("nan"))
    with pytest.raises(ValueError, match="com0"):
        traj.com(0.5, com0=[0.0, 0.0])


@settings(max_examples=40, deadline=None)
@given(plans(), st.integers(0, 2**32 - 1), st.booleans())
def test_a_piece_at_rest_gives_the_same_references_throughout(traj, seed, standing):
    """What ``pieces_at_rest`` claims holds, bit for bit, at random times of each piece; the held
    ends are at rest, a phase whose VRP moves is not, and one that stands (its two waypoints the
    same) is, but for a CoM constant rounded away from zero."""
    if standing:  # one waypoint twice: a phase at rest, up to the CoM constant's rounding
        traj = DcmTrajectory(np.repeat(traj.vrp_waypoints[:1], 2, axis=0), traj.durations[:1], B, traj.order)
    rng, starts = np.random.default_rng(seed), traj.phase_start_times
    spans = [(-2.0, 0.0), *zip(starts[:-1], starts[1:]), (starts[-1], starts[-1] + 2.0)]
    at_rest = traj.pieces_at_rest
    assert at_rest[0] and len(at_rest) == traj.n_phases + 2
    for piece, ((start, end), rest) in enumerate(zip(spans, at_rest)):
        times = [t for t in rng.uniform(start, end, 6) if traj.piece(t) == piece]
        assert times and all(traj.piece(t) == piece for t in times)
        values = {traj.references_into(t, np.empty((5, 3))).tobytes() for t in times}
        if rest:
            assert len(values) == 1
        waypoints = traj.vrp_waypoints
        if 1 <= piece <= traj.n_phases and np.any(waypoints[piece] != waypoints[piece - 1]):
            assert not rest  # the VRP moves through it
    if standing:
        K = traj._default_com_constants[0]
        assert at_rest[1] == bool(np.all(K == 0.0))
