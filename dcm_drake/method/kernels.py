"""Compiled (numba) kernels of the walk planner's loops: the footsteps of a walk, the reach check,
the VRP waypoints, D2 (25)-(26) and the backward iteration (15)-(18), a trajectory's per-phase
constants of (10) and of its CoM. Pure numpy + numba, no Drake.

Why compiled: each is a loop over a dozen footsteps or two dozen phases of a few scalar operations.
On Python floats such a loop costs microseconds (most of ``plan_walk``'s 60 us were these loops and
the lists of floats they built and converted); compiled, it costs nanoseconds and writes straight
into the arrays the plan keeps.

Each kernel is, bit for bit, the Python float arithmetic it replaced: the same operations in the
same order (numba fuses no multiply-adds without ``fastmath``), ``cos`` and ``sin`` from the same
libm, and :func:`remainder` exact like ``math.remainder``. Three kernels of the step adjuster's tick
stand in for numpy products instead (:func:`adjusted_waypoint_offsets`, :func:`squared_distance`,
:func:`_row_times` in :func:`moved_references`): they fuse multiply-adds (``fastmath={"contract"}``,
nothing else), as the BLAS that numpy calls does. The compiled code is cached like
:mod:`dcm_drake.control.kernels`' (compiled by the first import, loaded by later ones).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.types import Tuple, boolean, float64, int64, void

from dcm_drake._array_table import TABLE, idx, mat, ten, vec
from dcm_drake._numba import BOOL_IN, IDX, MAT, MAT_IN, TEN_IN, VEC, VEC_IN


@numba.njit(boolean(MAT_IN), cache=True)
def _all_finite(values) -> bool:
    """Whether every entry of ``values`` is finite."""
    for row in range(values.shape[0]):
        for column in range(values.shape[1]):
            if not math.isfinite(values[row, column]):
                return False
    return True


@numba.njit(boolean(float64, float64, float64, float64, float64, float64, float64, float64, float64, boolean,
                    boolean, MAT), cache=True)
def walk_poses(x, y, z, yaw, half_width, step_length, lateral_step, step_height, turn_per_step, first_left,
               close_feet, poses) -> bool:
    """The ``(x, y, z, yaw)`` rows of a walk's feet (see :func:`~dcm_drake.method.walking_plan.plan_walk`)
    into ``poses`` (n_steps + 2, 4): the initial foot on the side of the first swing, the other
    initial foot, then the footsteps. Returns whether every number is finite.

    A walking frame starts at ``(x, y, z)``, ``yaw`` between the feet and, at each step, turns by
    ``turn_per_step`` and moves by ``Rz(yaw) [step_length, lateral_step, step_height]``; the swing
    foot lands at the frame's position + ``Rz(yaw) [0, +-half_width, 0]`` (+ on the left), but with
    ``close_feet`` the last one lands beside the other foot (the frame does not move)."""
    c, s = math.cos(yaw), math.sin(yaw)
    offset = half_width if first_left else -half_width  # (the first swing's side)
    poses[0, 0], poses[0, 1], poses[0, 2], poses[0, 3] = x - s * offset, y + c * offset, z, yaw
    poses[1, 0], poses[1, 1], poses[1, 2], poses[1, 3] = x + s * offset, y - c * offset, z, yaw
    n_steps = poses.shape[0] - 2
    for k in range(n_steps):
        if not (close_feet and k == n_steps - 1):
            yaw += turn_per_step
            c, s = math.cos(yaw), math.sin(yaw)
            x, y = x + (c * step_length - s * lateral_step), y + (s * step_length + c * lateral_step)
            z += step_height
        row = poses[k + 2]
        row[0], row[1], row[2], row[3] = x - s * offset, y + c * offset, z, yaw
        offset = -offset
    return _all_finite(poses)


@numba.njit(float64(float64, float64), cache=True)
def remainder(x, p):
    """``math.remainder(x, p)`` for a finite ``p > 0`` (numba has none): ``x - n p`` with ``n`` the
    integer nearest ``x / p``, exact (as glibc computes it: each step below is exact)."""
    x, negative = np.fmod(x, p + p), math.copysign(1.0, x) < 0.0  # |x| < 2 p (exact)
    x = abs(x)
    half = 0.5 * p
    if x > half:
        x -= p
        if x >= half:
            x -= p
    return -x if negative else x


@numba.njit(int64(MAT_IN, MAT_IN, BOOL_IN, float64, float64, float64, float64, float64, float64, int64), cache=True)
def first_unreachable(steps, stances, left, max_forward, max_backward, min_width, max_width, max_turn, max_rise,
                      start) -> int:
    """The first index ``>= start`` of a step (a row ``(x, y, z, yaw)`` of ``steps``) out of reach
    from its stance foot (the same row of ``stances``), -1 if none: the limits of
    :class:`~dcm_drake.method.walking_plan.FootstepLimits` in the stance sole's frame (``left``: the
    step is a left foot, so its width is towards +y)."""
    for index in range(start, steps.shape[0]):
        x, y, z, yaw = steps[index, 0], steps[index, 1], steps[index, 2], steps[index, 3]
        sx, sy, sz, syaw = stances[index, 0], stances[index, 1], stances[index, 2], stances[index, 3]
        c, s = math.cos(syaw), math.sin(syaw)
        forward, lateral = c * (x - sx) + s * (y - sy), -s * (x - sx) + c * (y - sy)
        width = lateral if left[index] else -lateral
        if not (
            -max_backward <= forward <= max_forward
            and min_width <= width <= max_width
            and abs(remainder(yaw - syaw, math.tau)) <= max_turn
            and abs(z - sz) <= max_rise
        ):
            return index
    return -1


@numba.njit(void(VEC_IN, VEC_IN, float64, VEC), cache=True)
def _standing_vrp(a, b, dz_vrp, vrp):
    """``dz_vrp`` above the middle of two feet (rows ``(x, y, z, yaw)``): where the VRP rests when standing."""
    vrp[0], vrp[1], vrp[2] = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]) + dz_vrp


@numba.njit(void(MAT_IN, float64, float64, MAT), cache=True)
def walk_vrp_waypoints(poses, dz_vrp, half_travel, waypoints):
    """A walk's 2 n + 3 VRP waypoints ``v_ini, w2, F_1, F_1', ..., F_n, F_n', v_end`` into
    ``waypoints`` (``w2`` 0, for D2), from the feet's ``poses`` (n + 2, 4), ordered as by
    :func:`walk_poses`: the two initial feet, then the n footsteps of alternating sides.

    ``v_ini`` / ``v_end``: ``dz_vrp`` above the middle of the initial feet / of the last two rows
    (the final feet). ``F_k``, ``F_k'``: ``dz_vrp`` above stance foot k (row k: the other initial
    foot, then each footstep but the last), ``half_travel`` behind and ahead along it."""
    n = poses.shape[0] - 2
    _standing_vrp(poses[0], poses[1], dz_vrp, waypoints[0])
    waypoints[1, 0], waypoints[1, 1], waypoints[1, 2] = 0.0, 0.0, 0.0
    _standing_vrp(poses[n], poses[n + 1], dz_vrp, waypoints[2 * n + 2])
    for k in range(1, n + 1):
        x, y, yaw = poses[k, 0], poses[k, 1], poses[k, 3]
        dx, dy, z = half_travel * math.cos(yaw), half_travel * math.sin(yaw), poses[k, 2] + dz_vrp
        first, second = waypoints[2 * k], waypoints[2 * k + 1]
        first[0], first[1], first[2] = x - dx, y - dy, z
        second[0], second[1], second[2] = x + dx, y + dy, z


@numba.njit(void(MAT_IN, MAT_IN, MAT), cache=True)
def backward_iteration(waypoints, weights, starts):
    """The phase start DCMs of phases through ``waypoints`` (n_wp, 3) into ``starts`` (n_wp - 1, 3),
    phase phi's weights of (15) ``(alpha0, beta0, gamma0)`` in row phi of ``weights``.

    Terminal constraint (17) ``xi_T,n_phi = v_n_wp``; backward iteration (18) ``xi_T,phi =
    xi_0,phi+1``; (15) ``xi_0,phi = alpha0 v_phi + beta0 v_phi+1 + gamma0 xi_T,phi``."""
    last = waypoints.shape[0] - 1
    x, y, z = waypoints[last, 0], waypoints[last, 1], waypoints[last, 2]
    for phi in range(last - 1, -1, -1):
        al, be, g = weights[phi, 0], weights[phi, 1], weights[phi, 2]
        x = (waypoints[phi, 0] * al + waypoints[phi + 1, 0] * be) + g * x
        y = (waypoints[phi, 1] * al + waypoints[phi + 1, 1] * be) + g * y
        z = (waypoints[phi, 2] * al + waypoints[phi + 1, 2] * be) + g * z
        starts[phi, 0], starts[phi, 1], starts[phi, 2] = x, y, z


@numba.njit(void(MAT_IN, MAT_IN, MAT_IN, float64[:, :, :]), cache=True)
def phase_coefficients(waypoints, starts, sigma_end, out):
    """Each phase's constants of the DCM (10) into ``out`` (3, n_phi, 3), from the ``waypoints``
    (n_phi + 1, 3), the phase start DCMs ``starts`` (n_phi, 3) and ``sigma_end`` (n_phi, 1): the
    waypoint steps ``dv = v_phi+1 - v_phi``, the end DCMs ``xi_T,phi = xi_0,phi+1`` (18) (the last
    waypoint for the last phase (17)) and the homogeneous parts ``c = xi_T - v_phi - sigma(T) dv``
    of ``xi(t) = v_phi + sigma(t) dv + e^((t-T)/b) c``."""
    n_phi = starts.shape[0]
    for phi in range(n_phi):
        ends = starts[phi + 1] if phi + 1 < n_phi else waypoints[n_phi]
        for i in range(3):
            v0, end = waypoints[phi, i], ends[i]
            dv = waypoints[phi + 1, i] - v0
            out[0, phi, i], out[1, phi, i], out[2, phi, i] = dv, end, (end - v0) - sigma_end[phi, 0] * dv


@numba.njit(float64(VEC_IN, float64), cache=True)
def polyval(coeffs, t) -> float:
    """:func:`~dcm_drake.method.interpolation.polyval` of one polynomial at one time, by Horner."""
    result = 0.0 * t
    for k in range(coeffs.shape[0] - 1, -1, -1):
        result = result * t + coeffs[k]
    return result


@numba.njit(Tuple((int64, float64, boolean))(float64, VEC_IN, VEC_IN), cache=True)
def locate(t, starts, durations):
    """``(phase, local time, held)`` at time ``t`` (not NaN), as
    :meth:`~dcm_drake.method.preview.DcmTrajectory.locate` finds them: phase phi starts at
    ``starts[phi]`` (``starts[-1]``: the end) and lasts ``durations[phi]``."""
    n = durations.shape[0]
    if t <= 0.0:
        return 0, 0.0, t < 0.0
    if t >= starts[n]:
        return n - 1, durations[n - 1], t > starts[n]
    low, high = 0, n  # the last phase starting at or before t
    while high - low > 1:
        middle = (low + high) // 2
        if starts[middle] <= t:
            low = middle
        else:
            high = middle
    return low, t - starts[low], False


@numba.njit(void(float64, VEC_IN, VEC_IN, IDX, TEN_IN, VEC_IN, MAT_IN, MAT_IN, MAT_IN, MAT_IN, VEC_IN, float64,
                 boolean, MAT), cache=True)
def references_at(t, starts, durations, kinds, polynomials, decay, v0, dv, c, K, last, b, with_com, out):
    """The references at time ``t`` (not NaN) into the rows of ``out``: VRP (5), DCM (10) and its
    rate, and with ``with_com`` the CoM and its velocity (see
    :meth:`~dcm_drake.method.preview.DcmTrajectory.com_and_velocity`; ``K``: its per-phase constants).
    Phase phi starts at ``starts[phi]`` (``starts[-1]``: the end), lasts ``durations[phi]``, and has
    its polynomials (``polynomials``: (7, rows, coefficients), in the order of ``POLYNOMIALS``) and
    ``e^(-T/b)`` in row ``kinds[phi]``; ``v0``, ``dv``, ``c``: its coefficients of (10). Before the
    start the references rest at their start, after the end on the last waypoint ``last``."""
    n = durations.shape[0]
    phi, tl, held = locate(t, starts, durations)
    kind = kinds[phi]
    after_end = held and t > 0.0
    gamma = math.exp((tl - durations[phi]) / b)
    f, sigma, sigma_dot = polyval(polynomials[0, kind], tl), polyval(polynomials[3, kind], tl), polyval(polynomials[4, kind], tl)
    rate = gamma / b
    for i in range(3):
        x, d, h = v0[phi, i], dv[phi, i], c[phi, i]
        if after_end:  # at rest on the last waypoint
            out[0, i], out[1, i], out[2, i] = last[i], last[i], 0.0
        else:
            out[0, i] = x + f * d  # (5)
            out[1, i] = x + sigma * d + gamma * h  # (10)
            out[2, i] = 0.0 if held else sigma_dot * d + rate * h
    if not with_com:
        return
    if held and t <= 0.0:  # before the start: at rest where the CoM starts
        rho0, g = polynomials[5, kind, 0], decay[kind]
        for i in range(3):
            out[3, i] = K[0, i] + v0[phi, i] + rho0 * dv[phi, i] + 0.5 * c[phi, i] * g
            out[4, i] = 0.0
        return
    if held:  # after the end the DCM rests on the last waypoint; the CoM converges to it
        g = math.exp(-(t - starts[n]) / b)
        rate = -g / b
        for i in range(3):
            offset = K[n, i] - last[i]
            out[3, i], out[4, i] = last[i] + g * offset, rate * offset
        return
    rising, falling = math.exp((tl - durations[phi]) / b), math.exp(-tl / b)
    rho, rho_dot = polyval(polynomials[5, kind], tl), polyval(polynomials[6, kind], tl)
    rising_rate, falling_rate = rising / b, falling / b
    for i in range(3):
        half_c = 0.5 * c[phi, i]
        out[3, i] = v0[phi, i] + rho * dv[phi, i] + rising * half_c + falling * K[phi, i]
        out[4, i] = rho_dot * dv[phi, i] + rising_rate * half_c - falling_rate * K[phi, i]


@numba.njit(float64(float64, float64, float64), cache=True)
def _clamp(value, low, high):
    """``min(max(value, low), high)``, as Python's min and max compare (the first argument unless the
    second is strictly beyond it)."""
    value = low if low > value else value
    return high if high < value else value


@numba.njit(void(float64, VEC_IN, VEC_IN, VEC_IN, IDX, TEN_IN, VEC_IN, MAT_IN, MAT_IN, MAT_IN, VEC_IN, float64,
                 MAT_IN, float64, VEC_IN, VEC_IN, VEC_IN, VEC_IN, boolean, float64, float64, float64, float64, float64,
                 float64, MAT), cache=True)
def clamped_adjustment(t, dcm, starts, durations, kinds, polynomials, sigma_end, v0, dv, c, last, b, terms, s, position,
                       own, stance, stance_moved_by, stance_moved, stance_yaw, sign, max_forward, max_backward,
                       min_width, max_width, out):
    """A step adjuster's decision at time ``t`` for the measured ``dcm``, into the rows of ``out``:
    the DCM error (31) against the reference moved by the committed adjustments, the adjustment
    (32) ``HORIZONTAL * xi_err / s`` and that adjustment moved into the reach (the Python floats of
    :func:`~dcm_drake.method.step_adjustment._clamped` and ``_clamp_to_reach_floats``, operation
    for operation).

    The trajectory as for :func:`references_at` (``sigma_end``: ``sigma(T)`` per row of
    ``polynomials``), ``terms``: (n_phi, 9) the :meth:`~dcm_drake.method.preview.DcmTrajectory.offset_terms`
    of the committed offsets in each phase. The footstep: its planned ``position``, ``own`` offset;
    its stance foot at ``stance`` (plus ``stance_moved_by`` if ``stance_moved``) with yaw
    ``stance_yaw``; ``sign`` +1 for a left footstep, -1 for a right one; the reach's limits."""
    phi, tl, held = locate(t, starts, durations)
    after_end = held and t > 0.0
    kind = kinds[phi]
    sigma = polyval(polynomials[3, kind], tl)
    gamma = math.exp((tl - durations[phi]) / b)  # (10) as DcmTrajectory._weights computes them
    alpha = 1.0 - sigma - gamma * (1.0 - sigma_end[kind])
    beta = sigma - gamma * sigma_end[kind]
    for i in range(3):
        if after_end:  # at rest on the last waypoint, moved
            reference = last[i] + terms[phi, 3 + i]
        else:  # (10) moved by (23), as DcmTrajectory.moved_dcm_at
            reference = v0[phi, i] + sigma * dv[phi, i] + gamma * c[phi, i] + (
                gamma * terms[phi, 6 + i] + alpha * terms[phi, i] + beta * terms[phi, 3 + i])
        out[0, i] = dcm[i] - reference
        out[1, i] = ((1.0 if i < 2 else 0.0) * out[0, i]) / s  # HORIZONTAL * xi_err / s
    # The reach around the stance foot, in its frame (_clamp_to_reach_floats).
    x, y, z = (position[0] + own[0]) + out[1, 0], (position[1] + own[1]) + out[1, 1], (position[2] + own[2]) + out[1, 2]
    sx, sy = stance[0], stance[1]
    if stance_moved:
        sx, sy = sx + stance_moved_by[0], sy + stance_moved_by[1]
    co, si = math.cos(stance_yaw), math.sin(stance_yaw)
    forward, lateral = co * (x - sx) + si * (y - sy), -si * (x - sx) + co * (y - sy)
    forward = _clamp(forward, -max_backward, max_forward)
    lateral = sign * _clamp(sign * lateral, min_width, max_width)
    out[2, 0] = ((sx + co * forward - si * lateral) - position[0]) - own[0]
    out[2, 1] = ((sy + si * forward + co * lateral) - position[1]) - own[1]
    out[2, 2] = (z - position[2]) - own[2]


