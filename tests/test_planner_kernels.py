"""The planner's compiled kernels against the Python float arithmetic they replaced, bit for bit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dcm_drake import plan_walk
from dcm_drake.method import kernels
from dcm_drake.method.interpolation import phase_polynomials
from dcm_drake.method.preview import phase_weight_triples

FINITE = st.floats(-1e3, 1e3, allow_nan=False)


def bits(values) -> bytes:
    return np.asarray(values, dtype=float).tobytes()


def test_remainder_is_math_remainder_bit_for_bit():
    rng = np.random.default_rng(0)
    pi_multiples = np.arange(-60, 60) * math.pi
    values = np.concatenate([
        rng.uniform(-10.0, 10.0, 20000), rng.uniform(-1e6, 1e6, 2000), rng.normal(size=2000) * 1e-9,
        pi_multiples, np.nextafter(pi_multiples, np.inf), np.nextafter(pi_multiples, -np.inf),
        [0.0, -0.0, 5e-324, -5e-324, 1e300, -1e300],
    ])
    for x in values.tolist():
        assert bits(kernels.remainder(x, math.tau)) == bits(math.remainder(x, math.tau)), x


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 9), length=FINITE, lateral=FINITE, height=FINITE, turn=st.floats(-4.0, 4.0),
       yaw=st.floats(-10.0, 10.0), x=FINITE, first_left=st.booleans(), close_feet=st.booleans())
def test_walk_poses_are_the_float_loop(n, length, lateral, height, turn, yaw, x, first_left, close_feet):
    half_width, y, z = 0.11, -0.5 * x, 0.25 * x
    poses = np.empty((n + 2, 4))
    assert kernels.walk_poses(x, y, z, yaw, half_width, length, lateral, height, turn, first_left, close_feet, poses)
    # The feet as plan_walk placed them on Python floats: the frame turns, then moves in its heading.
    c, s = math.cos(yaw), math.sin(yaw)
    offset = half_width if first_left else -half_width
    expected = [(x - s * offset, y + c * offset, z, yaw), (x + s * offset, y - c * offset, z, yaw)]
    for k in range(n):
        if not (close_feet and k == n - 1):
            yaw += turn
            c, s = math.cos(yaw), math.sin(yaw)
            x, y, z = x + (c * length - s * lateral), y + (s * length + c * lateral), z + height
        expected.append((x - s * offset, y + c * offset, z, yaw))
        offset = -offset
    assert bits(poses) == bits(expected)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(FINITE, FINITE, st.floats(-0.5, 0.5), st.floats(-7.0, 7.0), st.booleans()),
                min_size=2, max_size=8))
def test_first_unreachable_is_the_float_test(feet):
    limits = (0.45, 0.30, 0.12, 0.50, 0.8, 0.25)
    rows = np.array([foot[:4] for foot in feet], dtype=float) * [1e-3, 1e-3, 1.0, 1.0]
    steps, stances, left = rows[1:], rows[:-1], np.array([foot[4] for foot in feet[1:]])
    forward_max, backward_max, width_min, width_max, turn_max, rise_max = limits
    expected = -1
    for index, ((x, y, z, yaw), (sx, sy, sz, syaw)) in enumerate(zip(steps.tolist(), stances.tolist())):
        c, s = math.cos(syaw), math.sin(syaw)
        forward, lateral = c * (x - sx) + s * (y - sy), -s * (x - sx) + c * (y - sy)
        width = lateral if left[index] else -lateral
        if not (-backward_max <= forward <= forward_max and width_min <= width <= width_max
                and abs(math.remainder(yaw - syaw, math.tau)) <= turn_max and abs(z - sz) <= rise_max):
            expected = index
            break
    assert kernels.first_unreachable(steps, stances, left, *limits, 0) == expected


@pytest.mark.parametrize("order", [0, 1, 3, 5])
def test_backward_iteration_is_the_float_recursion(order):
    rng = np.random.default_rng(order)
    waypoints, durations = rng.normal(size=(9, 3)), rng.uniform(0.1, 1.0, 8)
    weights = phase_weight_triples(phase_polynomials(order, durations, 0.3), range(8))
    starts = np.empty((8, 3))
    kernels.backward_iteration(waypoints, np.array(weights), starts)
    # (15) backwards from the terminal constraint (17), each phase ending where the next starts (18)
    xi, expected = waypoints[-1].tolist(), []
    for v, w, (alpha0, beta0, gamma0) in zip(waypoints[-2::-1].tolist(), waypoints[:0:-1].tolist(), weights[::-1]):
        xi = [(p * alpha0 + q * beta0) + gamma0 * e for p, q, e in zip(v, w, xi)]
        expected.append(xi)
    assert bits(starts) == bits(expected[::-1])


def test_the_plan_arrays_the_kernels_write_are_read_only():
    plan = plan_walk(4)
    trajectory = plan.trajectory
    for array in (plan.footsteps[0].position, trajectory.dcm_phase_start, trajectory.dcm_phase_end):
        assert not array.flags.writeable


def _swing_on_floats(start, target, duration, t, apex, lift, land):
    """The swing reference as swing_reference_floats computed it on Python floats (the smoothsteps
    of dcm_drake.method.swing, inlined)."""
    def quintic(s):
        s = min(max(s, 0.0), 1.0)
        return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) * (1.0 - s), 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)

    travel_start, travel_end = lift, duration - lift - land
    t = min(max(t, 0.0), duration)
    travel_time = travel_end - travel_start
    q, dq, ddq = quintic((t - travel_start) / travel_time)
    dq, ddq = dq / travel_time, ddq / travel_time**2
    d = [b - a for a, b in zip(start[:3], target[:3])]
    p, v, a = [s + q * e for s, e in zip(start, d)], [dq * e for e in d], [ddq * e for e in d]
    z0, z1 = start[2], target[2]
    if lift > 0.0:
        top = max(z0, z1) + apex
        if t < lift:
            h, dh, ddh = quintic(t / lift)
            base, rise = z0, top - z0
        else:
            h, dh, ddh = quintic((duration - t) / lift)
            base, rise, dh = z1, top - z1, -dh
        p[2], v[2], a[2] = base + rise * h, rise * dh / lift, rise * ddh / lift**2
    else:
        s = min(max(t / duration, 0.0), 1.0)
        u = 1.0 - s
        p[2] += apex * (64.0 * s**3 * u**3)
        v[2] += apex * (192.0 * s * s * u * u * (u - s)) / duration
        a[2] += apex * (384.0 * s * u * (u * u - 3.0 * s * u + s * s)) / duration**2
    return p, v, a, start[3] + q * math.remainder(target[3] - start[3], math.tau)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=8, max_size=8), st.sampled_from([0.0, 0.05, 0.1]),
       st.sampled_from([0.0, 0.05]), st.floats(0.0, 0.15), st.floats(0.3, 1.5), st.floats(-0.1, 1.6))
def test_swing_at_is_the_float_swing(poses, lift, land, apex, duration, t):
    from dcm_drake.method.swing import SwingParams, swing_reference_floats
    start, target = poses[:4], poses[4:]
    if poses[0] > 0.5:
        target[2] = start[2]  # level steps too
    assert swing_reference_floats(start, target, duration, t, SwingParams(apex, lift, land)) == _swing_on_floats(
        start, target, duration, t, apex, lift, land)
