"""What the controller measures instead of the true state: white noise and latency (pure numpy).

A floating-base robot's state in Drake's order is ``x = [q, v]`` with the base's
``q_base = [qw, qx, qy, qz, px, py, pz]`` (unit quaternion, position in world) and
``v_base = [w, v]`` (angular and translational velocity in world); every other entry is a 1-DoF
joint. :class:`StateLayout` says where each part sits; :func:`noisy_state` adds the noise of
:class:`Sensing` to one sample. Orientation noise is a small rotation ``exp(dtheta)``,
``dtheta ~ N(0, sigma^2 I3)``, applied to the base quaternion (so it stays a unit quaternion).

The noise of a sample is a function of ``(seed, tick)`` alone (a counter-based generator), so a
run is deterministic for a seed without a generator hidden outside the simulation's context.
"""

import dataclasses
import math

import numpy as np

#: The white-noise fields of :class:`Sensing`, by part of the state they perturb.
NOISE_FIELDS = (
    "joint_position_noise_rad",
    "joint_velocity_noise_rad_s",
    "base_orientation_noise_rad",
    "base_angular_velocity_noise_rad_s",
    "base_position_noise_m",
    "base_velocity_noise_m_s",
)


@dataclasses.dataclass
class Sensing:
    """The measurement the controller gets instead of the true plant state (default: the truth).

    Args:
        joint_position_noise_rad, joint_velocity_noise_rad_s: white-noise standard deviations of
            every joint's encoder angle [rad] and velocity [rad/s].
        base_orientation_noise_rad: of the base orientation, per axis [rad] (an IMU's attitude).
        base_angular_velocity_noise_rad_s: of the base angular velocity, per axis [rad/s] (gyro).
        base_position_noise_m, base_velocity_noise_m_s: of the base position [m] and velocity
            [m/s], per axis (a state estimator's).
        latency_ticks: the controller sees the state this many control ticks late.
        seed: the noise's seed; a run is deterministic for a given seed.
    """

    joint_position_noise_rad: float = 0.0
    joint_velocity_noise_rad_s: float = 0.0
    base_orientation_noise_rad: float = 0.0
    base_angular_velocity_noise_rad_s: float = 0.0
    base_position_noise_m: float = 0.0
    base_velocity_noise_m_s: float = 0.0
    latency_ticks: int = 0
    seed: int = 0

    def validate(self) -> None:
        """Raises ValueError naming ``Sensing.field`` for a bad field."""
        for name in NOISE_FIELDS:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise ValueError(f"Sensing.{name} must be a finite number >= 0, got {value!r}")
        for name in ("latency_ticks", "seed"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
                raise ValueError(f"Sensing.{name} must be a whole number >= 0, got {value!r}")

    @property
    def noisy(self) -> bool:
        return any(getattr(self, name) > 0.0 for name in NOISE_FIELDS)

    @property
    def is_exact(self) -> bool:
        """No noise and no latency: the measurement is the true state."""
        return not self.noisy and self.latency_ticks == 0


@dataclasses.dataclass(frozen=True)
class StateLayout:
    """Where the parts of a floating-base state ``x = [q, v]`` are (indices into x).

    ``quaternion`` (4), ``base_position`` (3), ``base_angular_velocity`` (3),
    ``base_velocity`` (3): slices; ``joint_positions``, ``joint_velocities``: index arrays."""

    size: int
    quaternion: slice
    base_position: slice
    base_angular_velocity: slice
    base_velocity: slice
    joint_positions: np.ndarray
    joint_velocities: np.ndarray

    @classmethod
    def floating(cls, nq: int, nv: int, base_q_start: int, base_v_start: int) -> "StateLayout":
        """The layout of a plant with one quaternion floating base starting at ``base_q_start``
        in q and ``base_v_start`` in v, every other coordinate a 1-DoF joint."""
        if nq != nv + 1:
            raise ValueError(f"a quaternion floating base and 1-DoF joints need nq = nv + 1, got nq={nq}, nv={nv}")
        q_base, v_base = range(base_q_start, base_q_start + 7), range(base_v_start, base_v_start + 6)
        return cls(
            nq + nv,
            slice(base_q_start, base_q_start + 4),
            slice(base_q_start + 4, base_q_start + 7),
            slice(nq + base_v_start, nq + base_v_start + 3),
            slice(nq + base_v_start + 3, nq + base_v_start + 6),
            np.array([i for i in range(nq) if i not in q_base], dtype=int),
            np.array([nq + i for i in range(nv) if i not in v_base], dtype=int),
        )


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a b`` of quaternions ``[w, x, y, z]``."""
    aw, av, bw, bv = a[0], a[1:], b[0], b[1:]
    return np.r_[aw * bw - av @ bv, aw * bv + bw * av + np.cross(av, bv)]


def rotation_quaternion(rotation_vector: np.ndarray) -> np.ndarray:
    """The unit quaternion ``exp(theta)`` of a rotation vector [rad]."""
    angle = float(np.linalg.norm(rotation_vector))
    if angle < 1e-12:
        return np.r_[1.0, 0.5 * rotation_vector]  # first order (unit to within 1e-24)
    return np.r_[math.cos(0.5 * angle), math.sin(0.5 * angle) / angle * rotation_vector]


def noisy_state(x: np.ndarray, layout: StateLayout, sensing: Sensing, tick: int) -> np.ndarray:
    """The sample ``x`` with the white noise of ``sensing`` for control tick ``tick`` (a copy).

    The same ``(sensing.seed, tick)`` gives the same noise; ``x`` is not modified."""
    measured = np.array(x, dtype=float)
    if not sensing.noisy:
        return measured
    rng = np.random.default_rng([sensing.seed, tick])
    n_joints = layout.joint_positions.size
    draws = rng.standard_normal(2 * n_joints + 12)
    joints_q, joints_v, base = draws[:n_joints], draws[n_joints:2 * n_joints], draws[2 * n_joints:]
    measured[layout.joint_positions] += sensing.joint_position_noise_rad * joints_q
    measured[layout.joint_velocities] += sensing.joint_velocity_noise_rad_s * joints_v
    if sensing.base_orientation_noise_rad > 0.0:
        rotation = rotation_quaternion(sensing.base_orientation_noise_rad * base[0:3])
        measured[layout.quaternion] = quaternion_multiply(measured[layout.quaternion], rotation)
    measured[layout.base_position] += sensing.base_position_noise_m * base[3:6]
    measured[layout.base_angular_velocity] += sensing.base_angular_velocity_noise_rad_s * base[6:9]
    measured[layout.base_velocity] += sensing.base_velocity_noise_m_s * base[9:12]
    return measured