@numba.njit(float64(VEC_IN, MAT_IN, int64), cache=True, fastmath={"contract"})
def _row_times(row, offsets, i):
    """``(row @ offsets)[i]`` for (n,) @ (n, 3) as OpenBLAS's dgemv computes it for numpy at these
    sizes (the sum by blocks of four, each block's pairs fused into one multiply-add, then the rest
    one multiply-add at a time; checked bit for bit on our machine)."""
    n = offsets.shape[0]
    value, k = 0.0, 0
    while k + 4 <= n:
        pair = row[k] * offsets[k, i]
        value = value + (row[k + 1] * offsets[k + 1, i] + pair)
        pair = row[k + 2] * offsets[k + 2, i]
        value = value + (row[k + 3] * offsets[k + 3, i] + pair)
        k += 4
    while k < n:
        value = row[k] * offsets[k, i] + value
        k += 1
    return value


@numba.njit(void(float64, VEC_IN, VEC_IN, IDX, TEN_IN, VEC_IN, MAT_IN, MAT_IN, MAT_IN, VEC_IN, float64, MAT_IN,
                 MAT_IN, MAT, VEC), cache=True)
def moved_references(t, starts, durations, kinds, polynomials, sigma_end, v0, dv, c, last, b, offsets,
                     end_map, out, weights):
    """The references at time ``t`` (not NaN) of a trajectory with its waypoints moved by ``offsets``
    (n_wp, 3), into the rows of ``out`` (VRP (5), DCM (10), its rate), and the DCM's weights of
    each waypoint into ``weights`` (n_wp): the Python floats of
    :meth:`~dcm_drake.method.preview.DcmTrajectory.moved_references_at` and the numpy operations
    of ``dcm_weights_at``, operation for operation. The trajectory as for :func:`clamped_adjustment`;
    ``end_map``: the map (21) to the phase end DCMs (its row of the phase of ``t`` times ``offsets``
    as numpy's product gives it: :func:`_row_times`)."""
    phi, tl, held = locate(t, starts, durations)
    n_wp = weights.shape[0]
    if held and t > 0.0:  # after the end: at rest on the last waypoint, moved
        for i in range(3):
            out[0, i] = last[i] + offsets[n_wp - 1, i]
            out[1, i], out[2, i] = out[0, i], 0.0
        for j in range(n_wp):
            weights[j] = 0.0
        weights[n_wp - 1] = 1.0
        return
    kind = kinds[phi]
    f, sigma = polyval(polynomials[0, kind], tl), polyval(polynomials[3, kind], tl)
    gamma = math.exp((tl - durations[phi]) / b)  # (10) as DcmTrajectory._weights computes them
    alpha = 1.0 - sigma - gamma * (1.0 - sigma_end[kind])
    beta = sigma - gamma * sigma_end[kind]
    g = 1.0 - f
    for i in range(3):
        x, d, start, end = v0[phi, i], dv[phi, i], offsets[phi, i], offsets[phi + 1, i]
        vrp = x + f * d + (g * start + f * end)
        through_end = _row_times(end_map[phi], offsets, i)
        dcm = x + sigma * d + gamma * c[phi, i] + (gamma * through_end + alpha * start + beta * end)
        out[0, i], out[1, i] = vrp, dcm
        out[2, i] = 0.0 if held else (dcm - vrp) / b
    for j in range(n_wp):  # (23): A_xi(t) = kron(weights, I3)
        weights[j] = 0.0 + gamma * end_map[phi, j]
    weights[phi] += alpha
    weights[phi + 1] += beta


