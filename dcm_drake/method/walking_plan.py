"""From footsteps and timing to VRP waypoints, phase durations and a contact schedule. Pure numpy.

World frame: x forward, y left, z up; SI units (m, s, rad). A footstep is the pose of a sole
frame (its centre on the sole plane) given by a 3-D position and a yaw angle.

The walk, for ``n`` footsteps (each the landing of one swing foot)::

    phase:    init-a   init-b    SS_1   DS_1   SS_2  ...   SS_n    final
    support:  <-- double -->    stance  double stance      stance  double
    VRP:   v_ini -> w2 -> F_1 -> F_1' -> F_2 -> F_2' ... F_n'  -> v_end

``F_k`` / ``F_k'`` are the VRP at the start / end of single support ``k``: ``dz_vrp`` above the
stance sole, moving ``ss_vrp_travel`` forward along the foot. ``v_ini`` and ``v_end`` sit
``dz_vrp`` above the middle of the two feet. ``w2`` is fixed by D2 (the DCM starts at rest on
``v_ini``); the initial transfer time is split equally between init-a and init-b. The VRP follows
the footstep heights, so stairs and other non-level footsteps are planned in 3-D.
"""


import bisect
import dataclasses
import functools
import math
from typing import NamedTuple

import numpy as np

from dcm_drake.method import kernels
from dcm_drake.method.interpolation import check_order, phase_polynomials
from dcm_drake.method.preview import DcmTrajectory, PhaseTable

GRAVITY = 9.81
SIDES = ("left", "right")


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


def _check_side(side) -> str:
    if side not in SIDES:
        raise ValueError(f"a foot side must be 'left' or 'right', got {side!r}")
    return side


