"""Standing -> walking -> standing continuity, D1-D3 and B_wp (25)-(26)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dcm_drake import DcmTrajectory
from dcm_drake.method.interpolation import SUPPORTED_ORDERS
from dcm_drake.method.transitions import solve_boundary_waypoints, waypoint_boundary_matrix

B = math.sqrt(0.94 / 9.81)


@settings(max_examples=80, deadline=None)
@given(
    n_uc=st.integers(0, 10),
    order=st.sampled_from(SUPPORTED_ORDERS),
    data=st.data(),
)
def test_d1_d3_hold_for_random_plans(n_uc, order, data):
    coords = st.floats(-1.0, 1.0, allow_nan=False)
    point = st.tuples(coords, coords, coords)
    v_ini, v_end = np.array(data.draw(point)), np.array(data.draw(point))
    free = np.array(data.draw(st.lists(point, min_size=n_uc, max_size=n_uc))).reshape(-1, 3)
    durations = np.array(data.draw(st.lists(st.floats(0.05, 1.5), min_size=n_uc + 2, max_size=n_uc + 2)))
    v_wp = solve_boundary_waypoints(v_ini, free, v_end, durations, B, order)
    traj = DcmTrajectory(v_wp, durations, B, order)
    np.testing.assert_allclose(v_wp[0], v_ini, atol=1e-12)  # D1
    np.testing.assert_allclose(traj.dcm(0.0), v_ini, atol=1e-8)  # D2: starts on the standing VRP ...
    np.testing.assert_allclose(traj.dcm_dot(0.0), 0.0, atol=1e-7)  # ... at rest
    np.testing.assert_allclose(v_wp[-1], v_end, atol=1e-12)  # D3
    np.testing.assert_allclose(traj.dcm(traj.duration), v_end, atol=1e-9)  # ends at rest there
    np.testing.assert_allclose(v_wp[2:-1], free, atol=1e-12)
    # (25): B_wp v_wp = b_wp, with the stacked 3n form
    B_wp = waypoint_boundary_matrix(durations, B, order)
    b_wp = np.concatenate([v_ini, v_ini, free.ravel(), v_end])
    np.testing.assert_allclose(B_wp @ v_wp.ravel(), b_wp, atol=1e-9)
    assert np.linalg.cond(B_wp) < 1e12


def test_boundary_matrix_rows():
    durations = [0.5, 0.5, 0.8, 1.0]
    B_wp = waypoint_boundary_matrix(durations, B, 5)
    traj = DcmTrajectory(np.zeros((5, 3)), durations, B, 5)
    np.testing.assert_array_equal(B_wp[:3], np.eye(15)[:3])
    np.testing.assert_allclose(B_wp[3:6], traj.A_xi0[:3])  # row3(A_xi0, 1)
    np.testing.assert_array_equal(B_wp[6:], np.eye(15)[6:])


def test_too_few_waypoints_raise():
    with pytest.raises(ValueError, match="at least 3 waypoints"):
        waypoint_boundary_matrix([1.0], B)
    with pytest.raises(ValueError, match="positive"):
        solve_boundary_waypoints(np.zeros(3), np.zeros((1, 3)), np.ones(3), [1.0, -1.0, 1.0], B)