@numba.njit(void(MAT_IN, int64, VEC_IN, boolean, MAT, MAT), cache=True)
def adjusted_offsets(committed, k, dv, shift_following, adjustments, moved):
    """Footstep ``k``'s adjustment ``dv`` on top of the ``committed`` ones, into ``adjustments``
    (n_steps, 3; ``k >= n_steps``: none), and how far that moves each footstep into ``moved``: its
    own adjustment plus, with ``shift_following``, those of every earlier footstep (numpy's cumsum
    along the footsteps, sequential like it)."""
    for row in range(committed.shape[0]):
        for i in range(3):
            adjustments[row, i] = committed[row, i]
            if row == k:
                adjustments[row, i] += dv[i]
            if shift_following and row > 0:
                moved[row, i] = moved[row - 1, i] + adjustments[row, i]
            else:
                moved[row, i] = adjustments[row, i]


# The product S_adj^T dv of (29) on the tick's path, with fused multiply-adds summed along the
# footsteps in order: the operations OpenBLAS's dgemm does for numpy's product at these sizes (one
# output at a time, a dozen footsteps; checked bit for bit on our machine), without numpy's call.
@numba.njit(void(MAT_IN, int64, VEC_IN, boolean, MAT_IN, MAT, MAT, MAT), cache=True, fastmath={"contract"})
def adjusted_waypoint_offsets(committed, k, dv, shift_following, weights, adjustments, moved, offsets):
    """:func:`adjusted_offsets`, and then the waypoint offsets (29) of those adjustments into
    ``offsets`` (n_wp, 3): ``weights.T @ adjustments`` for the stacked ``S_adj`` ``weights``
    (n_steps, n_wp), each entry accumulated over the footsteps in order."""
    adjusted_offsets(committed, k, dv, shift_following, adjustments, moved)
    for j in range(weights.shape[1]):
        for i in range(3):
            value = 0.0
            for row in range(weights.shape[0]):
                value += weights[row, j] * adjustments[row, i]
            offsets[j, i] = value


