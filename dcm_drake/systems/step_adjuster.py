"""``StepAdjuster``: analytical step adjustment (32) and DCM reference adaptation (33)-(41) at 1 kHz."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake.method.step_adjustment import (
    adaptation,
    adjustment,
    clamp_to_reach,
    footstep_positions_offsets,
    modifiable_footsteps,
    references,
    waypoint_offsets,
)
from dcm_drake.method.walking_plan import Footstep, FootstepLimits, WalkingPlan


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

    Input port ``dcm`` (3): the measured DCM.

    Discrete state (the context holds everything): the committed offsets of the landed footsteps,
    the current adjustment ``dv_adj``, and the index of the footstep now modifiable (each
    footstep's adjustment is its own; with ``shift_following`` a footstep has moved by its own and
    all earlier adjustments). At each
    touchdown the current adjustment is committed: the landed footstep is frozen where it landed
    and the next one becomes modifiable; the adapted references then become the nominal ones.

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
    ):
        super().__init__()
        if not (np.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be finite and positive, got {period}")
        if not (np.isfinite(freeze_s) and freeze_s >= 0.0):
            raise ValueError(f"freeze_s must be finite and >= 0, got {freeze_s}")
        self._plan, self._limits = plan, limits or FootstepLimits()
        self._period, self._start, self._freeze = float(period), float(start_time_s), float(freeze_s)
        self._footsteps = modifiable_footsteps(plan, shift_following)
        self._shift_following = bool(shift_following)
        n = len(self._footsteps)
        self._dcm = self.DeclareVectorInputPort("dcm", 3)
        self._committed = self.DeclareDiscreteState(np.zeros(3 * max(n, 1)))
        self._dv = self.DeclareDiscreteState(np.zeros(3))
        self._current = self.DeclareDiscreteState(np.zeros(1))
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

    def _stance(self, k: int, moved: np.ndarray) -> Footstep:
        """Where the stance foot of footstep ``k``'s swing stands (``moved``: footstep offsets)."""
        if k == 0:
            first = self._plan.footsteps[0]
            return self._plan.initial_feet["left" if first.side == "right" else "right"]
        stance = self._plan.footsteps[k - 1]
        return Footstep(stance.side, stance.position + moved[k - 1], stance.yaw)

    def _update(self, context, state):
        tick = round(context.get_time() / self._period)
        t, t_next = tick * self._period - self._start, (tick + 1) * self._period - self._start
        n = len(self._footsteps)
        committed = state.get_vector(self._committed).value().reshape(-1, 3)[:n].copy()
        dv = state.get_vector(self._dv).value().copy()
        k = int(state.get_vector(self._current).value()[0])
        if k < n and t >= self._footsteps[k].touchdown_s:  # landed: freeze it, the next is modifiable
            committed[k] += dv
            k, dv = k + 1, np.zeros(3)
        if k < n and t < self._footsteps[k].touchdown_s - self._freeze:
            footstep, step = self._footsteps[k], self._plan.footsteps[k]
            nominal = waypoint_offsets(self._footsteps, committed)
            _, xi_nominal, _ = references(self._plan.trajectory, t, nominal)
            dv = adjustment(footstep, self._dcm.Eval(context) - xi_nominal)  # (31), (32)
            moved = footstep_positions_offsets(committed, self._shift_following)
            reachable = clamp_to_reach(step.position + moved[k] + dv, self._stance(k, moved), step.side, self._limits)
            dv = reachable - step.position - moved[k]
        adjustments = committed.copy()
        if k < n:
            adjustments[k] += dv
        offsets = footstep_positions_offsets(adjustments, self._shift_following)
        vrp, dcm, dcm_dot = references(self._plan.trajectory, t_next, waypoint_offsets(self._footsteps, adjustments))
        delta = adaptation(self._plan.trajectory, self._footsteps[k], t_next) if k < n else 0.0
        values = {
            "dcm_adj": dcm,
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
