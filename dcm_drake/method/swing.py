"""Swing-foot reference: smooth lift-off and touchdown between two sole poses. Pure numpy.

Beyond the paper (which leaves swing trajectories to the implementation). The sole moves from
``start`` to ``target`` (each ``(x, y, z, yaw)``) in ``duration`` seconds; position, velocity and
acceleration are zero-velocity, zero-acceleration at both ends (quintic blends), and the sole rises
by ``apex_height`` above the straight line between the two heights:

- ``lift_s = 0``: a single arc, height ``apex_height * 64 s^3 (1 - s)^3`` (peak 1 at s = 1/2);
- ``lift_s > 0``: lift vertically for ``lift_s`` to ``apex_height`` above the higher of the two
  soles, travel horizontally there, lower for ``lift_s``: clears stair edges (the toe must be above
  the next tread before it moves over it) and holds a foot up (standing on one leg).

``land_s > 0`` ends the horizontal travel that long before touchdown, so the sole comes down on
its target at rest horizontally: a foot that touches down a little early (its target moved late, it
tracks a few mm low) then lands where it was sent, without a sideways impact.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from dcm_drake.method import kernels


@dataclasses.dataclass
class SwingParams:
    """Shape of the swing-foot reference.

    Args:
        apex_height_m: how far the sole rises above the line between its start and target heights.
        lift_s: if > 0, lift vertically for this long (and lower as long at the end), holding the
            apex height in between; 0 gives a single smooth arc.
        land_s: the horizontal travel ends this long before touchdown (0: at touchdown).
    """

    apex_height_m: float = 0.06
    lift_s: float = 0.0
    land_s: float = 0.0

    def travel_window(self, duration: float) -> tuple[float, float]:
        """``(start, end)`` of the horizontal travel in a swing of ``duration`` [s]."""
        start, end = self.lift_s, duration - self.lift_s - self.land_s
        if end <= start:
            raise ValueError(f"swing lift_s {self.lift_s} and land_s {self.land_s} leave no time to "
                             f"travel in a {duration} s swing")
        return start, end

    def __post_init__(self):
        for name in ("apex_height_m", "lift_s", "land_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"SwingParams.{name} must be finite and >= 0, got {value}")


def swing_reference(start, target, duration: float, t: float, params: SwingParams):
    """Sole reference at time ``t`` in ``[0, duration]`` (clamped) of a swing.

    Args:
        start, target: ``(x, y, z, yaw)`` sole poses [m, rad].
        duration: swing duration [s] (> 0, and > 2 lift_s when lifting vertically).

    Returns:
        ``(position (3,), velocity (3,), acceleration (3,), yaw)`` in world coordinates.
    """
    position, velocity, acceleration, yaw = swing_reference_floats(
        *(np.asarray(pose, dtype=float).tolist() for pose in (start, target)), duration, t, params)
    return np.array(position), np.array(velocity), np.array(acceleration), yaw


def swing_reference_floats(start: list, target: list, duration: float, t: float, params: SwingParams):
    """:func:`swing_reference` for poses given as lists of Python floats, returning lists (the
    planner's path, every tick): one compiled call, ``kernels.swing_at`` (the smoothstep
    ``10 s^3 - 15 s^4 + 6 s^5`` of the travel and of a vertical lift, the arc ``64 s^3 (1 - s)^3``
    without one)."""
    if not duration > 0.0:
        raise ValueError(f"swing duration must be positive, got {duration}")
    travel_start, travel_end = params.travel_window(duration)
    travel_time, out = travel_end - travel_start, np.empty((3, 3))
    yaw = kernels.swing_at(np.asarray(start, dtype=float), np.asarray(target, dtype=float), duration, float(t),
                           params.lift_s, params.apex_height_m, travel_start, travel_time, travel_time**2,
                           params.lift_s**2, duration**2, math.tau, out)
    position, velocity, acceleration = out.tolist()
    return position, velocity, acceleration, yaw


def quintic_to_rest(p0, v0, a0, p1, duration: float) -> np.ndarray:
    """Coefficients (6, dim) in local time of the quintic from ``(p0, v0, a0)`` to ``p1`` at rest.

    Used to move a swing target while the foot is in the air: the new segment starts with the
    current position, velocity and acceleration, so the reference does not jump in any of them,
    and ends at the new target with zero velocity and acceleration.
    """
    if not duration > 0.0:
        raise ValueError(f"the remaining swing time must be positive, got {duration}")
    p0, v0, a0, p1 = (np.asarray(x, dtype=float) for x in (p0, v0, a0, p1))
    T = duration
    # What the cubic, quartic and quintic terms must add at T: position d, velocity e, acceleration f.
    d, e, f = p1 - p0 - v0 * T - 0.5 * a0 * T * T, -v0 - a0 * T, -a0
    c3 = (10.0 * d - 4.0 * e * T + 0.5 * f * T * T) / T**3
    c4 = (-15.0 * d + 7.0 * e * T - f * T * T) / T**4
    c5 = (6.0 * d - 3.0 * e * T + 0.5 * f * T * T) / T**5
    return np.array([p0, v0, 0.5 * a0, c3, c4, c5])


def quintic_to_rest_at(p0, v0, a0, p1, duration: float, t: float) -> tuple[list, list, list]:
    """``evaluate_quintic(quintic_to_rest(p0, v0, a0, p1, duration), t)`` as lists of Python floats,
    per coordinate on floats (the planner replans the swing this way every tick: for two or three
    coordinates, scalar maths is several times cheaper than numpy calls on tiny arrays)."""
    if not duration > 0.0:
        raise ValueError(f"the remaining swing time must be positive, got {duration}")
    T = float(duration)
    T2, T3 = T * T, T * T * T
    t, t2 = float(t), float(t) * float(t)
    t3, t4 = t2 * t, t2 * t2
    p, v, a = [], [], []
    for x0, dx0, ddx0, x1 in zip(_floats(p0), _floats(v0), _floats(a0), _floats(p1)):
        d, e, f = x1 - x0 - dx0 * T - 0.5 * ddx0 * T * T, -dx0 - ddx0 * T, -ddx0
        c3 = (10.0 * d - 4.0 * e * T + 0.5 * f * T2) / T3
        c4 = (-15.0 * d + 7.0 * e * T - f * T2) / (T3 * T)
        c5 = (6.0 * d - 3.0 * e * T + 0.5 * f * T2) / (T3 * T2)
        c2 = 0.5 * ddx0
        p.append(x0 + dx0 * t + c2 * t2 + c3 * t3 + c4 * t4 + c5 * t4 * t)
        v.append(dx0 + 2.0 * c2 * t + 3.0 * c3 * t2 + 4.0 * c4 * t3 + 5.0 * c5 * t4)
        a.append(2.0 * c2 + 6.0 * c3 * t + 12.0 * c4 * t2 + 20.0 * c5 * t3)
    return p, v, a


def _floats(values) -> list:
    """``values`` as a list of Python floats (as they are, if they are one already)."""
    return values if type(values) is list else np.asarray(values, dtype=float).tolist()


def evaluate_quintic(coeffs: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity, acceleration of a :func:`quintic_to_rest` segment at local time ``t``."""
    powers = t ** np.arange(6)
    p = powers @ coeffs
    v = (np.arange(1, 6) * powers[:5]) @ coeffs[1:]
    a = (np.arange(2, 6) * np.arange(1, 5) * powers[:4]) @ coeffs[2:]
    return p, v, a