@numba.njit(float64(VEC_IN, VEC_IN), cache=True, fastmath={"contract"})
def squared_distance(a, b):
    """``|a - b|^2`` of 3-vectors as numpy's ``d.dot(d)`` computes it (fused multiply-adds in order)."""
    value = 0.0
    for i in range(3):
        d = a[i] - b[i]
        value += d * d
    return value


@numba.njit(float64(float64), cache=True)
def _unit_clamp(s):
    """``min(max(s, 0.0), 1.0)``, as Python's min and max compare."""
    s = 0.0 if 0.0 > s else s
    return 1.0 if 1.0 < s else s


@numba.njit(float64(VEC_IN, VEC_IN, float64, float64, float64, float64, float64, float64, float64, float64,
                    float64, float64, MAT), cache=True)
def swing_at(start, target, duration, t, lift, apex, travel_start, travel_time, travel_time_2, lift_2, duration_2,
             tau, out):
    """The swing reference of :func:`~dcm_drake.method.swing.swing_reference_floats` (as it was on
    Python floats, operation for operation: ``tests/test_planner_kernels.py``): the sole's
    position, velocity and acceleration into the rows of ``out``; returns its yaw.
    ``travel_time_2``, ``lift_2``, ``duration_2``: the squares (by Python's ``**``, which is libm's
    ``pow``, as its callers compute them); ``tau``: ``math.tau``."""
    t = 0.0 if 0.0 > t else t  # min(max(t, 0.0), duration)
    t = duration if duration < t else t
    q_s = _unit_clamp((t - travel_start) / travel_time)  # the travel's smoothstep 10 s^3 - 15 s^4 + 6 s^5
    q = q_s * q_s * q_s * (10.0 + q_s * (-15.0 + 6.0 * q_s))
    dq = 30.0 * q_s * q_s * (1.0 - q_s) * (1.0 - q_s) / travel_time
    ddq = 60.0 * q_s * (1.0 - q_s) * (1.0 - 2.0 * q_s) / travel_time_2
    for i in range(3):
        d = target[i] - start[i]
        out[0, i], out[1, i], out[2, i] = start[i] + q * d, dq * d, ddq * d
    z0, z1 = start[2], target[2]
    if lift > 0.0:
        top = (z1 if z1 > z0 else z0) + apex  # (max(z0, z1))
        s = _unit_clamp(t / lift if t < lift else (duration - t) / lift)
        h, dh, ddh = (s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) * (1.0 - s),
                      60.0 * s * (1.0 - s) * (1.0 - 2.0 * s))
        if t < lift:
            base, rise = z0, top - z0
        else:
            base, rise, dh = z1, top - z1, -dh
        out[0, 2], out[1, 2], out[2, 2] = base + rise * h, rise * dh / lift, rise * ddh / lift_2
    else:
        s = _unit_clamp(t / duration)  # the arc 64 s^3 (1 - s)^3 (peak 1 at s = 1/2)
        u = 1.0 - s
        h = 64.0 * math.pow(s, 3.0) * math.pow(u, 3.0)
        dh = 192.0 * s * s * u * u * (u - s)
        ddh = 384.0 * s * u * (u * u - 3.0 * s * u + s * s)
        out[0, 2] += apex * h
        out[1, 2] += apex * dh / duration
        out[2, 2] += apex * ddh / duration_2
    return start[3] + q * remainder(target[3] - start[3], tau)