def _check_finite(name: str, value) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def _check_positive(name: str, value) -> float:
    value = _check_finite(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be positive, got {value}")
    return value


def _rotation_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclasses.dataclass(frozen=True)
class Footstep:
    """A sole pose: ``side`` ('left' or 'right'), sole-centre ``position`` (3,) [m], ``yaw`` [rad]."""

    side: str
    position: np.ndarray
    yaw: float = 0.0

    def __post_init__(self):
        _check_side(self.side)
        position = np.array(self.position, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ValueError(f"footstep position must be a finite 3-vector, got {self.position!r}")
        position.setflags(write=False)
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "yaw", _check_finite("footstep yaw", self.yaw))

    @classmethod
    def _many_of_rows(cls, sides, poses: np.ndarray) -> list:
        """Footsteps of these ``sides`` at the rows ``(x, y, z, yaw)`` of ``poses`` (a float array the
        caller has checked: finite, valid sides), without the constructor's checks: the planners' fast
        path (a walk makes a dozen). ``poses`` is flagged read-only; their positions are views of its
        rows, not an array each."""
        poses.setflags(write=False)  # (its views inherit the flag)
        steps = []
        for side, position, yaw in zip(sides, poses[:, :3], poses[:, 3].tolist()):
            step = object.__new__(cls)
            # The dataclass is frozen: fill its __dict__ directly (``pose`` is computed when read).
            fields = step.__dict__
            fields["side"], fields["position"], fields["yaw"] = side, position, yaw
            steps.append(step)
        return steps

    @functools.cached_property
    def pose(self) -> tuple[float, float, float, float]:
        """``(x, y, z, yaw)`` as Python floats."""
        return (*self.position.tolist(), self.yaw)

    def to_world(self, offset_in_sole) -> np.ndarray:
        """A point given in this sole's frame, in world coordinates."""
        return self.position + _rotation_z(self.yaw) @ np.asarray(offset_in_sole, dtype=float)

    def in_frame_of(self, other: "Footstep") -> tuple[np.ndarray, float]:
        """This footstep's position and yaw expressed in ``other``'s sole frame."""
        relative = _rotation_z(other.yaw).T @ (self.position - other.position)
        yaw = math.remainder(self.yaw - other.yaw, math.tau)
        return relative, yaw


@dataclasses.dataclass
class GaitTiming:
    """Durations [s] of the walk's phases.

    Args:
        single_support_s: one foot swings.
        double_support_s: the VRP moves from one foot to the next.
        initial_transfer_s: from standing on both feet to the first single support (init-a + init-b).
        final_transfer_s: from the last single support to standing on both feet.
    """

    single_support_s: float = 0.8
    double_support_s: float = 0.2
    initial_transfer_s: float = 1.0
    final_transfer_s: float = 1.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raises ValueError unless every duration is finite and positive (fields may be edited)."""
        values = (self.single_support_s, self.double_support_s, self.initial_transfer_s, self.final_transfer_s)
        try:  # the common case in one pass (every plan validates its timing): a finite sum has finite terms
            if math.isfinite(sum(values)) and min(values) > 0.0:
                return
        except TypeError:
            pass  # (not numbers: the checks below say which)
        for name in ("single_support_s", "double_support_s", "initial_transfer_s", "final_transfer_s"):
            _check_positive(f"GaitTiming.{name}", getattr(self, name))


@dataclasses.dataclass
class FootstepLimits:
    """Where a swing foot may land, in the stance sole's frame (x forward, y towards the swing side).

    Defaults suit a Toro-sized robot (leg length ~0.9 m, sole 0.22 m x 0.11 m).
    """

    max_forward_m: float = 0.45
    max_backward_m: float = 0.30
    min_width_m: float = 0.12
    max_width_m: float = 0.50
    max_turn_rad: float = 0.8
    max_rise_m: float = 0.25

    def check_all(self, steps, stances) -> None:
        """Checks every step against its stance foot; raises on the first one out of reach."""
        steps, stances = tuple(steps), tuple(stances)
        steps, stances = steps[: len(stances)], stances[: len(steps)]  # (pairs, as zip makes them)
        left = np.array([step.side == "left" for step in steps], dtype=bool)
        self._check_poses(steps, stances, _pose_rows(steps), _pose_rows(stances), left)

    def _check_poses(self, steps: tuple, stances: tuple, step_poses, stance_poses, left) -> None:
        """:meth:`check_all` for the steps' and stances' poses already as rows ``(x, y, z, yaw)``;
        ``left[k]``: whether step k is a left foot."""
        # The fast path, compiled; check() explains a failure (and has the last word: it would not
        # raise for a step only rounding put out of reach, and the search goes on).
        limits = (self.max_forward_m, self.max_backward_m, self.min_width_m, self.max_width_m, self.max_turn_rad,
                  self.max_rise_m)
        index = kernels.first_unreachable(step_poses, stance_poses, left, *limits, 0)
        while index >= 0:
            self.check(steps[index], stances[index], index)
            index = kernels.first_unreachable(step_poses, stance_poses, left, *limits, index + 1)

    def check(self, step: Footstep, stance: Footstep, index: int) -> None:
        """Raises ValueError naming footstep ``index`` and the limit it breaks."""
        (x, y, z), yaw = step.in_frame_of(stance)
        width = y if step.side == "left" else -y
        problems = []
        if x > self.max_forward_m:
            problems.append(f"{x:.3f} m forward > max_forward_m {self.max_forward_m}")
        if -x > self.max_backward_m:
            problems.append(f"{-x:.3f} m backward > max_backward_m {self.max_backward_m}")
        if width < self.min_width_m:
            problems.append(f"width {width:.3f} m < min_width_m {self.min_width_m} (legs would cross or collide)")
        if width > self.max_width_m:
            problems.append(f"width {width:.3f} m > max_width_m {self.max_width_m}")
        if abs(yaw) > self.max_turn_rad:
            problems.append(f"turn {yaw:.3f} rad beyond max_turn_rad {self.max_turn_rad}")
        if abs(z) > self.max_rise_m:
            problems.append(f"height change {z:.3f} m beyond max_rise_m {self.max_rise_m}")
        if problems:
            raise ValueError(f"footstep {index} ({step.side}) is unreachable from the stance foot: " + "; ".join(problems))


class ContactPhase(NamedTuple):
    """One interval of the contact schedule.

    ``support`` is 'double', 'left' or 'right' (the stance foot). In single support, ``swing_side``
    names the swinging foot, which moves from ``swing_start`` to ``swing_target``.
    """

    start_s: float
    end_s: float
    support: str
    swing_side: str | None = None
    swing_start: Footstep | None = None
    swing_target: Footstep | None = None

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s

    def in_contact(self, side: str) -> bool:
        return self.support in ("double", side)


@dataclasses.dataclass(frozen=True)
class WalkingPlan:
    """A walk: its DCM/VRP/CoM ``trajectory`` (obeying D1-D3), footsteps and contact schedule.

    Attributes:
        trajectory: the :class:`DcmTrajectory` (starts and ends at rest).
        footsteps: the landed footsteps, in order.
        initial_feet / final_feet: ``{'left': Footstep, 'right': Footstep}`` before and after.
        contact_schedule: the :class:`ContactPhase` intervals, covering ``[0, trajectory.duration]``.
        timing, dz_vrp [m], b [s].
    """

    trajectory: DcmTrajectory
    footsteps: tuple[Footstep, ...]
    initial_feet: dict
    final_feet: dict
    contact_schedule: tuple[ContactPhase, ...]
    timing: GaitTiming
    dz_vrp: float

    @property
    def b(self) -> float:
        return self.trajectory.b

    @property
    def duration(self) -> float:
        return self.trajectory.duration

    def contact_phase_at(self, t: float) -> ContactPhase:
        """The contact phase at time ``t`` (clamped to the plan: before, the first; after, the last)."""
        return self.contact_schedule[self.contact_phase_index(t)]

    def contact_phase_index(self, t: float) -> int:
        """The index in ``contact_schedule`` of :meth:`contact_phase_at` ``(t)``."""
        index = bisect.bisect_right(self._phase_starts, float(t)) - 1
        return min(max(index, 0), len(self.contact_schedule) - 1)

    def retimed(self, durations) -> "WalkingPlan":
        """:func:`retimed` ``(self, durations)``, each timing built once for a plan and all its
        retimings (the step adjuster and the planner follow the same ones); ``self`` for its own."""
        key = np.asarray(durations, dtype=float).tobytes()
        if key not in self._retimings:
            plan = retimed(self, durations)
            plan.__dict__["_retimings"] = self._retimings  # the family's one cache
            self._retimings[key] = plan
        return self._retimings[key]

    @functools.cached_property
    def _retimings(self) -> dict:
        """Retimed plans by their phase durations (a cache: each is a function of its key)."""
        return {self.trajectory.durations.tobytes(): self}

    @functools.cached_property
    def _phase_starts(self) -> list:
        return [phase.start_s for phase in self.contact_schedule]

    def feet_at(self, t: float) -> dict:
        """``{'left': Footstep, 'right': Footstep}``: where each foot stands or is going at time ``t``.

        A swinging foot is given by its target; a foot in contact by where it stands.
        """
        feet = dict(self.initial_feet)
        for phase in self.contact_schedule:
            if phase.start_s > t:
                break
            if phase.swing_target is not None:
                feet[phase.swing_side] = phase.swing_target
        return feet


def plan_from_footsteps(
    footsteps,
    initial_left: Footstep,
    initial_right: Footstep,
    timing: GaitTiming | None = None,
    dz_vrp: float = 0.94,
    order: int = 5,
    ss_vrp_travel: float = 0.0,
    limits: FootstepLimits | None = FootstepLimits(),
    gravity: float = GRAVITY,
) -> WalkingPlan:
    """Plans the VRP/DCM references and contact schedule for a list of footsteps.

    Args:
        footsteps: the swing foot landings in order; sides must alternate.
        initial_left, initial_right: where the feet stand at the start.
        timing: :class:`GaitTiming` (defaults if None).
        dz_vrp: VRP height above the soles [m]; ``b = sqrt(dz_vrp / g)``.
        order: VRP interpolation order (Table I).
        ss_vrp_travel: how far the VRP moves forward along the stance foot during single support [m].
        limits: :class:`FootstepLimits` every step is checked against (None: no check).
    """
    timing, dz_vrp, ss_vrp_travel, b = _checked_parameters(timing, dz_vrp, ss_vrp_travel, gravity)
    footsteps = tuple(footsteps)
    if not footsteps:
        raise ValueError("an empty plan: footsteps must hold at least one footstep")
    if initial_left.side != "left" or initial_right.side != "right":
        raise ValueError("initial_left must be a 'left' footstep and initial_right a 'right' one")
    for index in range(1, len(footsteps)):
        if footsteps[index].side == footsteps[index - 1].side:
            raise ValueError(f"footstep {index}: sides must alternate, two '{footsteps[index].side}' steps in a row")
    first = footsteps[0].side
    initial_feet = {"left": initial_left, "right": initial_right}
    poses = _pose_rows((initial_feet[first], initial_feet[_other(first)], *footsteps))
    return _plan(footsteps, initial_left, initial_right, poses, timing, dz_vrp, order, ss_vrp_travel, limits, b)


def _pose_rows(feet) -> np.ndarray:
    """(n, 4): the :attr:`Footstep.pose` ``(x, y, z, yaw)`` of each foot of ``feet`` (a sequence)."""
    return np.array([foot.pose for foot in feet], dtype=float).reshape(-1, 4)


def _checked_parameters(timing, dz_vrp, ss_vrp_travel, gravity) -> tuple:
    """``(timing, dz_vrp, ss_vrp_travel, b)`` of :func:`plan_from_footsteps`, checked."""
    if timing:
        timing.validate()  # (fields may have been edited since it was made)
    else:
        timing = GaitTiming()  # (validated as it is made)
    dz_vrp = _check_positive("dz_vrp", dz_vrp)
    ss_vrp_travel = _check_finite("ss_vrp_travel", ss_vrp_travel)
    return timing, dz_vrp, ss_vrp_travel, math.sqrt(dz_vrp / _check_positive("gravity", gravity))


def _plan(footsteps: tuple, initial_left, initial_right, poses, timing, dz_vrp, order, ss_vrp_travel, limits, b):
    """:func:`plan_from_footsteps` for checked parameters and a tuple of footsteps of alternating
    sides (what plan_walk makes), from the initial feet of their sides. ``poses``: the feet's rows
    ``(x, y, z, yaw)``, as :func:`~dcm_drake.method.kernels.walk_poses` orders them (the initial
    foot on the side of the first swing, the other, then the footsteps)."""
    initial_feet = {"left": initial_left, "right": initial_right}
    stances = _stances(footsteps, initial_feet)
    if limits is not None:
        # (The stance of each footstep: the row before; sides alternate.)
        limits._check_poses(footsteps, stances, poses[2:], poses[1:-1], _left_steps(len(footsteps), footsteps[0].side))

    final_feet = dict(initial_feet)
    for step in footsteps[-2:]:
        final_feet[step.side] = step
    # Every input was checked above or when its Footstep / GaitTiming was made: skip re-checking.
    # The walk has four distinct phase durations, so its polynomials are computed for those only,
    # and its PhaseTable is kept for the timing. The waypoints, D2 and the backward iteration are
    # compiled, written into one array (the waypoints, then the phase start DCMs).
    kind_durations = (0.5 * timing.initial_transfer_s, timing.single_support_s, timing.double_support_s,
                      timing.final_transfer_s)
    table, supports = _walk_timing(check_order(order), kind_durations, b, len(footsteps))
    n_wp = 2 * len(footsteps) + 3
    solved = np.empty((2 * n_wp - 1, 3))
    waypoints, dcm_phase_start = solved[:n_wp], solved[n_wp:]
    kernels.walk_vrp_waypoints(poses, dz_vrp, 0.5 * ss_vrp_travel, waypoints)
    kernels.solve_d2(waypoints, table.weights, dcm_phase_start)
    trajectory = DcmTrajectory.from_table(waypoints, table, dcm_phase_start)
    schedule = _contact_schedule(footsteps, stances, initial_feet, supports)
    return WalkingPlan(trajectory, footsteps, initial_feet, final_feet, schedule, timing, dz_vrp)


@functools.lru_cache(maxsize=64)
def _walk_timing(order: int, kind_durations: tuple, b: float, n_steps: int) -> tuple[PhaseTable, tuple]:
    """The :class:`PhaseTable` and :func:`_supports` of an ``n_steps`` walk whose four phase
    durations (init-a/b, single, double, final) are ``kind_durations``, its polynomials computed for
    those four only (read-only, kept: a program plans many walks with one timing, and step-timing
    adaptation re-plans online)."""
    kind_table = np.array(kind_durations, dtype=float)
    poly = phase_polynomials(order, kind_table, b)
    kinds = _phase_kinds(n_steps)
    table = PhaseTable.of(poly, kind_table[kinds], kinds)
    for array in (*poly[:5], table.kinds, table.durations, table.weights, table.sigma_end_column):
        array.setflags(write=False)
    return table, _supports(table.starts, n_steps)


@functools.lru_cache(maxsize=64)
def _left_steps(n_steps: int, first: str) -> np.ndarray:
    """Which footsteps of an ``n_steps`` walk whose sides alternate from ``first`` are left feet
    (read-only, kept: a function of its arguments)."""
    left = np.arange(n_steps) % 2 == (0 if first == "left" else 1)
    left.setflags(write=False)
    return left


def _stances(footsteps, initial_feet) -> tuple:
    """The stance foot of each footstep's swing: sides alternate, so that of step k is step k-1
    (the first: the other initial foot)."""
    return (initial_feet[_other(footsteps[0].side)], *footsteps[:-1])


def _phase_kinds(n_steps: int) -> np.ndarray:
    """Which duration each phase has, as indices into ``[init-a/b, single, double, final]``."""
    # init-a, init-b, then single and double support of each step, but the final transfer replaces
    # the last double support.
    return np.array([0, 0, *[1, 2] * (n_steps - 1), 1, 3], dtype=np.intp)


def _contact_schedule(footsteps, stances, initial_feet, supports: tuple) -> tuple[ContactPhase, ...]:
    """Double support for the initial transfer, then single support k, double support k, ... final.

    ``supports``: the timing's :func:`_supports` (kept for a walk's timing); the last double
    support is the final transfer, so it ends with the plan.
    """
    doubles, single_times = supports
    # ContactPhases of all six fields made by tuple.__new__, without the NamedTuple's argument
    # handling (a walk has dozens of phases, and step-timing adaptation builds schedules online).
    singles, swing_from, new = [], dict(initial_feet), tuple.__new__
    for (start, end), step, stance in zip(single_times, footsteps, stances):  # single support k
        side = step.side
        singles.append(new(ContactPhase, (start, end, stance.side, side, swing_from[side], step)))
        swing_from[side] = step
    schedule = [*doubles, *singles]
    schedule[::2], schedule[1::2] = doubles, singles  # (interleaved)
    return tuple(schedule)


def _supports(phase_starts, n_steps: int) -> tuple[tuple[ContactPhase, ...], tuple]:
    """The double-support phases of an ``n_steps`` walk (the initial transfer, then the one after
    each single support, the last one the final transfer) and the ``(start, end)`` times of its
    single supports, from its (n_phi + 1) phase start times ending with its duration. Functions of
    the timing alone (and immutable): a walk's are kept with its timing."""
    t, new = phase_starts, tuple.__new__  # (new: see _contact_schedule)
    single_times = tuple([(t[i], t[i + 1]) for i in range(2, 2 * n_steps + 1, 2)])
    double_times = [(0.0, t[2]), *((t[i + 1], t[i + 2]) for i in range(2, 2 * n_steps + 1, 2))]
    doubles = tuple([new(ContactPhase, (start, end, "double", None, None, None)) for start, end in double_times])
    return doubles, single_times


