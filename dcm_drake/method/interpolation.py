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

import functools
import math
from typing import NamedTuple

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


# The polynomials PhasePolynomials stacks, in this order.
POLYNOMIALS = ("f", "f_dot", "f_ddot", "sigma", "sigma_dot", "rho", "rho_dot")


class PhasePolynomials(NamedTuple):
    """Table I polynomials of every phase, as coefficient rows (n_phi, order + 1) in local time.

    ``f``: the interpolation function of (5); ``sigma = sum_j b^j f^(j)``, (8): the particular DCM
    solution; ``rho = sum_(j even) b^j f^(j)``: the particular CoM solution of
    ``xdot = -(x - xi)/b`` for the polynomial part of the DCM (beyond the paper; since
    ``rho = sum_i (-b)^i sigma^(i)`` and the alternating signs cancel the odd terms); and the
    time derivatives ``f_dot, f_ddot, sigma_dot, rho_dot``. ``polynomials`` stacks them in the
    order of ``POLYNOMIALS``: shape (7, n_phi, order + 1).
    ``alpha0, beta0, gamma0``: the weights of (10) at ``t = 0``, i.e. of (15); ``sigma_end = sigma(T)``.
    """

    polynomials: np.ndarray
    sigma_end: np.ndarray
    alpha0: np.ndarray
    beta0: np.ndarray
    gamma0: np.ndarray
    b: float
    order: int

    def __getattr__(self, name):
        if name in POLYNOMIALS:
            return self.polynomials[POLYNOMIALS.index(name)]
        raise AttributeError(name)


def derivative(coeffs: np.ndarray) -> np.ndarray:
    """Coefficients of the time derivative of polynomials (along the last axis, same convention)."""
    coeffs = np.asarray(coeffs, dtype=float)
    if coeffs.shape[-1] == 1:
        return np.zeros_like(coeffs)
    return coeffs[..., 1:] * np.arange(1, coeffs.shape[-1])


@functools.lru_cache(maxsize=None)
def _order_constants(order: int):
    """The per-order constants of :func:`phase_polynomials` (Table I fixes them; computed once).

    With ``x = b/T``, ``b^j f^(j)(t) = sum_m F^(j)_m x^(m+j) b^-m t^m``, where ``F^(j)_m`` is the
    ``s^m`` coefficient of the j-th s-derivative of Table I's ``F(s)``. Each polynomial of
    POLYNOMIALS is ``b^-k sum_j w_j b^j f^(j)`` for fixed weights ``w_j`` and ``k`` (see below), so its
    coefficient of ``t^m`` is ``b^-(m+k) sum_n G[m, n] x^n``: linear in the powers of ``x``; so is
    ``sigma(T) = sum_j F^(j)(1) x^j``. Returns the matrix ``M`` (n, 7 m + 1) that maps the powers
    ``x^n`` to all coefficients ``G x`` (columns in the order of POLYNOMIALS, then m) and, last,
    to ``sigma(T)``; the exponents ``-(m+k)`` (7, 1, m) and the powers ``0 .. order``.
    """
    rows, d = [], _TABLE_I_IN_S[order]
    for _ in range(order + 1):
        rows.append(np.pad(d, (0, order + 1 - d.size)))
        d = derivative(d)
    rows = np.array(rows)  # rows[j, m] = F^(j)_m
    j = np.arange(order + 1)
    # f = f^(0); f_dot = f^(1); f_ddot = f^(2); sigma (8) = sum_j b^j f^(j); sigma_dot = (sigma - f)/b;
    # rho = sum_(j even) b^j f^(j); rho_dot = (sigma - rho)/b: the weights w_j and the k of b^-k.
    weights = np.array([j == 0, j == 1, j == 2, j >= 0, j >= 1, j % 2 == 0, j % 2 == 1], dtype=float)
    k = np.array([0, 1, 2, 0, 1, 0, 1])
    G = np.zeros((len(POLYNOMIALS), order + 1, order + 1))  # G[p, m, n]
    for jj in range(order + 1):
        for m in range(order + 1 - jj):
            G[:, m, m + jj] = weights[:, jj] * rows[jj, m]
    M = np.column_stack([G.reshape(-1, order + 1).T, rows.sum(axis=1)])  # F^(j)(1) = sum_m F^(j)_m
    exponents = -(j[None, :] + k[:, None])[:, None, :].astype(float)  # float powers: faster in numpy
    return M, exponents, j.astype(float)


def phase_polynomials(order: int, durations, b: float) -> PhasePolynomials:
    """Table I polynomials and the weights of (15) for phases of the given ``durations``.

    Vectorised over phases: with ``x = b/T`` every coefficient is a fixed polynomial in ``x``
    (see ``_order_constants``), so all phases take one small matrix product. A walking plan
    repeats a few durations only: pass those, and index the result per phase.
    """
    order, b = check_order(order), check_time_constant(b)
    T = np.asarray(durations, dtype=float)
    M, exponents, powers = _order_constants(order)
    products = np.power.outer(b / T, powers) @ M  # (n_phi, 7 (order + 1) + 1)
    # (n_phi, 7 m) -> (7, n_phi, m), then the factors b^-(m+k)
    polynomials = products[:, :-1].reshape(T.size, len(POLYNOMIALS), order + 1).transpose(1, 0, 2) * b**exponents
    sigma_start, sigma_end = polynomials[3, :, 0], products[:, -1]  # sigma at t = 0 and t = T
    gamma0 = np.exp(T * (-1.0 / b))
    beta0 = sigma_start - gamma0 * sigma_end
    return PhasePolynomials(
        polynomials=polynomials,
        sigma_end=sigma_end,
        alpha0=1.0 - gamma0 - beta0,  # = 1 - sigma_start - gamma0 (1 - sigma_end): the weights sum to 1
        beta0=beta0,
        gamma0=gamma0,
        b=b,
        order=order,
    )


def interpolation_coefficients(order: int, duration: float) -> np.ndarray:
    """Coefficients of ``f(t)`` (Table I) in local time ``t`` for a phase of ``duration``."""
    return phase_polynomials(order, [duration], 1.0).f[0]


def sigma_coefficients(order: int, duration: float, b: float) -> np.ndarray:
    """Coefficients of ``sigma(t) = sum_j b^j f^(j)(t)`` (eq. (8), below (7))."""
    return phase_polynomials(order, [duration], b).sigma[0]


def polyval(coeffs, t):
    """Evaluates a polynomial in increasing powers at ``t`` (a float or an array), by Horner."""
    result = 0.0 * t
    for c in reversed(coeffs):  # (no reversed copy: it runs several times a tick)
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