@numba.njit(void(VEC_IN, MAT_IN, MAT_IN, MAT_IN, MAT_IN, VEC_IN, IDX, VEC_IN, MAT), cache=True)
def com_phase_constants(com0, v0, dv, c, rho, decay, kinds, durations, K):
    """The CoM solution's constants ``K`` (n_phi + 1, 3) propagated from ``com0`` through the phases
    (see :meth:`~dcm_drake.method.preview.DcmTrajectory._com_phase_constants`): in phase phi,
    ``x(t) = v0 + rho(t) dv + (c/2) e^((t-T)/b) + K e^(-t/b)``, ``K`` matching its start CoM (the
    last row: the CoM at the end). Phase phi's ``rho`` coefficients and ``e^(-T/b)`` are in row
    ``kinds[phi]`` of ``rho`` and ``decay``."""
    x_start = com0.copy()  # the phase's start CoM
    for phi in range(kinds.shape[0]):
        kind = kinds[phi]
        rho0, rho_end, g = rho[kind, 0], polyval(rho[kind], durations[phi]), decay[kind]
        for i in range(3):
            half_c = 0.5 * c[phi, i]
            K[phi, i] = x_start[i] - v0[phi, i] - rho0 * dv[phi, i] - half_c * g
            x_start[i] = v0[phi, i] + rho_end * dv[phi, i] + half_c + K[phi, i] * g
    K[kinds.shape[0]] = x_start


