"""``StepAdjuster``: analytical step adjustment (32) and DCM reference adaptation (33)-(41) at 1 kHz."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake.method.step_adjustment import (
    StepTiming,
    adaptation,
    adjustment,
    dcm_error,
    handover_fade,
    handover_offset,
    footstep_positions_offsets,
    hurried_plan,
    modifiable_footsteps,
    reachable_adjustment,
    references,
    waypoint_offsets,
)
from dcm_drake.method.tracking import check_gain
from dcm_drake.method.walking_plan import FootstepLimits, WalkingPlan, retimed


NO_BLEND = np.r_[-np.inf, np.zeros(3)]  # hand-over state: (start time, VRP offset)


class StepAdjuster(LeafSystem):
    """Moves the next modifiable footstep to cancel the measured DCM error at its touchdown.

    Args:
        plan: the nominal :class:`WalkingPlan` (the one the ``DcmPlanner`` serves).
        limits: the stance leg's reach; adjusted footsteps are clamped into it.
        period: update period [s]; start_time_s: simulation time of the plan's time 0.
        freeze_s: the adjustment is held for this long before each touchdown, so the swing foot is
            not asked to jump at the last moment.
        shift_following: an adjusted footstep moves all later ones with it (see
            :func:`modifiable_footsteps`).
        timing: step-timing adaptation (:class:`StepTiming`, beyond the paper; None: off): when
            the next footstep could not catch what the clamped one leaves, the next steps are
            hurried and the references planned anew for the new timing.
        blend_s: when the adapted references jump, at a new timing or when a hurried footstep
            becomes modifiable at the touchdown before it (it moves the DCM reference much then),
            the VRP reference gets the offset that keeps the commanded VRP of (41) where it was,
            faded out in this long (:func:`handover_offset`; 0: no hand-over).
        k_xi: the gain of the DCM tracking law (41) these references feed (scalar or per axis).

    Input port ``dcm`` (3): the measured DCM.

    Discrete state (the context holds everything): the committed offsets of the landed footsteps,
    the current adjustment ``dv_adj``, and the index of the footstep now modifiable (each
    footstep's adjustment is its own; with ``shift_following`` a footstep has moved by its own and
    all earlier adjustments). At each
    touchdown the current adjustment is committed: the landed footstep is frozen where it landed
    and the next one becomes modifiable; the adapted references then become the nominal ones.

    The phase durations of the plan now followed are discrete state too (output
    ``phase_durations``, for the planner's contact schedule and swing references): the plan is
    a function of them (rebuilt, and cached, when they change). So is the hand-over of the
    adapted references from the old timing to a new one (:func:`retiming_blend`).

    Output ports: ``dv_adj`` (3, horizontal), ``dcm_adj``, ``vrp_adj``, ``dcm_adj_dot`` (3 each: the
    references adapted to all adjustments (33), for the tracking law (41)), ``d_phi`` (9, row-major
    3x3 of (35)), ``footstep_offsets`` (3 per footstep: committed plus current adjustment, for the
    planner's swing-foot targets). As for the planner, the update at ``t_k`` stores the references
    for the next tick, computed from the DCM measured at ``t_k``.
    """

    def __init__(
        self,
        plan: WalkingPlan,
        limits: FootstepLimits | None = None,
        period: float = 1e-3,
        start_time_s: float = 0.0,
        freeze_s: float = 0.1,
        shift_following: bool = False,
        timing: StepTiming | None = None,
        blend_s: float = 0.0,
        k_xi=None,
    ):
        super().__init__()
        if not (np.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be finite and positive, got {period}")
        if not (np.isfinite(freeze_s) and freeze_s >= 0.0):
            raise ValueError(f"freeze_s must be finite and >= 0, got {freeze_s}")
        if not (np.isfinite(blend_s) and blend_s >= 0.0):
            raise ValueError(f"blend_s must be finite and >= 0, got {blend_s}")
        self._blend_s = float(blend_s)
        if self._blend_s > 0.0 and k_xi is None:
            raise ValueError("a hand-over (blend_s > 0) needs k_xi, the gain of the DCM tracking law (41)")
        self._k_xi = None if k_xi is None else check_gain(k_xi)
        self._plan, self._limits = plan, limits or FootstepLimits()
        self._period, self._start, self._freeze = float(period), float(start_time_s), float(freeze_s)
        self._footsteps = modifiable_footsteps(plan, shift_following)
        self._shift_following = bool(shift_following)
        self._timing = timing
        # Plans by phase durations (a cache: each is a function of the durations in the context).
        self._plans = {plan.trajectory.durations.tobytes(): (plan, self._footsteps)}
        n = len(self._footsteps)
        self._dcm = self.DeclareVectorInputPort("dcm", 3)
        self._committed = self.DeclareDiscreteState(np.zeros(3 * max(n, 1)))
        self._dv = self.DeclareDiscreteState(np.zeros(3))
        self._current = self.DeclareDiscreteState(np.zeros(1))
        self._durations = self.DeclareDiscreteState(plan.trajectory.durations)
        self.DeclareStateOutputPort("phase_durations", self._durations)
        # The hand-over to a new timing: its start time (plan time) and offset coefficients (6 x 3).
        self._blend = self.DeclareDiscreteState(NO_BLEND)
        vrp, dcm, dcm_dot = references(plan.trajectory, 0.0, np.zeros((plan.trajectory.n_waypoints, 3)))
        self._outputs = {}
        for name, value in (
            ("dcm_adj", dcm),
            ("vrp_adj", vrp),
            ("dcm_adj_dot", dcm_dot),
            ("d_phi", np.zeros(9)),
            ("footstep_offsets", np.zeros(3 * max(n, 1))),
        ):
            self._outputs[name] = self.DeclareDiscreteState(BasicVector(value))
            self.DeclareStateOutputPort(name, self._outputs[name])
        self.DeclareStateOutputPort("dv_adj", self._dv)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    @property
    def footsteps(self):
        return self._footsteps

    def plan_for(self, durations) -> tuple[WalkingPlan, list]:
        """The plan (and its modifiable footsteps) with these phase durations."""
        key = np.asarray(durations, dtype=float).tobytes()
        if key not in self._plans:
            plan = retimed(self._plan, durations)
            self._plans[key] = (plan, modifiable_footsteps(plan, self._shift_following))
        return self._plans[key]

    def plan_in(self, context) -> WalkingPlan:
        """The plan followed in ``context`` (the nominal one, or as retimed)."""
        return self.plan_for(context.get_discrete_state(self._durations).value())[0]

    def _update(self, context, state):
        tick = round(context.get_time() / self._period)
        t, t_next = tick * self._period - self._start, (tick + 1) * self._period - self._start
        n = len(self._footsteps)
        committed = state.get_vector(self._committed).value().reshape(-1, 3)[:n].copy()
        dv = state.get_vector(self._dv).value().copy()
        k = int(state.get_vector(self._current).value()[0])
        plan, footsteps = self.plan_for(state.get_vector(self._durations).value())
        blend = state.get_vector(self._blend).value().copy()
        old = None  # the references the last decision gives, if this tick changes the decision
        if k < n and t >= footsteps[k].touchdown_s:  # landed: freeze it, the next is modifiable
            committed[k] += dv
            k, dv = k + 1, np.zeros(3)
            if k < n and self._hurried(plan, k):  # it moves the DCM reference much: hand over
                old = self._references(plan, footsteps, committed, k, dv, blend, t_next)
        if k < n and t < footsteps[k].touchdown_s - self._freeze:
            dcm = self._dcm.Eval(context)
            dv, clamped = self._adjustment(plan, footsteps, k, t, dcm, committed)
            if self._timing is not None and clamped:  # (unclamped, the step cancels it all itself)
                hurried = hurried_plan(plan, footsteps, k, t, dcm, committed, self._limits, self._timing,
                                       self._shift_following)
                if hurried is not None:  # what the fixed timing would give now, to hand over from
                    if old is None:
                        old = self._references(plan, footsteps, committed, k, dv, blend, t_next)
                    plan, footsteps = hurried
                    self._plans.setdefault(plan.trajectory.durations.tobytes(), hurried)
                    if t < footsteps[k].touchdown_s - self._freeze:
                        dv, _ = self._adjustment(plan, footsteps, k, t, dcm, committed)
        if old is not None and self._blend_s > 0.0:  # keep the commanded VRP of (41) where it was
            new = self._references(plan, footsteps, committed, k, dv, NO_BLEND, t_next)
            offset = handover_offset(old[:2], new[:2], self._k_xi, plan.b)
            blend = np.r_[t_next, offset + handover_fade(t_next - blend[0], self._blend_s) * blend[1:]]
        adjustments = committed.copy()
        if k < n:
            adjustments[k] += dv
        offsets = footstep_positions_offsets(adjustments, self._shift_following)
        dcm_adj, vrp, dcm_dot = self._references(plan, footsteps, committed, k, dv, blend, t_next)
        delta = adaptation(plan.trajectory, footsteps[k], t_next) if k < n else 0.0
        values = {
            "dcm_adj": dcm_adj,
            "vrp_adj": vrp,
            "dcm_adj_dot": dcm_dot,
            "d_phi": (delta * np.diag([1.0, 1.0, 0.0])).ravel(),
            "footstep_offsets": offsets.ravel() if n else np.zeros(3),
        }
        for name, value in values.items():
            state.get_mutable_vector(self._outputs[name]).SetFromVector(value)
        state.get_mutable_vector(self._committed).SetFromVector(committed.ravel() if n else np.zeros(3))
        state.get_mutable_vector(self._dv).SetFromVector(dv)
        state.get_mutable_vector(self._current).SetFromVector([float(k)])
        state.get_mutable_vector(self._durations).SetFromVector(plan.trajectory.durations)
        state.get_mutable_vector(self._blend).SetFromVector(blend)

    def _adjustment(self, plan, footsteps, k, t, dcm, committed) -> tuple[np.ndarray, bool]:
        """``dv_adj`` of footstep ``k`` for the measured ``dcm`` (31), (32), clamped to its reach,
        and whether the clamp changed it."""
        wanted = adjustment(footsteps[k], dcm_error(plan, footsteps, t, dcm, committed))
        dv = reachable_adjustment(plan, footsteps, k, wanted, committed, self._limits, self._shift_following)
        return dv, bool(np.linalg.norm(dv - wanted) > 1e-9)  # (1e-9: the clamp's rounding)

    def _hurried(self, plan, k) -> bool:
        """Whether footstep ``k``'s double support and swing (phases 2k+1, 2k+2) were shortened.

        When a footstep becomes modifiable at the touchdown before it, its influence on the DCM
        reference then is ``exp(-(T_ds + T_ss) / b)`` of its adjustment: 4 % at our nominal
        timing (the paper's smooth hand-over), ~30 % when hurried."""
        phases = slice(2 * k + 1, 2 * k + 3)
        return bool(np.any(plan.trajectory.durations[phases] < self._plan.trajectory.durations[phases]))

    def _references(self, plan, footsteps, committed, k, dv, blend, t):
        """``(dcm, vrp, dcm_dot)`` adapted to the adjustments (33) at plan time ``t``, the VRP plus
        what is left of a hand-over (``blend``: its start time and VRP offset)."""
        adjustments = committed.copy()
        if k < len(footsteps):
            adjustments[k] += dv
        vrp, dcm, dcm_dot = references(plan.trajectory, t, waypoint_offsets(footsteps, adjustments))
        if t - blend[0] < self._blend_s:
            vrp = vrp + handover_fade(t - blend[0], self._blend_s) * blend[1:]
        return dcm, vrp, dcm_dot
