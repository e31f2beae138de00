"""The momentum-based disturbance observer (42)-(46) and its use in the DCM controller (47)-(49).

Pure numpy (and one numba kernel, :func:`observer_tick`). The observer compares the measured
linear momentum ``m xdot`` with an estimate ``p_hat`` that integrates the known force and the
current perturbation estimate:

    F_hat,k   = k_F (m xdot_k - p_hat,k)                                           (45)
    p_hat,k+1 = p_hat,k + (F_known,k + F_hat,k) dt ,    p_hat,0 = m xdot_0           (46)

``F_known,k`` is the known total force on the CoM over ``[t_k, t_k + dt)`` without the perturbation
(commanded contact forces plus gravity ``m g_vec``); no force sensing is needed.

Convergence and stability. Let the true momentum obey ``p_k+1 = p_k + (F_known,k + F) dt`` (a
zero-order-hold known force and a constant perturbation ``F``). The momentum mismatch
``d_k = p_k - p_hat,k`` then obeys ``d_k+1 = d_k + (F - F_hat,k) dt``, so with ``F_hat,k = k_F d_k``
the estimation error ``e_k = F - F_hat,k`` obeys

    e_k+1 = (1 - k_F dt) e_k ,   i.e.   F_hat,k = F (1 - (1 - k_F dt)^k) ~ F (1 - exp(-k_F t_k))   (44)

(``p_hat,0 = m xdot_0`` makes ``F_hat,0 = 0``: no initial transient). The recursion is stable for
``0 < k_F dt < 2``, but for ``1 < k_F dt < 2`` the error flips sign every tick (the estimate
overshoots the perturbation and can point against it), so only the monotone, non-overshooting
range ``0 < k_F dt <= 1`` is accepted (``k_F dt = 1`` is dead-beat: ``F_hat,1 = F``).

For a ramp ``F = r t`` the estimate lags by ``r (1/k_F - dt/2)`` in steady state (``r / k_F`` in
continuous time).

Use in the controller. Every reference is shifted by ``-(b^2/m) F_hat`` (47)-(49) and the commanded
contact-force sum compensates ``F_hat``:

    F_contact = (m / b^2)(x - v) - m g_vec - F_hat

With ``m xdd = F_contact + m g_vec + F`` and the tracking law (24) on the shifted references, the
DCM error ``xi_err = xi - xi_ref,shift`` obeys

    d/dt xi_err = -K_xi xi_err + (b/m)(F - F_hat) + (b^2/m) d/dt F_hat

(the last term only while the estimate moves; for a constant ``F_hat`` it is the linear error
dynamics ``-K_xi xi_err + (b/m)(F - F_hat)``). At rest with ``F_hat = F`` the CoM sits at the shifted
reference ``x = v_ref - (b^2/m) F``, i.e. displaced *opposite* to the force (it leans against it),
while the contact-force line ``F_contact = (m / b^2)(x - eCMP)`` still passes through the planned
eCMP ``v_ref - dz_vrp e_z``: the CoP stays where it was planned. Without the observer
(``F_hat = 0``) the DCM settles at the constant error ``(b / (m K_xi)) F``, along the force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numba.types import float64, void

from dcm_drake._numba import VEC, VEC_IN
from dcm_drake.method.walking_plan import GRAVITY

MAX_GAIN_PERIOD = 1.0
"""Largest accepted ``k_F dt`` (dimensionless): the error factor ``1 - k_F dt`` stays in ``[0, 1)``."""


def _positive(name: str, value: float) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite positive number, got {value!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and positive, got {value!r}")
    return value


def check_observer_parameters(mass: float, gain: float, dt: float) -> tuple[float, float, float]:
    """``(mass [kg], gain k_F [1/s], dt [s])`` as floats; raises ValueError naming a bad one.

    All must be finite and positive, and ``gain * dt <= MAX_GAIN_PERIOD`` (= 1, see module docs).
    """
    mass, gain, dt = _positive("mass", mass), _positive("gain", gain), _positive("dt (period)", dt)
    if gain * dt > MAX_GAIN_PERIOD:
        raise ValueError(
            f"gain * dt (period) = {gain * dt:g} exceeds {MAX_GAIN_PERIOD:g}: the observer error "
            f"factor 1 - gain*dt = {1.0 - gain * dt:g} would oscillate (diverge beyond 2); "
            f"lower the gain or the period")
    return mass, gain, dt


def error_factor(gain: float, dt: float) -> float:
    """Per-tick factor of the estimation error, ``e_k+1 = (1 - k_F dt) e_k`` (constant perturbation)."""
    return 1.0 - gain * dt


def _vec3(name: str, value) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got shape {v.shape}")
    return v


def initial_momentum(mass: float, com_velocity) -> np.ndarray:
    """``p_hat,0 = m xdot_0`` [kg m/s] (46): the estimate starts at the measured momentum."""
    return _positive("mass", mass) * _vec3("com_velocity", com_velocity)


def estimate_perturbation(p_hat, com_velocity, mass: float, gain: float) -> np.ndarray:
    """``F_hat = k_F (m xdot - p_hat)`` [N] (45)."""
    return gain * (mass * np.asarray(com_velocity, dtype=float) - np.asarray(p_hat, dtype=float))


def propagate_momentum(p_hat, known_force, f_hat, dt: float) -> np.ndarray:
    """``p_hat + (F_known + F_hat) dt`` [kg m/s] (46): the estimate one tick later."""
    return np.asarray(p_hat, dtype=float) + (np.asarray(known_force, dtype=float)
                                             + np.asarray(f_hat, dtype=float)) * dt


@numba.njit(void(VEC_IN, VEC_IN, VEC_IN, VEC_IN, float64, float64, VEC_IN, VEC, VEC), cache=True)
def observer_tick(held, known_force, f_hat_last, com_velocity, t, mass, gain, f_hat, held_next):
    """One tick of (46) then (45) as one compiled call (a 1 kHz loop's: a few numpy calls on
    3-vectors cost several times more): ``held = [p_hat (3), 1, t_last]`` and ``F_hat`` of the last
    tick, the known force over the elapsed interval and the velocity now give ``F_hat`` (into
    ``f_hat``) and ``[p_hat, 1, t]`` (into ``held_next``). ``gain`` per axis. The arithmetic is
    :func:`propagate_momentum`'s and :func:`estimate_perturbation`'s, operation for operation."""
    dt = t - held[4]
    for k in range(3):
        p_hat = held[k] + (known_force[k] + f_hat_last[k]) * dt
        f_hat[k] = gain[k] * (mass * com_velocity[k] - p_hat)
        held_next[k] = p_hat
    held_next[3], held_next[4] = 1.0, t


@dataclass(frozen=True)
class MomentumObserver:
    """The observer (45)-(46) with its state ``p_hat`` passed in and out (no hidden state).

    Args:
        mass: total mass m [kg].
        gain: observer gain k_F [1/s] (the estimate's first-order rate).
        dt: tick period [s]; ``gain * dt <= 1``.

    Usage::

        p_hat = obs.initial_state(v0)
        for each tick k:  f_hat, p_hat = obs.step(p_hat, v_k, known_force_k)
    """

    mass: float
    gain: float
    dt: float

    def __post_init__(self):
        mass, gain, dt = check_observer_parameters(self.mass, self.gain, self.dt)
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "gain", gain)
        object.__setattr__(self, "dt", dt)

    def initial_state(self, com_velocity) -> np.ndarray:
        """``p_hat,0 = m xdot_0`` (46)."""
        return initial_momentum(self.mass, com_velocity)

    def estimate(self, p_hat, com_velocity) -> np.ndarray:
        """``F_hat,k`` (45) for the momentum estimate and the velocity measured at tick k."""
        return estimate_perturbation(p_hat, com_velocity, self.mass, self.gain)

    def step(self, p_hat, com_velocity, known_force) -> tuple[np.ndarray, np.ndarray]:
        """``(F_hat,k, p_hat,k+1)`` from ``p_hat,k``, ``xdot_k`` and the known force over the tick."""
        f_hat = self.estimate(p_hat, com_velocity)
        return f_hat, propagate_momentum(p_hat, known_force, f_hat, self.dt)


def reference_shift_factor(mass: float, b: float) -> float:
    """``-b^2 / m`` [m/N] of (47)-(49): the references' offset per newton of estimated force."""
    return -(_positive("b", b) ** 2 / _positive("mass", mass))


def reference_shift(f_hat, mass: float, b: float) -> np.ndarray:
    """``-(b^2 / m) F_hat`` [m] (47)-(49): the offset of every reference for the estimated force."""
    return reference_shift_factor(mass, b) * np.asarray(f_hat, dtype=float)


def shift_reference(reference, f_hat, mass: float, b: float) -> np.ndarray:
    """``reference - (b^2/m) F_hat`` [m]: the shifted VRP (47), DCM (48) or adjusted DCM (49).

    ``reference`` has shape ``(3,)`` or ``(..., 3)`` (a shifted series for one ``F_hat``).
    """
    return np.asarray(reference, dtype=float) + reference_shift(f_hat, mass, b)


def shift_references(vrp_ref, dcm_ref, f_hat, mass: float, b: float, dcm_adj=None):
    """``(vrp_ref, dcm_ref[, dcm_adj])`` all shifted by ``-(b^2/m) F_hat`` (47)-(49)."""
    shift = reference_shift(f_hat, mass, b)
    out = (np.asarray(vrp_ref, dtype=float) + shift, np.asarray(dcm_ref, dtype=float) + shift)
    return out if dcm_adj is None else (*out, np.asarray(dcm_adj, dtype=float) + shift)


def compensated_contact_force(com, vrp_cmd, f_hat, mass: float, b: float,
                              gravity: float = GRAVITY) -> np.ndarray:
    """Commanded contact-force sum ``(m/b^2)(x - v) - m g_vec - F_hat`` [N], ``g_vec = (0, 0, -g)``.

    The whole-body controller asks its QP for this sum, given ``F_hat`` on its ``perturbation_force``
    input (which its dynamics model also takes, as a force on the pelvis).
    """
    mass, b = _positive("mass", mass), _positive("b", b)
    g_vec = np.array([0.0, 0.0, -_positive("gravity", gravity)])
    return (mass / b ** 2 * (np.asarray(com, dtype=float) - np.asarray(vrp_cmd, dtype=float))
            - mass * g_vec - np.asarray(f_hat, dtype=float))
