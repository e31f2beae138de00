"""``StepAdjuster``: analytical step adjustment (32) and DCM reference adaptation (33)-(41) at 1 kHz."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake.method.step_adjustment import AdjusterState, StepAdjustment, StepTiming
from dcm_drake.method.walking_plan import FootstepLimits, WalkingPlan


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
            faded out in this long (``handover_offset``; 0: no hand-over).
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
    a function of them (rebuilt, and cached, when they change). So is the last hand-over (its
    start time and VRP offset). The method itself is the pure
    :class:`~dcm_drake.method.step_adjustment.StepAdjustment`; this system keeps its
    :class:`~dcm_drake.method.step_adjustment.AdjusterState` in the context.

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
        self._method = StepAdjustment(plan, limits, freeze_s, shift_following, timing, blend_s, k_xi)
        self._period, self._start = float(period), float(start_time_s)
        n = len(self._method.footsteps)
        self._dcm = self.DeclareVectorInputPort("dcm", 3)
        initial = self._method.initial_state()
        self._state = {  # AdjusterState field -> discrete state group
            "committed": self.DeclareDiscreteState(np.zeros(3 * max(n, 1))),
            "dv": self.DeclareDiscreteState(initial.dv),
            "k": self.DeclareDiscreteState(np.zeros(1)),
            "durations": self.DeclareDiscreteState(initial.durations),
            "handover": self.DeclareDiscreteState(initial.handover),
        }
        self.DeclareStateOutputPort("phase_durations", self._state["durations"])
        self._outputs = {}
        for name, value in self._method.outputs(initial, 0.0).items():
            value = value if value.size else np.zeros(3)  # a plan without footsteps
            self._outputs[name] = self.DeclareDiscreteState(BasicVector(value))
            self.DeclareStateOutputPort(name, self._outputs[name])
        self.DeclareStateOutputPort("dv_adj", self._state["dv"])
        self._n = n
        self._groups = tuple(self._state.values())  # in the order of AdjusterState's fields
        self._output_groups = tuple(self._outputs.values())  # in the order of StepAdjustment.outputs
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    @property
    def footsteps(self):
        return self._method.footsteps

    def plan_for(self, durations) -> tuple[WalkingPlan, list]:
        """The plan (and its modifiable footsteps) with these phase durations."""
        return self._method.plan_for(durations)

    def plan_in(self, context) -> WalkingPlan:
        """The plan followed in ``context`` (the nominal one, or as retimed)."""
        return self.plan_for(context.get_discrete_state(self._state["durations"]).value())[0]

    def _read(self, state) -> AdjusterState:
        # get_value gives read-only views: the method never changes a state in place, and this update
        # writes the state only after its last use of them.
        n = self._n
        committed, dv, k, durations, handover = map(state.get_value, self._groups)
        committed = committed.reshape(n, 3) if n else np.zeros((0, 3))  # (one entry, unused, without footsteps)
        return AdjusterState(committed, dv, int(k[0]), durations, handover)

    def _update(self, context, state):
        # On the tick grid; the update at t_k stores the references for the next tick (see above).
        tick = round(context.get_time() / self._period)
        t, t_next = tick * self._period - self._start, (tick + 1) * self._period - self._start
        before = self._read(state)
        decided, outputs = self._method.step(before, t, self._dcm.Eval(context), t_next)
        for index, value in zip(self._output_groups, outputs):
            if value.size:
                state.set_value(index, value)  # (set_value: one call into Drake a group)
        # The update passes on what it does not change (the same objects), and the state to update
        # starts as the current state: only what changed is written.
        for index, value, old in zip(self._groups, decided, before):
            if value is not old:
                value = np.asarray(value, dtype=float).reshape(-1)  # (k: an int)
                if value.size:
                    state.set_value(index, value)