@numba.njit(void(MAT, MAT_IN, MAT), cache=True)
def solve_d2(waypoints, weights, starts):
    """Sets ``waypoints[1]`` (n_wp >= 3) so that D2 holds, the DCM starting at rest on
    ``waypoints[0]``, and the phase start DCMs into ``starts`` (n_wp - 1, 3); ``weights`` as for
    :func:`backward_iteration`.

    ``B_wp`` of (25) is the identity but for its second block row, so (26) reduces to that row, D2:
    ``xi_0,1 = v_1``. Waypoint 2 enters phases 1 and 2 only, so with ``xi_0,3`` from the backward
    iteration of the later phases, (15) for phases 2 and 1 gives
    ``xi_0,1 = alpha0_1 v_1 + beta0_1 v_2 + gamma0_1 (alpha0_2 v_2 + beta0_2 v_3 + gamma0_2 xi_0,3)``."""
    a1, b1, g1 = weights[0, 0], weights[0, 1], weights[0, 2]
    a2, b2, g2 = weights[1, 0], weights[1, 1], weights[1, 2]
    backward_iteration(waypoints[2:], weights[2:], starts[2:])
    # (two phases: xi_0,3 is the last waypoint, (17))
    xi_0_3 = starts[2] if starts.shape[0] > 2 else waypoints[2]
    for i in range(3):
        p, q, xi = waypoints[0, i], waypoints[2, i], xi_0_3[i]
        v2 = ((1.0 - a1) * p - g1 * (b2 * q + g2 * xi)) / (b1 + g1 * a2)
        waypoints[1, i] = v2
        starts[1, i] = a2 * v2 + b2 * q + g2 * xi
        starts[0, i] = p  # xi_0,1 = v_wp,1: D2, exact up to rounding


