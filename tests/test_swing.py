"""Swing-foot references: end conditions, apex, and derivatives against finite differences."""

import numpy as np
import pytest

from dcm_drake.method.swing import SwingParams, evaluate_quintic, quintic_to_rest, swing_reference

START, TARGET = (0.0, -0.1, 0.0, 0.0), (0.5, -0.12, 0.1, 0.3)


@pytest.mark.parametrize("params", [SwingParams(0.06, 0.0), SwingParams(0.05, 0.4), SwingParams(0.06, 0.0, 0.1)])
def test_ends_at_rest_and_derivatives_match_finite_differences(params):
    T = 1.2
    p0, v0, a0, yaw0 = swing_reference(START, TARGET, T, 0.0, params)
    p1, v1, a1, yaw1 = swing_reference(START, TARGET, T, T, params)
    np.testing.assert_allclose(p0, START[:3], atol=1e-12)
    np.testing.assert_allclose(p1, TARGET[:3], atol=1e-12)
    for v in (v0, v1, a0, a1):
        np.testing.assert_allclose(v, 0.0, atol=1e-9)
    assert yaw0 == pytest.approx(0.0) and yaw1 == pytest.approx(0.3)
    h = 1e-6
    for t in np.linspace(0.01, T - 0.01, 37):
        p, v, a, _ = swing_reference(START, TARGET, T, t, params)
        pp, vp, _, _ = swing_reference(START, TARGET, T, t + h, params)
        pm, vm, _, _ = swing_reference(START, TARGET, T, t - h, params)
        np.testing.assert_allclose(v, (pp - pm) / (2 * h), atol=1e-5)
        np.testing.assert_allclose(a, (vp - vm) / (2 * h), atol=1e-4)


def test_apex_and_plateau():
    arc = SwingParams(apex_height_m=0.06)
    mid = swing_reference(START, TARGET, 1.0, 0.5, arc)[0]
    assert mid[2] == pytest.approx(0.05 + 0.06)  # halfway up the step plus the apex
    # lifting: above the higher sole before moving horizontally (clears a stair edge)
    lift = SwingParams(apex_height_m=0.04, lift_s=0.3)
    p, _, _, _ = swing_reference(START, TARGET, 1.2, 0.3, lift)
    np.testing.assert_allclose(p, [START[0], START[1], 0.1 + 0.04], atol=1e-12)
    hold = SwingParams(apex_height_m=0.05, lift_s=1.0)
    start = (0.0, -0.1, 0.0, 0.0)
    heights = [swing_reference(start, start, 7.0, t, hold)[0][2] for t in np.linspace(1.0, 6.0, 11)]
    np.testing.assert_allclose(heights, 0.05, atol=1e-12)


def test_land_s_ends_the_horizontal_travel_before_touchdown():
    params, T = SwingParams(apex_height_m=0.06, land_s=0.1), 0.8
    for t in np.linspace(T - 0.1, T, 6):
        p, v, _, _ = swing_reference(START, TARGET, T, t, params)
        np.testing.assert_allclose(p[:2], TARGET[:2], atol=1e-12)  # over the target, at rest ...
        np.testing.assert_allclose(v[:2], 0.0, atol=1e-12)
    p, v, _, _ = swing_reference(START, TARGET, T, T - 0.05, params)
    assert p[2] > TARGET[2] and v[2] < 0.0  # ... while it is still coming down
    assert swing_reference(START, TARGET, T, T - 0.15, params)[1][0] > 0.0  # moving before


def test_bad_arguments():
    with pytest.raises(ValueError, match="apex_height_m"):
        SwingParams(apex_height_m=-0.1)
    with pytest.raises(ValueError, match="positive"):
        swing_reference(START, TARGET, 0.0, 0.0, SwingParams())
    with pytest.raises(ValueError, match="lift_s"):
        swing_reference(START, TARGET, 1.0, 0.0, SwingParams(lift_s=0.6))
    with pytest.raises(ValueError, match="land_s"):
        swing_reference(START, TARGET, 1.0, 0.0, SwingParams(lift_s=0.3, land_s=0.4))
    with pytest.raises(ValueError, match="land_s"):
        SwingParams(land_s=float("nan"))


def test_retarget_mid_swing_is_continuous_to_the_second_derivative():
    params, T, t_switch = SwingParams(0.06), 0.8, 0.35
    p, v, a, _ = swing_reference(START, TARGET, T, t_switch, params)
    new_target = np.array([0.55, -0.2])  # the step adjuster moved the footstep
    coeffs = quintic_to_rest(p[:2], v[:2], a[:2], new_target, T - t_switch)
    p1, v1, a1 = evaluate_quintic(coeffs, 0.0)
    np.testing.assert_allclose([p1, v1, a1], [p[:2], v[:2], a[:2]], atol=1e-12)
    pe, ve, ae = evaluate_quintic(coeffs, T - t_switch)
    np.testing.assert_allclose(pe, new_target, atol=1e-12)
    np.testing.assert_allclose([ve, ae], 0.0, atol=1e-9)
    h = 1e-6
    for t in np.linspace(0.01, T - t_switch - 0.01, 9):
        (pp, vp, _), (pm, vm, _), (_, v_, a_) = (evaluate_quintic(coeffs, t + h), evaluate_quintic(coeffs, t - h), evaluate_quintic(coeffs, t))
        np.testing.assert_allclose(v_, (pp - pm) / (2 * h), atol=1e-5)
        np.testing.assert_allclose(a_, (vp - vm) / (2 * h), atol=1e-4)


def test_quintic_to_rest_at_equals_the_coefficients_evaluated():
    """The planner's per-tick float path gives what the coefficient form gives (to rounding)."""
    from dcm_drake.method.swing import quintic_to_rest_at

    rng = np.random.default_rng(3)
    for _ in range(20):
        p0, v0, a0, p1 = rng.normal(size=(4, 2))
        T = rng.uniform(0.05, 1.0)
        for t in (0.0, 0.3 * T, T):
            expected = evaluate_quintic(quintic_to_rest(p0, v0, a0, p1, T), t)
            for got, want in zip(quintic_to_rest_at(p0, v0, a0, p1, T, t), expected):
                np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-8)  # (cancellation at t = T)
    with pytest.raises(ValueError, match="positive"):
        quintic_to_rest_at([0.0], [0.0], [0.0], [1.0], 0.0, 0.0)