def plan_walk(
    n_steps: int,
    step_length: float = 0.2,
    step_width: float = 0.2,
    step_height: float = 0.0,
    turn_per_step: float = 0.0,
    lateral_step: float = 0.0,
    timing: GaitTiming | None = None,
    order: int = 5,
    dz_vrp: float = 0.94,
    first_swing: str | None = None,
    close_feet: bool = True,
    start_position=(0.0, 0.0, 0.0),
    start_yaw: float = 0.0,
    ss_vrp_travel: float = 0.0,
    limits: FootstepLimits | None = FootstepLimits(),
) -> WalkingPlan:
    """Plans a standing -> walking -> standing sequence of ``n_steps`` footsteps.

    A walking frame starts at ``start_position``/``start_yaw`` between the feet (``step_width``
    apart) and, at each step, turns by ``turn_per_step`` and moves by ``step_length`` forward,
    ``lateral_step`` to the left and ``step_height`` up, in its new heading. The swing foot lands
    ``step_width / 2`` to its side of the frame. With ``close_feet`` the last footstep instead lands
    beside the other foot, so the robot ends standing with its feet side by side.

    ``first_swing`` (default: the foot on the side of travel for sideways or turning walks, else
    'right'). Returns a :class:`WalkingPlan`; raises ValueError for bad or unreachable plans.
    """
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    step_length, lateral_step, step_height, turn_per_step, start_yaw, step_width = _check_finite_all(
        ("step_length", "lateral_step", "step_height", "turn_per_step", "start_yaw", "step_width"),
        (step_length, lateral_step, step_height, turn_per_step, start_yaw, step_width),
    )
    half_width = 0.5 * _check_positive("step_width", step_width)
    if first_swing is None:
        sideways = lateral_step if lateral_step != 0.0 else turn_per_step
        first_swing = "left" if sideways > 0.0 else "right"
    side = _check_side(first_swing)

    x, y, z = _check_position("start_position", start_position)
    # The feet placed by a compiled loop (see walk_poses), in rows: the initial foot on the side of
    # the first swing, the other, then the footsteps.
    poses = np.empty((n_steps + 2, 4))
    if not kernels.walk_poses(x, y, z, start_yaw, half_width, step_length, lateral_step, step_height, turn_per_step,
                              side == "left", bool(close_feet), poses):
        _raise_not_finite(poses, side)
    sides = [side, _other(side)] * (n_steps // 2 + 2)  # (of the rows: alternating)
    first_initial, other_initial, *footsteps = Footstep._many_of_rows(sides[: n_steps + 2], poses)
    # (The footsteps alternate and start from the initial feet by construction: not checked again.)
    initial_left, initial_right = (first_initial, other_initial) if side == "left" else (other_initial, first_initial)
    timing, dz_vrp, ss_vrp_travel, b = _checked_parameters(timing, dz_vrp, ss_vrp_travel, GRAVITY)
    return _plan(tuple(footsteps), initial_left, initial_right, poses, timing, dz_vrp, order, ss_vrp_travel, limits, b)


def _raise_not_finite(poses: np.ndarray, first_swing: str):
    """The error of a walk whose feet (rows of ``poses``, as :func:`plan_walk` has them) are not
    all finite: a step or turn too large."""
    rows = poses.tolist()
    if not all(math.isfinite(yaw) for *_, yaw in rows):
        # The turns overflowed: what math.cos says of an infinite heading (as it did when the feet
        # were placed on Python floats).
        raise ValueError("math domain error")
    if first_swing == "right":
        rows[0], rows[1] = rows[1], rows[0]
    sides = ["left", "right"] + [first_swing, _other(first_swing)] * len(rows)
    poses = [(side, *row) for side, row in zip(sides, rows)]
    raise ValueError(f"the walk's footsteps are not finite (a step or turn too large): {poses}")


def _check_position(name: str, position) -> tuple[float, float, float]:
    """A finite 3-vector as three Python floats (a tuple of three numbers without numpy)."""
    if type(position) is tuple and len(position) == 3:
        values = position
    else:
        values = np.asarray(position, dtype=float).reshape(3).tolist()
    return _check_finite_all((name,) * 3, values)


def _check_finite_all(names: tuple, values) -> tuple:
    """:func:`_check_finite` of each value (named by ``names``), in order, as a tuple of floats."""
    # The common case in one pass: a finite sum has finite terms (a sum that overflowed, or values
    # that are not numbers, are checked one by one, which raises for the first bad one).
    try:
        floats = tuple(map(float, values))
        if math.isfinite(sum(floats)):
            return floats
    except (TypeError, ValueError):
        pass
    return tuple(_check_finite(name, value) for name, value in zip(names, values))


def retimed(plan: WalkingPlan, durations) -> WalkingPlan:
    """``plan`` with new phase durations (beyond the paper: step-timing adaptation).

    ``durations``: (n_phi,) the trajectory's phase durations (see :attr:`DcmTrajectory.durations`),
    each > 0; the footsteps and VRP waypoints stay. The DCM reference is planned anew by the
    backward iteration (15)-(18) for the new timing, and the contact schedule follows it. The two
    initial-transfer phases must keep their durations, since D2 fixed ``w2`` for them.
    """
    durations = np.array(durations, dtype=float)
    old = plan.trajectory._durations  # (read only here: no copy)
    if durations.shape != old.shape:
        raise ValueError(f"retimed: {old.size} phase durations expected, got shape {durations.shape}")
    values = durations.tolist()
    valid = math.isfinite(sum(values)) and min(values) > 0.0  # (the common case: a finite sum has finite terms)
    if not (valid or np.all(np.isfinite(durations) & (durations > 0.0))):
        raise ValueError(f"retimed: phase durations must be finite and positive, got {durations}")
    if values[:2] != plan.trajectory._duration_list[:2]:
        raise ValueError("retimed: the initial transfer (phases 0, 1) cannot be retimed (D2 fixed w2 for it)")
    trajectory = DcmTrajectory._with_durations(plan.trajectory, durations)  # (durations: our copy, checked)
    footsteps = plan.footsteps
    supports = _supports(trajectory._phase_start_list(), len(footsteps))
    schedule = _contact_schedule(footsteps, _stances(footsteps, plan.initial_feet), plan.initial_feet, supports)
    return dataclasses.replace(plan, trajectory=trajectory, contact_schedule=schedule)
