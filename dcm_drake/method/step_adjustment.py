"""Analytical step adjustment and smooth DCM reference adaptation: paper III, eqs. (27)-(41). Pure numpy.

A footstep moved by ``dv_adj`` moves the VRP waypoints where it stands (29): ``dv_wp = S_adj dv_adj``,
and with them, linearly, every DCM start point (28). Assuming the measured DCM error
``xi_err = xi - xi_ref`` persists until the instant of adjustment (the touchdown that starts phase
``phi_ta``, (31)), the adjustment that cancels it there is (32)::

    dv_adj = A_adj xi_err,      A_adj = (row3(A_xi0, phi_ta) S_adj)^-1

and the reference adapted for it, ``xi_adj = xi_ref + d_phi(t) xi_err`` with
``d_phi(t) = A_xi,phi(t) S_adj A_adj`` (33)-(35), which grows from ~0 to ``I`` at touchdown, so the
controller (40)/(41) ``v = v_adj + (I + K_xi b)(xi - xi_adj)`` relies on force modulation long
before the touchdown and on the step near it.

Every block of the preview matrices is a multiple of the identity, so here ``S_adj`` is a weight
per waypoint, ``A_adj = I / s`` with the scalar ``s = row(A_xi0, phi_ta) . weights`` and
``d_phi(t) = delta(t) I``. On flat ground only the horizontal components move the footstep: the
vertical DCM tracking stays nominal.

Beyond the paper: an adjusted footstep is kept inside the region the stance leg can reach
(:class:`~dcm_drake.method.walking_plan.FootstepLimits`); what the clamped step cannot cancel is
left to force modulation now and to the following steps (N-step recovery), since the next
footstep becomes modifiable at touchdown and sees the remaining error.

Also beyond the paper, step-timing adaptation (:class:`StepTiming`): when even the following
footstep could not cancel what the clamped one leaves (a push towards the stance side, which the
swing foot cannot step across), the current swing, the next double support and the next swing are
shortened to their minima, so that the next footstep lands sooner, while the error has grown less.
The DCM reference is then planned anew for the new timing (:func:`~dcm_drake.method.walking_plan.retimed`),
and :func:`handover_offset` keeps the commanded VRP of (41) from jumping with it.
"""

import dataclasses
import functools
import math
from typing import NamedTuple

import numpy as np

from dcm_drake.method import kernels
from dcm_drake.method.walking_plan import Footstep, FootstepLimits, WalkingPlan

HORIZONTAL = np.array([1.0, 1.0, 0.0])
_HORIZONTAL_FLOATS = HORIZONTAL.tolist()
_HORIZONTAL_PROJECTION = np.diag(HORIZONTAL).ravel()  # d_phi (35) = delta times this (row-major 3x3)


@dataclasses.dataclass(frozen=True)
class ModifiableFootstep:
    """What step adjustment needs of one footstep of a plan.

    Attributes:
        index: the footstep's index in ``plan.footsteps``.
        weights: (n_wp,) the waypoints it moves: 1 where it is the stance foot, 1/2 on the final
            standing VRP if it is one of the final feet (``S_adj`` of (29), per waypoint).
        phi_ta: the phase its touchdown starts, the first one whose VRP it moves.
        s: ``row(A_xi0, phi_ta) . weights``, so ``A_adj = I / s`` (32).
        lift_off_s, touchdown_s: its swing, in plan time.
    """

    index: int
    weights: np.ndarray
    phi_ta: int
    s: float
    lift_off_s: float
    touchdown_s: float


def modifiable_footsteps(plan: WalkingPlan, shift_following: bool = False) -> list[ModifiableFootstep]:
    """One :class:`ModifiableFootstep` per footstep of ``plan`` (built by ``plan_from_footsteps``).

    Waypoints of a plan: ``[v_ini, w2, F_1, F_1', ..., F_n, F_n', v_end]``, where single support
    ``j`` (1-based, phase ``2 j``) stands on footstep ``j - 1`` (footstep 0: the initial foot).

    With ``shift_following`` (beyond the paper), moving a footstep moves every later footstep with
    it: the walk continues on a shifted path instead of returning to the planned one, so the DCM
    need not be brought back across the feet after a large push.
    """
    trajectory, n = plan.trajectory, len(plan.footsteps)
    start_map = trajectory.boundary_maps[0]
    swings = [phase for phase in plan.contact_schedule if phase.swing_side is not None]
    result = []
    for k, swing in enumerate(swings):
        weights = np.zeros(trajectory.n_waypoints)
        if shift_following:
            weights[2 * k + 4 :] = 1.0  # its own waypoints and all later ones, the final VRP included
        else:
            if k <= n - 2:
                weights[2 * k + 4 : 2 * k + 6] = 1.0  # F_k+2, F_k+2': the stance of single support k+2
            if k >= n - 2:
                weights[-1] = 0.5  # one of the two final feet: the final standing VRP is between them
        phi_ta = 2 * k + 3  # the double support (or final transfer) its touchdown starts
        s = float(start_map[phi_ta] @ weights)
        result.append(ModifiableFootstep(k, weights, phi_ta, s, swing.start_s, swing.end_s))
    return ModifiableFootsteps(result)


