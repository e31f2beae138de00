"""One transition phase: polynomial VRP interpolation and the DCM that matches it.

Paper section II-B, eqs. (5)-(10) and Table I. Pure numpy, no Drake.

A phase of duration ``T`` interpolates the VRP from ``v0`` to ``vT`` (5)::

    v(t) = (1 - f(t)) v0 + f(t) vT,        t in [0, T]

with ``f`` one of Table I's polynomials (orders 0, 1, 3, 5). The DCM obeying
``xi_dot = (xi - v) / b`` (3) with end value ``xiT`` is (10)::

    xi(t) = alpha(t) v0 + beta(t) vT + gamma(t) xiT

Every function here works in the phase's *local* time ``t``. Polynomials are held as
coefficient arrays in increasing powers of ``t`` (``c[0] + c[1] t + ...``).
"""

from __future__ import annotations

import math

import numpy as np

SUPPORTED_ORDERS = (0, 1, 3, 5)

# Table I, as coefficients of f in the normalised time s = t / T (increasing powers).
_TABLE_I_IN_S = {
    0: np.zeros(1),  # f = 0: the VRP stays at v0 for the whole phase
    1: np.array([0.0, 1.0]),  # f = s
    3: np.array([0.0, 0.0, 3.0, -2.0]),  # f = s^2 (3 - 2 s)
    5: np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0]),  # f = s^3 (10 - 15 s + 6 s^2)
}


def check_order(order) -> int:
    """Returns ``order`` as an int, or raises ValueError if Table I has no such order."""
    if isinstance(order, bool) or order not in SUPPORTED_ORDERS:
        raise ValueError(f"order must be one of {SUPPORTED_ORDERS} (Table I), got {order!r}")
    return int(order)


def check_time_constant(b) -> float:
    """Returns ``b`` as a float, or raises ValueError unless it is finite and positive."""
    b = float(b)
    if not (math.isfinite(b) and b > 0.0):
        raise ValueError(f"the DCM time constant b must be finite and positive, got {b}")
    return b


def interpolation_coefficients(order: int, duration: float) -> np.ndarray:
    """Coefficients of ``f(t)`` (Table I) in local time ``t`` for a phase of ``duration``."""
    coeffs_in_s = _TABLE_I_IN_S[check_order(order)]
    return coeffs_in_s / duration ** np.arange(coeffs_in_s.size)


def derivative(coeffs: np.ndarray) -> np.ndarray:
    """Coefficients of the time derivative of a polynomial (same convention)."""
    if coeffs.size == 1:
        return np.zeros(1)
    return coeffs[1:] * np.arange(1, coeffs.size)


def weighted_derivative_sum(coeffs: np.ndarray, weight: float) -> np.ndarray:
    """Coefficients of ``sum_j weight^j p^(j)(t)`` for the polynomial ``p`` given by ``coeffs``.

    With ``weight = b`` this is ``sigma`` of eq. (8), the particular DCM solution of (6) for a
    polynomial VRP; with ``weight = -b`` it is the particular CoM solution of ``xdot = -(x - xi)/b``.
    """
    total = np.zeros(coeffs.size)
    term, scale = coeffs.copy(), 1.0
    while np.any(term):
        total[: term.size] += scale * term
        term, scale = derivative(term), scale * weight
    return total


def sigma_coefficients(order: int, duration: float, b: float) -> np.ndarray:
    """Coefficients of ``sigma(t) = sum_j b^j f^(j)(t)`` (eq. (8), below (7))."""
    return weighted_derivative_sum(interpolation_coefficients(order, duration), b)


def polyval(coeffs, t):
    """Evaluates a polynomial in increasing powers at ``t`` (a float or an array), by Horner."""
    result = 0.0 * t
    for c in coeffs[::-1]:
        result = result * t + c
    return result


def phase_weights(t, duration: float, b: float, order: int):
    """``(alpha(t), beta(t), gamma(t))`` of eq. (10) for one phase, at local time ``t``.

    They satisfy ``alpha + beta + gamma = 1`` and ``gamma(T) = 1, alpha(T) = beta(T) = 0``.
    """
    sig = sigma_coefficients(order, duration, b)
    sigma_t, sigma_T = polyval(sig, t), polyval(sig, duration)
    gamma = np.exp((t - duration) / b)
    alpha = 1.0 - sigma_t - gamma * (1.0 - sigma_T)
    beta = sigma_t - gamma * sigma_T
    return alpha, beta, gamma


def phase_weights_from_start(t, duration: float, b: float, order: int):
    """The start-value form (9): ``xi(t) = alpha v0 + beta vT + gamma xi0``, returns the weights."""
    sig = sigma_coefficients(order, duration, b)
    sigma_t, sigma_0 = polyval(sig, t), sig[0]
    gamma = np.exp(t / b)
    alpha = 1.0 - sigma_t - gamma * (1.0 - sigma_0)
    beta = sigma_t - gamma * sigma_0
    return alpha, beta, gamma
