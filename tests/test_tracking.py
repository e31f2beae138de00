"""The DCM tracking law (24): the error decays at rate K_xi under the DCM dynamics (3)."""

import numpy as np
import pytest

from conftest import rk4
from dcm_drake import plan_walk
from dcm_drake.method.tracking import check_gain, dcm_tracking_law


def test_dcm_error_decays_at_the_gain_rate():
    plan = plan_walk(4, step_length=0.25)
    traj, b = plan.trajectory, plan.b
    k = np.array([2.0, 3.0, 4.0])
    xi0 = traj.dcm(0.5) + np.array([0.03, -0.02, 0.01])

    def closed_loop(t, xi):  # the DCM dynamics (3) driven by the commanded VRP
        v = dcm_tracking_law(traj.vrp(t), traj.dcm(t), xi, k, b)
        return (xi - v) / b

    times, xs = rk4(closed_loop, xi0, 0.5, 3.5, 3000)
    error = xs - traj.dcm(times)
    expected = (xi0 - traj.dcm(0.5)) * np.exp(-k * (times - 0.5)[:, None])
    np.testing.assert_allclose(error, expected, atol=1e-6)


def test_bad_gains_raise():
    for bad in (0.0, -1.0, [1.0, np.nan, 1.0], [1.0, 2.0]):
        with pytest.raises(ValueError, match="k_xi"):
            check_gain(bad)
