"""The planning layer's fast path (polynomials per distinct phase duration, D2 solved inside the
backward iteration) against the general constructors it bypasses."""

import numpy as np
import pytest

from dcm_drake import DcmTrajectory, GaitTiming, plan_walk
from dcm_drake.method.interpolation import SUPPORTED_ORDERS
from dcm_drake.method.transitions import solve_boundary_waypoints

WALKS = [
    dict(n_steps=10, step_length=0.25),
    dict(n_steps=6, turn_per_step=0.3, ss_vrp_travel=0.05),
    dict(n_steps=4, step_height=0.1),
    dict(n_steps=1),
    dict(n_steps=7, lateral_step=0.05, step_width=0.3, timing=GaitTiming(0.7, 0.3, 0.8, 1.2)),
]


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
@pytest.mark.parametrize("walk", WALKS)
def test_plan_matches_the_general_constructors(walk, order):
    plan = plan_walk(**walk, order=order)
    fast = plan.trajectory
    v_wp, durations = fast.vrp_waypoints, fast.durations
    free = v_wp[2:-1]
    np.testing.assert_allclose(
        solve_boundary_waypoints(v_wp[0], free, v_wp[-1], durations, plan.b, order), v_wp, atol=1e-12
    )
    general = DcmTrajectory(v_wp, durations, plan.b, order)
    np.testing.assert_allclose(fast.dcm_phase_start, general.dcm_phase_start, atol=1e-12)
    np.testing.assert_allclose(fast.dcm_phase_end, general.dcm_phase_end, atol=1e-12)
    times = np.linspace(-0.3, fast.duration + 0.3, 211)
    for name in ("vrp", "vrp_dot", "vrp_ddot", "dcm", "dcm_dot", "com", "com_dot"):
        np.testing.assert_allclose(getattr(fast, name)(times), getattr(general, name)(times), atol=1e-10, err_msg=name)
    np.testing.assert_allclose(fast.A_xi0, general.A_xi0, atol=1e-12)
    for t in times[::20]:
        np.testing.assert_allclose(fast.dcm_weights(t), general.dcm_weights(t), atol=1e-12)