def waypoint_offsets(footsteps: list[ModifiableFootstep], adjustments: np.ndarray) -> np.ndarray:
    """(n_wp, 3) waypoint changes ``dv_wp = sum_k S_adj,k dv_k`` (29) for (n_steps, 3) adjustments."""
    return _stacked_weights(footsteps).T @ np.asarray(adjustments, dtype=float)


class ModifiableFootsteps(list):
    """The list of :class:`ModifiableFootstep` of one plan (what :func:`modifiable_footsteps`
    returns), with their ``S_adj`` weights stacked once, (n_steps, n_wp), for (29)."""

    @functools.cached_property
    def weights(self) -> np.ndarray:
        weights = np.array([footstep.weights for footstep in self], dtype=float).reshape(len(self), -1)
        weights.setflags(write=False)
        return weights


def _stacked_weights(footsteps) -> np.ndarray:
    if isinstance(footsteps, ModifiableFootsteps):
        return footsteps.weights
    return np.array([footstep.weights for footstep in footsteps])


def footstep_positions_offsets(adjustments: np.ndarray, shift_following: bool) -> np.ndarray:
    """(n_steps, 3) how far each footstep moved, for (n_steps, 3) adjustments made at each one:
    its own, plus, with ``shift_following``, those of every earlier footstep."""
    adjustments = np.asarray(adjustments, dtype=float)
    return adjustments.cumsum(axis=0) if shift_following else adjustments  # (np.cumsum's wrapper costs as much)


class _Moved(NamedTuple):
    """What the adjustments already made move: the VRP waypoints, (n_wp, 3) (29), and the
    footsteps' positions, (n_steps, 3) (:func:`footstep_positions_offsets`)."""

    waypoints: np.ndarray
    footsteps: np.ndarray


def _moved_by(footsteps, adjustments, shift_following: bool) -> _Moved:
    """The :class:`_Moved` of (n_steps, 3) ``adjustments`` of ``footsteps``."""
    return _Moved(waypoint_offsets(footsteps, adjustments), footstep_positions_offsets(adjustments, shift_following))


