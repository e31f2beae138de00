"""Table I interpolation and the single-phase DCM solution (5)-(10)."""

import numpy as np
import pytest

from conftest import rk4
from dcm_drake.method.interpolation import (
    SUPPORTED_ORDERS,
    check_order,
    derivative,
    interpolation_coefficients,
    phase_weights,
    phase_weights_from_start,
    polyval,
    sigma_coefficients,
)

B = 0.31


@pytest.mark.parametrize("order", [1, 3, 5])
def test_table_i_boundary_conditions(order):
    T = 0.7
    f = interpolation_coefficients(order, T)
    assert polyval(f, 0.0) == pytest.approx(0.0, abs=1e-14)
    assert polyval(f, T) == pytest.approx(1.0, abs=1e-12)
    vanishing = {1: 0, 3: 1, 5: 2}[order]  # how many derivatives vanish at both ends
    d = f
    for _ in range(vanishing):
        d = derivative(d)
        assert polyval(d, 0.0) == pytest.approx(0.0, abs=1e-12)
        assert polyval(d, T) == pytest.approx(0.0, abs=1e-10)
    # ... and the next one does not (the order is not higher than claimed)
    d = derivative(d)
    assert abs(polyval(d, 0.0)) + abs(polyval(d, T)) > 1e-3


def test_order_zero_is_constant():
    assert np.all(interpolation_coefficients(0, 0.5) == 0.0)


def test_sigma_is_the_weighted_derivative_sum():
    T = 0.9
    t = 0.37
    f = interpolation_coefficients(5, T)
    expected, d = 0.0, f
    for j in range(6):
        expected += B**j * polyval(d, t)
        d = derivative(d)
    assert polyval(sigma_coefficients(5, T, B), t) == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_single_phase_dcm_solves_the_ode(order):
    """(10) against RK4 integration of (3) backwards from the end value (stable direction)."""
    T = 0.8
    v0, vT, xiT = np.array([0.0, 0.1, 0.9]), np.array([0.3, -0.1, 1.0]), np.array([0.35, -0.05, 1.02])
    f = interpolation_coefficients(order, T)

    def vrp(t):
        s = polyval(f, t)
        return (1 - s) * v0 + s * vT

    def xi_closed(t):
        a, b_, g = phase_weights(t, T, B, order)
        return a * v0 + b_ * vT + g * xiT

    times, xs = rk4(lambda t, xi: (xi - vrp(t)) / B, xiT, T, 0.0, 2000)
    closed = np.array([xi_closed(t) for t in times])
    np.testing.assert_allclose(closed, xs, atol=1e-10)


@pytest.mark.parametrize("order", SUPPORTED_ORDERS)
def test_start_and_end_value_forms_agree(order):
    T = 0.6
    v0, vT, xiT = np.array([0.0, 0.0, 0.9]), np.array([0.2, 0.1, 0.9]), np.array([0.25, 0.12, 0.9])
    a0, b0, g0 = phase_weights(0.0, T, B, order)
    xi0 = a0 * v0 + b0 * vT + g0 * xiT
    for t in np.linspace(0, T, 7):
        a, b_, g = phase_weights(t, T, B, order)
        a9, b9, g9 = phase_weights_from_start(t, T, B, order)
        np.testing.assert_allclose(a * v0 + b_ * vT + g * xiT, a9 * v0 + b9 * vT + g9 * xi0, atol=1e-12)
    assert sum(phase_weights(0.3, T, B, order)) == pytest.approx(1.0)
    np.testing.assert_allclose(phase_weights(T, T, B, order), (0.0, 0.0, 1.0), atol=1e-12)


@pytest.mark.parametrize("bad", [2, 4, 6, -1, 1.5, True, None, "5"])
def test_unsupported_order_raises(bad):
    with pytest.raises(ValueError, match="order"):
        check_order(bad)