# ---------------------------------------------------------------------------------------------
# The evaluations at one time on a trajectory's table: one array argument for the phases' ten
# arrays (why: :mod:`dcm_drake._array_table`), rows ``DcmTrajectory.evaluation_table``'s.

@numba.njit(cache=True)
def _phase_views(T):
    """The rows of a trajectory's table ``T`` as views: ``(starts, durations, kinds, polynomials,
    sigma_end, gamma0, v0, dv, c, last waypoint)``."""
    return (vec(T, 0), vec(T, 1), idx(T, 2), ten(T, 3), vec(T, 4), vec(T, 5), mat(T, 6), mat(T, 7), mat(T, 8),
            vec(T, 9))


@numba.njit(void(float64, TABLE, MAT_IN, float64, boolean, MAT), cache=True)
def references_at_table(t, T, K, b, with_com, out):
    """:func:`references_at` on a trajectory's table ``T``."""
    starts, durations, kinds, polynomials, _, gamma0, v0, dv, c, last = _phase_views(T)
    references_at(t, starts, durations, kinds, polynomials, gamma0, v0, dv, c, K, last, b, with_com, out)


@numba.njit(void(float64, TABLE, float64, MAT_IN, MAT_IN, MAT, VEC), cache=True)
def moved_references_table(t, T, b, offsets, end_map, out, weights):
    """:func:`moved_references` on a trajectory's table ``T``."""
    starts, durations, kinds, polynomials, sigma_end, _, v0, dv, c, last = _phase_views(T)
    moved_references(t, starts, durations, kinds, polynomials, sigma_end, v0, dv, c, last, b, offsets, end_map, out,
                     weights)


@numba.njit(void(float64, VEC_IN, TABLE, float64, MAT_IN, float64, VEC_IN, VEC_IN, VEC_IN, VEC_IN, boolean, float64,
                 float64, float64, float64, float64, float64, MAT), cache=True)
def clamped_adjustment_table(t, dcm, T, b, terms, s, position, own, stance, stance_moved_by, stance_moved, stance_yaw,
                             sign, max_forward, max_backward, min_width, max_width, out):
    """:func:`clamped_adjustment` on a trajectory's table ``T``."""
    starts, durations, kinds, polynomials, sigma_end, _, v0, dv, c, last = _phase_views(T)
    clamped_adjustment(t, dcm, starts, durations, kinds, polynomials, sigma_end, v0, dv, c, last, b, terms, s,
                       position, own, stance, stance_moved_by, stance_moved, stance_yaw, sign, max_forward,
                       max_backward, min_width, max_width, out)