def references(trajectory, t: float, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(vrp, dcm, dcm_dot)`` of the plan with its waypoints moved by ``offsets`` (n_wp, 3).

    Exact by linearity: (5) and (22) are linear in the waypoints (27)."""
    return trajectory.moved_references(t, np.asarray(offsets, dtype=float))


def adjustment(footstep: ModifiableFootstep, xi_err) -> np.ndarray:
    """``dv_adj = A_adj xi_err`` (32), horizontal (flat ground)."""
    return np.array(_adjustment_floats(footstep.s, np.asarray(xi_err, dtype=float).tolist()))


def _adjustment_floats(s: float, xi_err: list) -> list:
    """:func:`adjustment` on Python floats (it runs every tick): ``HORIZONTAL * xi_err / s``, the
    same products and quotients, coordinate by coordinate."""
    return [h * e / s for h, e in zip(_HORIZONTAL_FLOATS, xi_err)]


def adaptation(trajectory, footstep: ModifiableFootstep, t: float) -> float:
    """``delta(t)`` with ``d_phi(t) = delta(t) I`` (34)-(35): ~0 after lift-off, 1 at touchdown."""
    return _adaptation_at(trajectory, footstep, trajectory.instant(t))


def _adaptation_at(trajectory, footstep: ModifiableFootstep, at) -> float:
    """:func:`adaptation` at the trajectory's :class:`~dcm_drake.method.preview.Instant` ``at``."""
    return float(trajectory.dcm_weights_at(at) @ footstep.weights) / footstep.s


def clamp_to_reach(position, stance: Footstep, side: str, limits: FootstepLimits) -> np.ndarray:
    """The horizontal ``position`` of a ``side`` footstep moved into ``limits`` around ``stance``."""
    return _clamp_to_reach(position, stance.position, stance.yaw, side, limits)


def _clamp_to_reach(position, stance_position, stance_yaw: float, side: str, limits: FootstepLimits) -> np.ndarray:
    """:func:`clamp_to_reach` for a stance foot at ``stance_position``, ``stance_yaw``."""
    position, stance_position = (np.asarray(value, dtype=float).tolist() for value in (position, stance_position))
    return np.array(_clamp_to_reach_floats(position, stance_position, stance_yaw, side, limits))


def _clamp_to_reach_floats(position: list, stance_position: list, stance_yaw: float, side: str,
                           limits: FootstepLimits) -> list:
    """:func:`_clamp_to_reach` for positions given as lists of Python floats, as one (scalar maths:
    it runs every tick)."""
    c, s = math.cos(stance_yaw), math.sin(stance_yaw)
    x, y, z = position
    sx, sy = stance_position[0], stance_position[1]
    forward, lateral = c * (x - sx) + s * (y - sy), -s * (x - sx) + c * (y - sy)
    sign = 1.0 if side == "left" else -1.0
    forward = min(max(forward, -limits.max_backward_m), limits.max_forward_m)
    lateral = sign * min(max(sign * lateral, limits.min_width_m), limits.max_width_m)
    return [sx + c * forward - s * lateral, sy + s * forward + c * lateral, z]


def stance_of(plan: WalkingPlan, k: int, moved: np.ndarray) -> Footstep:
    """Where the stance foot of footstep ``k``'s swing stands, with the footsteps moved by ``moved``
    ((n_steps, 3) offsets; the initial feet do not move)."""
    if k == 0:
        first = plan.footsteps[0]
        return plan.initial_feet["left" if first.side == "right" else "right"]
    stance = plan.footsteps[k - 1]
    return Footstep(stance.side, stance.position + moved[k - 1], stance.yaw)


def reachable_adjustment(plan, footsteps, k, dv, adjustments, limits, shift_following=False) -> np.ndarray:
    """``dv`` for footstep ``k`` (on top of ``adjustments``, (n_steps, 3), ``adjustments[k]`` excluded)
    changed so that the footstep lands inside ``limits`` around its (moved) stance foot."""
    return _reachable(plan, k, dv, footstep_positions_offsets(adjustments, shift_following), limits)


def _reachable(plan, k, dv, moved, limits) -> np.ndarray:
    """:func:`reachable_adjustment` with the footsteps moved by ``moved`` (:func:`footstep_positions_offsets`)."""
    return np.array(_reachable_floats(plan, k, np.asarray(dv, dtype=float).tolist(), moved, limits))


def _reachable_floats(plan, k, dv: list, moved, limits) -> list:
    """:func:`_reachable` for ``dv`` given, and returned, as a list of Python floats."""
    # On Python floats (it runs every tick): the same sums as on the 3-vectors, coordinate by coordinate.
    step = plan.footsteps[k]
    own = moved[k].tolist()
    position = [p + m + d for p, m, d in zip(step.pose, own, dv)]
    if k == 0:
        stance = stance_of(plan, 0, moved)
        stance_position, stance_yaw = stance.pose[:3], stance.yaw
    else:  # stance_of(plan, k, moved), without making a Footstep
        stance = plan.footsteps[k - 1]
        stance_position, stance_yaw = [p + m for p, m in zip(stance.pose, moved[k - 1].tolist())], stance.yaw
    clamped = _clamp_to_reach_floats(position, stance_position, stance_yaw, step.side, limits)
    return [c - p - m for c, p, m in zip(clamped, step.pose, own)]


@dataclasses.dataclass
class StepTiming:
    """Step-timing adaptation (beyond the paper): how far the next steps may be hurried.

    Args:
        enabled: adapt the timing at all.
        min_remaining_swing_s: the current swing lands no sooner than this after the decision.
        min_double_support_s, min_single_support_s: the next double support and swing are
            shortened to no less than these.
        reach_margin: the following footstep must be caught within this fraction of the reach
            (the prediction assumes the error persists, while it grows once the VRP saturates).
    """

    enabled: bool = True
    min_remaining_swing_s: float = 0.15
    min_double_support_s: float = 0.05
    min_single_support_s: float = 0.3
    reach_margin: float = 0.8

    def __post_init__(self):
        for name in ("min_remaining_swing_s", "min_double_support_s", "min_single_support_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"StepTiming.{name} must be finite and positive, got {value}")
        if not (0.0 < self.reach_margin <= 1.0):
            raise ValueError(f"StepTiming.reach_margin must be in (0, 1], got {self.reach_margin}")


def shortened_durations(durations, k: int, t: float, fraction: float, timing: StepTiming) -> np.ndarray:
    """Phase durations with footstep ``k``'s swing (phase ``2 k + 2``), the double support after it
    and the next swing shortened by ``fraction`` (0: not at all, 1: to the minima of ``timing``) of
    what each may lose; a swing lasts at least ``min_single_support_s`` and, if under way, lands
    no sooner than ``min_remaining_swing_s`` after plan time ``t``."""
    durations = np.array(durations, dtype=float)
    swing = 2 * k + 2
    elapsed = t - float(np.sum(durations[:swing]))  # < 0 in the double support before the swing
    shortest = max(timing.min_single_support_s, elapsed + timing.min_remaining_swing_s)
    durations[swing] -= fraction * max(durations[swing] - shortest, 0.0)
    for phase, minimum in ((swing + 1, timing.min_double_support_s), (swing + 2, timing.min_single_support_s)):
        durations[phase] -= fraction * max(durations[phase] - minimum, 0.0)
    return durations


def dcm_error(plan, footsteps, t, dcm, adjustments) -> np.ndarray:
    """``xi_err = xi - xi_ref`` (31) at plan time ``t``, the reference moved by the footstep
    ``adjustments`` ((n_steps, 3)) already made."""
    return _dcm_error(plan.trajectory, t, dcm, waypoint_offsets(footsteps, adjustments))


def _dcm_error(trajectory, t, dcm, waypoint_moves) -> np.ndarray:
    """:func:`dcm_error` for the waypoints moved by ``waypoint_moves`` ((n_wp, 3), (29))."""
    at = trajectory.instant(t)
    return np.array(_error_floats(dcm, trajectory.moved_dcm_at(at, trajectory.offset_terms(at.phi, waypoint_moves))))


def _error_floats(dcm, xi_ref: list) -> list:
    """``dcm - xi_ref`` (31) as Python floats, for the reference ``xi_ref`` given as such."""
    return [d - r for d, r in zip(np.asarray(dcm, dtype=float).tolist(), xi_ref)]


def clamped_adjustment(plan, footsteps, k, t, dcm, adjustments, limits, shift_following=False):
    """``(xi_err, dv)``: the DCM error (31) of the measured ``dcm`` at plan time ``t`` and footstep
    ``k``'s adjustment (32) for it, clamped to its reach (``adjustments``: those already made)."""
    moved = _moved_by(footsteps, adjustments, shift_following)
    xi_err = _dcm_error(plan.trajectory, t, dcm, moved.waypoints)
    _, dv = _clamped(plan, footsteps, k, xi_err.tolist(), moved.footsteps, limits)
    return xi_err, np.array(dv)


def _clamped(plan, footsteps, k, xi_err: list, moved_footsteps, limits) -> tuple[list, list]:
    """``(dv before the clamp, dv)`` of :func:`clamped_adjustment` for the DCM error ``xi_err``, as
    Python floats, with the footsteps moved by ``moved_footsteps`` (:func:`footstep_positions_offsets`)."""
    wanted = _adjustment_floats(footsteps[k].s, xi_err)
    return wanted, _reachable_floats(plan, k, wanted, moved_footsteps, limits)


def _norm(vector: np.ndarray) -> float:
    """``np.linalg.norm`` of a vector, the same way (the root of its dot product), without its
    argument handling (it costs more than the maths on a 3-vector)."""
    return math.sqrt(vector.dot(vector))


def next_step_catches(plan, footsteps, k, xi_err, dv, adjustments, limits, margin, shift_following=False) -> bool:
    """Whether footstep ``k + 1`` can cancel what footstep ``k``, moved by ``dv`` (clamped to its
    reach), leaves of the DCM error ``xi_err`` (see :func:`clamped_adjustment`; beyond the paper: a
    two-step look-ahead of (32)).

    Footstep ``k`` moved by ``dv_k`` (reachable) cancels ``s_k dv_k`` of the error at its touchdown;
    the rest, left to grow as the reference does, is cancelled at the same instant by footstep
    ``k + 1`` moved by ``rest / s_(k+1,k)``, where ``s_(k+1,k)`` is that footstep's (smaller)
    influence on the DCM at footstep ``k``'s touchdown. Caught if that lands within ``margin`` of
    the reach around footstep ``k`` where it lands.
    """
    footstep = footsteps[k]
    rest = HORIZONTAL * np.asarray(xi_err, dtype=float) - footstep.s * dv
    if _norm(rest) < 1e-4:
        return True
    if k + 1 >= len(footsteps):
        return False
    influence = float(plan.trajectory.boundary_maps[0][footstep.phi_ta] @ footsteps[k + 1].weights)
    following = np.array(adjustments, dtype=float)
    following[k] += dv
    wanted = rest / influence
    scaled = dataclasses.replace(
        limits, max_forward_m=margin * limits.max_forward_m, max_backward_m=margin * limits.max_backward_m,
        max_width_m=limits.min_width_m + margin * (limits.max_width_m - limits.min_width_m),
    )
    caught = reachable_adjustment(plan, footsteps, k + 1, wanted, following, scaled, shift_following)
    return bool(_norm(caught - wanted) < 1e-3)


def hurried_plan(plan, footsteps, k, t, xi_err, dv, adjustments, limits, timing: StepTiming, shift_following=False):
    """``plan`` with footstep ``k``'s swing, the next double support and swing shortened to the
    minima of ``timing``, if footstep ``k + 1`` could not catch, at ``plan``'s timing, what footstep
    ``k`` moved by ``dv`` leaves of ``xi_err`` at plan time ``t`` (:func:`next_step_catches`); None if
    it can, or the timing is at its minima already.

    Straight to the minima, not the least hurried timing that would do: the look-ahead measures the
    error against each timing's own reference, which a hurried plan has moved on (towards the next
    footstep), so it can tell that the nominal timing will not do, but not rank the others. Choosing
    the least hurried of four levels that the look-ahead accepted was measured worse: pushes of
    20.6-24 N s towards the stance side, 20 % into a swing, fell that hurrying to the minima survives
    (measured with pelvis and torso weights of 3).

    Returns ``(retimed plan, its modifiable footsteps)``.
    """
    if not timing.enabled or k + 1 >= len(footsteps):
        return None
    if next_step_catches(plan, footsteps, k, xi_err, dv, adjustments, limits, timing.reach_margin, shift_following):
        return None
    durations = plan.trajectory.durations
    shorter = shortened_durations(durations, k, t, 1.0, timing)
    if np.allclose(shorter, durations):
        return None
    hurried = plan.retimed(shorter)
    return hurried, modifiable_footsteps(hurried, shift_following)


def handover_offset(old, new, k_xi, b: float) -> np.ndarray:
    """The VRP offset that keeps the commanded VRP of (41), ``v_ref + (I + K_xi b)(xi - xi_ref)``,
    where it was when the adapted references jump from ``old = (xi, v)`` to ``new = (xi, v)``
    (beyond the paper: at a new timing, or when the next footstep becomes modifiable)."""
    (xi_old, v_old), (xi_new, v_new) = old, new
    gain = 1.0 + np.asarray(k_xi, dtype=float) * b
    return (np.asarray(v_old, dtype=float) - v_new) - gain * (np.asarray(xi_old, dtype=float) - xi_new)


def handover_fade(tau: float, duration: float) -> float:
    """How much of a :func:`handover_offset` is left ``tau`` after the jump: 1 at 0, falling
    smoothly (zero slope at both ends) to 0 at ``duration``."""
    if tau >= duration:
        return 0.0
    s = max(tau, 0.0) / duration
    return 1.0 - s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


NO_HANDOVER = np.r_[-np.inf, np.zeros(3)]  # hand-over state: (start time, VRP offset)
OUTPUTS = ("dcm_adj", "vrp_adj", "dcm_adj_dot", "d_phi", "footstep_offsets")  # StepAdjustment.outputs' keys


class AdjusterState(NamedTuple):
    """What step adjustment carries from one tick to the next (a value: two are made every tick,
    and a named tuple is made in a third of a frozen dataclass's time).

    Attributes:
        committed: (n_steps, 3) adjustments of the landed footsteps (frozen where they landed).
        dv: (3,) the current adjustment ``dv_adj`` of footstep ``k``.
        k: the footstep now modifiable (``n_steps``: none left).
        durations: the phase durations of the plan followed (the nominal ones, or hurried).
        handover: ``(start time, VRP offset (3))`` of the last hand-over (:func:`handover_offset`).
    """

    committed: np.ndarray
    dv: np.ndarray
    k: int
    durations: np.ndarray
    handover: np.ndarray


class StepAdjustment:
    """Step adjustment tick by tick: (31)-(35) with the reach limits, N-step recovery, step-timing
    adaptation and the hand-over (beyond the paper). Pure numpy: the ``StepAdjuster`` LeafSystem
    keeps an :class:`AdjusterState` in its context and calls :meth:`update` and :meth:`outputs`.

    Args:
        plan: the nominal plan; limits: the reach (:class:`FootstepLimits`).
        freeze_s: the adjustment is held this long before each touchdown.
        shift_following: see :func:`modifiable_footsteps`.
        timing: :class:`StepTiming`, or None for the paper's fixed timing.
        blend_s: the hand-over time (0: none; see :func:`handover_offset`).
        k_xi: the gain of the tracking law (41) the references feed (needed for a hand-over).
    """

    def __init__(self, plan: WalkingPlan, limits: FootstepLimits | None = None, freeze_s: float = 0.1,
                 shift_following: bool = False, timing: StepTiming | None = None, blend_s: float = 0.0,
                 k_xi=None):
        from dcm_drake.method.tracking import check_gain

        if not (np.isfinite(freeze_s) and freeze_s >= 0.0):
            raise ValueError(f"freeze_s must be finite and >= 0, got {freeze_s}")
        if not (np.isfinite(blend_s) and blend_s >= 0.0):
            raise ValueError(f"blend_s must be finite and >= 0, got {blend_s}")
        if blend_s > 0.0 and k_xi is None:
            raise ValueError("a hand-over (blend_s > 0) needs k_xi, the gain of the DCM tracking law (41)")
        self.nominal, self.limits = plan, limits or FootstepLimits()
        self.freeze_s, self.blend_s, self.timing = float(freeze_s), float(blend_s), timing
        self.shift_following = bool(shift_following)
        self.k_xi = None if k_xi is None else check_gain(k_xi)
        self.footsteps = modifiable_footsteps(plan, self.shift_following)
        # Modifiable footsteps by phase durations (a cache: each is a function of the durations).
        self._footsteps = {plan.trajectory.durations.tobytes(): self.footsteps}
        self._plans = {}  # (plan, modifiable footsteps) by phase durations: plan_for's cache
        self._committed = None  # (footsteps, committed bytes, their _Moved): _moved_by_committed's memo
        self._decision = None  # (plan, footsteps, _Moved, k, the kernel's data): _decision_data's memo

    def initial_state(self) -> AdjusterState:
        n = len(self.footsteps)
        return AdjusterState(np.zeros((n, 3)), np.zeros(3), 0, self.nominal.trajectory.durations, NO_HANDOVER)

    def plan_for(self, durations) -> tuple[WalkingPlan, list]:
        """The plan (and its modifiable footsteps) with these phase durations."""
        found = self._plans.get(np.asarray(durations, dtype=float).tobytes())  # (looked up every tick)
        if found is not None:
            return found
        plan = self.nominal.retimed(durations)
        key = plan.trajectory.durations.tobytes()
        if key not in self._footsteps:
            self._footsteps[key] = modifiable_footsteps(plan, self.shift_following)
        self._plans[key] = plan, self._footsteps[key]
        return self._plans[key]

    def update(self, state: AdjusterState, t: float, dcm, t_out: float | None = None) -> AdjusterState:
        """The decision at plan time ``t`` for the DCM ``dcm`` measured then. ``t_out`` (default
        ``t``): when its references are first used (the ``StepAdjuster`` stores the next tick's);
        a hand-over starts there.

        What it leaves as it was, the new state holds as the same objects (the ``StepAdjuster``
        writes only what changed): states are values, never changed in place."""
        return self._update(state, self.plan_for(state.durations), t, dcm, t if t_out is None else t_out)

    def step(self, state: AdjusterState, t: float, dcm, t_out: float) -> tuple[AdjusterState, tuple]:
        """:meth:`update` and then the :meth:`outputs` of its decision at ``t_out`` (as a tuple in the
        order of ``OUTPUTS``): a tick of the ``StepAdjuster``, with one plan lookup when the timing stays."""
        followed = self.plan_for(state.durations)
        decided = self._update(state, followed, t, dcm, t_out)
        if decided.durations is not state.durations:  # retimed: the plan of the new timing, as outputs finds it
            followed = self.plan_for(decided.durations)
        return decided, self._outputs(*followed, decided, t_out)

    def _update(self, state: AdjusterState, followed: tuple, t: float, dcm, t_out: float) -> AdjusterState:
        """:meth:`update` of ``state``, whose plan and modifiable footsteps are ``followed``."""
        n = len(self.footsteps)
        committed, dv, k, handover, durations = state.committed, state.dv, state.k, state.handover, state.durations
        plan, footsteps = followed
        old = None  # the references the last decision gives, if this tick changes the decision
        if k < n and t >= footsteps[k].touchdown_s:  # landed: freeze it, the next is modifiable
            committed = committed.copy()
            committed[k] += dv
            k, dv = k + 1, np.zeros(3)
            if k < n and self._hurried(plan, k):  # it moves the DCM reference much: hand over
                old = self._references(plan, footsteps, committed, k, dv, handover, t_out)
        if k < n and t < footsteps[k].touchdown_s - self.freeze_s:
            xi_err, dv, clamped = self._adjustment(plan, footsteps, k, t, dcm, committed)
            if self.timing is not None and clamped:  # (unclamped, the step cancels it all itself)
                hurried = hurried_plan(plan, footsteps, k, t, xi_err, dv, committed, self.limits, self.timing,
                                       self.shift_following)
                if hurried is not None:  # what the fixed timing would give now, to hand over from
                    if old is None:
                        old = self._references(plan, footsteps, committed, k, dv, handover, t_out)
                    plan, footsteps = hurried
                    durations = plan.trajectory.durations
                    self._footsteps.setdefault(durations.tobytes(), footsteps)
                    if t < footsteps[k].touchdown_s - self.freeze_s:
                        _, dv, _ = self._adjustment(plan, footsteps, k, t, dcm, committed)
        if old is not None and self.blend_s > 0.0:  # keep the commanded VRP of (41) where it was
            new = self._references(plan, footsteps, committed, k, dv, NO_HANDOVER, t_out)
            left = handover_fade(t_out - handover[0], self.blend_s) * handover[1:]
            handover = np.r_[t_out, handover_offset(old[:2], new[:2], self.k_xi, plan.b) + left]
        return AdjusterState(committed, dv, k, durations, handover)

    def outputs(self, state: AdjusterState, t: float) -> dict:
        """The references adapted to ``state``'s adjustments (33) at plan time ``t``, ``d_phi`` (35)
        and the footstep offsets, as the ``StepAdjuster`` ports name them (``OUTPUTS``)."""
        return dict(zip(OUTPUTS, self._outputs(*self.plan_for(state.durations), state, t)))

    def _outputs(self, plan, footsteps, state: AdjusterState, t: float) -> tuple:
        """:meth:`outputs` as a tuple, for the plan and modifiable footsteps of ``state``: by two
        compiled calls (``kernels.adjusted_waypoint_offsets``, with the product with ``S_adj`` (29),
        and ``kernels.moved_references``) around numpy's product with the end map (23) and the dot
        of (34), the same values as :func:`_all_adjustments`, :func:`footstep_positions_offsets`,
        :meth:`_references_of` and :func:`adaptation` (with numpy's products: see the kernel)."""
        k, trajectory = state.k, plan.trajectory
        committed = state.committed
        adjustments, moved = np.empty(committed.shape), np.empty(committed.shape)
        offsets = np.empty((trajectory.n_waypoints, 3))
        kernels.adjusted_waypoint_offsets(committed, k, state.dv, self.shift_following, _stacked_weights(footsteps),
                                          adjustments, moved, offsets)
        references, weights = np.empty((3, 3)), np.empty(trajectory.n_waypoints)
        trajectory.moved_references_into(t, offsets, references, weights)
        vrp, dcm, dcm_dot = references[0], references[1], references[2]  # (rows; unpacking raises at its end)
        vrp = self._handed_over(vrp, state.handover, t)
        delta = float(weights @ footsteps[k].weights) / footsteps[k].s if k < len(footsteps) else 0.0  # (34)-(35)
        return dcm, vrp, dcm_dot, delta * _HORIZONTAL_PROJECTION, moved.ravel()

    def _adjustment(self, plan, footsteps, k, t, dcm, committed) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(xi_err, dv, clamped)``: :func:`clamped_adjustment` and whether the clamp changed it, by
        one compiled call (``kernels.clamped_adjustment_table``: the Python floats of
        :func:`_clamped`)."""
        moved = self._moved_by_committed(footsteps, committed)
        out, limits = np.empty((3, 3)), self.limits
        kernels.clamped_adjustment_table(float(t), np.asarray(dcm, dtype=float),
                                         *self._decision_data(plan, footsteps, moved, k), limits.max_forward_m,
                                         limits.max_backward_m, limits.min_width_m, limits.max_width_m, out)
        xi_err, wanted, dv = out[0], out[1], out[2]
        clamped = math.sqrt(kernels.squared_distance(dv, wanted)) > 1e-9  # (_norm; 1e-9: the clamp's rounding)
        return xi_err, dv, bool(clamped)

    def _decision_data(self, plan, footsteps, moved: _Moved, k: int) -> tuple:
        """What ``kernels.clamped_adjustment_table`` reads of the plan, of footstep ``k`` and its stance
        foot, and of the committed adjustments (``moved``; what they add in each phase, (23)), between the
        time and DCM and the reach's limits. Remembered for the last ones: they change at touchdowns
        only. (Keyed on the plan, footsteps and ``moved``, held, and ``k``.)"""
        last = self._decision
        if last is None or last[0] is not plan or last[1] is not footsteps or last[2] is not moved or last[3] != k:
            trajectory, step, offsets = plan.trajectory, plan.footsteps[k], moved.footsteps
            stance = stance_of(plan, 0, offsets) if k == 0 else plan.footsteps[k - 1]  # (the initial feet stay)
            data = (trajectory.evaluation_table.rows, trajectory.b, trajectory.offset_terms_table(moved.waypoints),
                    footsteps[k].s, step.position, offsets[k], stance.position, offsets[k - 1], k > 0, stance.yaw,
                    1.0 if step.side == "left" else -1.0)
            last = self._decision = plan, footsteps, moved, k, data
        return last[4]

    def _moved_by_committed(self, footsteps, committed) -> _Moved:
        """:func:`_moved_by` the ``committed`` adjustments of ``footsteps``, remembered for the last
        ones: they change at touchdowns only, and are read every tick. (Keyed on the footsteps
        object, held, and the exact bytes of the adjustments: what it returns is what it would compute.)"""
        key, last = committed.tobytes(), self._committed
        if last is None or last[0] is not footsteps or last[1] != key:
            last = self._committed = footsteps, key, _moved_by(footsteps, committed, self.shift_following)
        return last[2]

    def _hurried(self, plan, k) -> bool:
        """Whether footstep ``k``'s double support and swing (phases 2k+1, 2k+2) were shortened.

        When a footstep becomes modifiable at the touchdown before it, its influence on the DCM
        reference then is ``exp(-(T_ds + T_ss) / b)`` of its adjustment: 4 % at our nominal
        timing (the paper's smooth hand-over), ~30 % when hurried."""
        phases = slice(2 * k + 1, 2 * k + 3)
        return bool(np.any(plan.trajectory.durations[phases] < self.nominal.trajectory.durations[phases]))

    def _references(self, plan, footsteps, committed, k, dv, handover, t):
        """``(dcm, vrp, dcm_dot)`` adapted to the adjustments (33) at plan time ``t``, the VRP plus
        what is left of a hand-over."""
        return self._references_of(plan, footsteps, _all_adjustments(committed, k, dv), handover, t)

    def _references_of(self, plan, footsteps, adjustments, handover, t):
        """:meth:`_references` for the footstep ``adjustments`` of :func:`_all_adjustments`."""
        vrp, dcm, dcm_dot = references(plan.trajectory, t, waypoint_offsets(footsteps, adjustments))
        return dcm, self._handed_over(vrp, handover, t), dcm_dot

    def _handed_over(self, vrp, handover, t: float):
        """The VRP reference plus what is left at plan time ``t`` of the ``handover`` (start, offset)."""
        if t - handover[0] < self.blend_s:
            vrp = vrp + handover_fade(t - handover[0], self.blend_s) * handover[1:]
        return vrp


def _all_adjustments(committed, k, dv) -> np.ndarray:
    """(n_steps, 3): the committed adjustments plus ``dv`` on footstep ``k`` (if one is modifiable)."""
    adjustments = np.array(committed, dtype=float)
    if k < len(adjustments):
        adjustments[k] += dv
    return adjustments
