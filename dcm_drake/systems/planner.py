"""``DcmPlanner``: serves a :class:`~dcm_drake.method.walking_plan.WalkingPlan` at 1 kHz."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake.method.swing import SwingParams, quintic_to_rest_at, swing_reference_floats
from dcm_drake.method.walking_plan import SIDES, WalkingPlan

# Output ports, each backed by its own discrete-state group: name -> size.
OUTPUT_SIZES = {
    "vrp_ref": 3,  # VRP reference v_ref(t) (5) [m]
    "dcm_ref": 3,  # DCM reference xi_ref(t) (10) [m]
    "dcm_ref_dot": 3,  # its time derivative [m/s]
    "com_ref": 3,  # CoM reference, closed form of (2) [m]
    "com_ref_dot": 3,  # [m/s]
    "contact_state": 2,  # [left, right]: 1 in contact, 0 swinging
    "foot_targets": 8,  # [left x, y, z, yaw, right x, y, z, yaw]: where each foot stands or will land
    "foot_refs": 20,  # per foot (left, right): sole position (3), velocity (3), acceleration (3), yaw
    "torso_rpy_ref": 3,  # [0, 0, mean yaw of the two sole references]
    "swing_progress": 1,  # fraction of the current single support elapsed, 0 in double support
}


_FOOT_REFS = list(OUTPUT_SIZES).index("foot_refs")  # its place in the values _sample returns
# The outputs that change within a contact phase (places in _sample's values) when no footstep
# moves: in double support the references alone, in single support also the swing's ...
_MOVING_IN_DOUBLE_SUPPORT = (0, 1, 2, 3, 4)
_MOVING_IN_SINGLE_SUPPORT = _MOVING_IN_DOUBLE_SUPPORT + (_FOOT_REFS, _FOOT_REFS + 1, _FOOT_REFS + 2)
# ... and when footsteps move: all but the contact state.
_MOVING_WITH_OFFSETS = tuple(k for k in range(len(OUTPUT_SIZES)) if k != list(OUTPUT_SIZES).index("contact_state"))

# A hurried swing comes down this long before its touchdown: a fast descent tracks a few mm high,
# and a foot still in the air when the controller counts it in contact is pushed away.
HURRIED_SETTLE_S = 0.03


class DcmPlanner(LeafSystem):
    """Samples a walking plan's references every ``period`` seconds (periodic discrete update).

    Args:
        plan: the :class:`WalkingPlan` to serve.
        swing: shape of the swing-foot references (:class:`SwingParams`).
        period: update period [s] (1 kHz by default).
        start_time_s: simulation time at which the plan's time 0 falls; before it the plan's
            initial standing references are held.

    Output ports (sizes in ``OUTPUT_SIZES``): ``vrp_ref``, ``dcm_ref``, ``dcm_ref_dot``,
    ``com_ref``, ``com_ref_dot``, ``contact_state``, ``foot_targets``, ``foot_refs``,
    ``torso_rpy_ref``, ``swing_progress``.

    Timing: the update at ``t_k`` stores the plan at the *next* tick ``t_k + period``. Drake runs all
    discrete updates due at ``t_{k+1}`` on the state from before them, and publishes (loggers)
    just before them, so a controller updating at ``t_{k+1}`` and a logger sampling at ``t_{k+1}``
    both see the plan at exactly ``t_{k+1} - start_time_s``: no tick of delay.
    """

    def __init__(self, plan: WalkingPlan, swing: SwingParams | None = None, period: float = 1e-3, start_time_s: float = 0.0):
        super().__init__()
        if not (np.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be finite and positive, got {period}")
        if not np.isfinite(start_time_s):
            raise ValueError(f"start_time_s must be finite, got {start_time_s}")
        self._plan, self._swing = plan, swing or SwingParams()
        self._period, self._start_time_s = float(period), float(start_time_s)
        self._references = np.empty((5, 3))  # scratch: vrp, dcm, dcm_dot, com, com_dot of a tick
        # Per contact phase: what stays constant through the phase (retiming keeps the phases).
        self._phase_outputs = [self._constant_outputs(phase) for phase in plan.contact_schedule]
        # For each single support: the indices (in plan.footsteps; -1: an initial foot) of the
        # footsteps the swing foot leaves and lands on, to apply the step adjuster's offsets.
        index = {id(step): k for k, step in enumerate(plan.footsteps)}
        self._swing_indices = [
            (index.get(id(phase.swing_start), -1), index[id(phase.swing_target)]) if phase.swing_side else None
            for phase in plan.contact_schedule
        ]
        # ... and, per contact phase, the footstep each foot stands on (or is going to).
        self._standing = []
        for phase in plan.contact_schedule:
            feet = plan.feet_at(phase.start_s)
            self._standing.append({side: index.get(id(feet[side]), -1) for side in SIDES})
        n = len(plan.footsteps)
        self._offsets = self.DeclareVectorInputPort("footstep_offsets", 3 * max(n, 1))
        # Optional: the phase durations of a retimed plan (the step adjuster's step-timing adaptation).
        self._durations = self.DeclareVectorInputPort("phase_durations", plan.trajectory.n_phases)
        self._state_index = {}
        for name, value in self.sample(0.0).items():
            self._state_index[name] = self.DeclareDiscreteState(BasicVector(value))
            self.DeclareStateOutputPort(name, self._state_index[name])
        self._state_groups = [self._state_index[name] for name in OUTPUT_SIZES]  # in _sample's order
        # The contact phase the outputs were stored for: within it, an update without moved
        # footsteps rewrites only the outputs that change (Drake starts the update from the
        # context's values, so the others stay as they are).
        # With it, the piece of the plan at rest it was stored in (``_rest_ids``; 0: none): through
        # such a piece nothing changes, and an update writes nothing -- with moved footsteps too
        # where no foot stands on a footstep that moves (``_rest_ids_moved``).
        self._rest_ids, self._rest_ids_moved = self._pieces_at_rest_in_double_support(plan)
        self._phase_state = self.DeclareDiscreteState(
            np.array([float(self._sample(0.0, None, None)[1]), float(self._rest_id(0.0))]))
        # The swing foot's horizontal position, velocity, acceleration at the last update, and its
        # target then: the swing is replanned from them whenever the target moves (see _update);
        # then its height, vertical velocity and acceleration, the touchdown time the swing began
        # with, and 1 once it was hurried (retimed) in the air.
        self._swing_state = self.DeclareDiscreteState(np.zeros(13))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    @property
    def plan(self) -> WalkingPlan:
        return self._plan

    def _pieces_at_rest_in_double_support(self, plan) -> tuple[tuple, tuple]:
        """Per piece of the trajectory (:meth:`~dcm_drake.method.preview.DcmTrajectory.piece`): a
        nonzero id if the references are at rest through it (``pieces_at_rest``) and it lies in one
        double-support contact phase (whose other outputs are constant), else 0; and the same ids
        for moved footsteps, where also neither foot stands on a footstep (the initial feet: the
        offsets move none of the outputs)."""
        trajectory, schedule = plan.trajectory, plan.contact_schedule
        n = trajectory.n_phases
        ids, ids_moved = [], []
        for piece, ((start, end), at_rest) in enumerate(zip(trajectory.piece_spans, trajectory.pieces_at_rest)):
            index = plan.contact_phase_index(max(start, 0.0) if piece <= n else end)
            phase = schedule[index]
            first, last = index == 0, index == len(schedule) - 1
            inside = (first or phase.start_s <= start) and (last or end <= phase.end_s)
            rest = piece + 1 if at_rest and inside and phase.swing_side is None else 0
            ids.append(rest)
            ids_moved.append(rest if all(k < 0 for k in self._standing[index].values()) else 0)
        return tuple(ids), tuple(ids_moved)

    def _rest_id(self, time: float, moved: bool = False) -> int:
        """The id of the piece at rest simulation ``time`` lies in, following the nominal plan, with
        footsteps ``moved`` or not (0: none)."""
        piece = self._plan.trajectory.piece(float(time) - self._start_time_s)
        return (self._rest_ids_moved if moved else self._rest_ids)[piece]

    def _constant_outputs(self, phase):
        """Outputs constant through a contact phase: the contact state (an array), the foot targets
        and the references of the feet in contact (standing still where they stand), as lists of
        floats."""
        feet = self._plan.feet_at(phase.start_s)
        refs = [0.0] * 20
        for i, side in enumerate(SIDES):
            (x, y, z, yaw), offset = feet[side].pose, 10 * i
            refs[offset : offset + 3], refs[offset + 9] = (x, y, z), yaw
        contact_state = np.array([float(phase.in_contact(side)) for side in SIDES])
        contact_state.setflags(write=False)  # (an array: the update hands it to Drake as it is)
        return {
            "contact_state": contact_state,
            "foot_targets": [value for side in SIDES for value in feet[side].pose],
            "foot_refs": refs,
        }

    def sample(self, time: float, offsets=None, plan: WalkingPlan | None = None) -> dict:
        """Every output at simulation ``time``, as a dict of arrays, with the footsteps moved by
        ``offsets`` ((n_steps, 3), default none), following ``plan`` (the nominal plan, default, or
        it :meth:`~WalkingPlan.retimed`). Without moving footsteps this is exactly what the update
        stores; with them, the update replans the swing foot's path smoothly."""
        offsets = None if offsets is None else np.asarray(offsets, dtype=float).reshape(-1, 3).tolist()
        values = self._sample(time, offsets, plan)[0]
        return {name: np.array(value, dtype=float) for name, value in zip(OUTPUT_SIZES, values)}

    def _sample(self, time, offsets, plan):
        """:meth:`sample`'s values in the order of ``OUTPUT_SIZES`` (the update's path): the five
        references as rows of a scratch array (one compiled call, valid until the next call), the
        rest as lists of Python floats (per coordinate, several times cheaper than numpy calls on
        tiny arrays), for ``offsets`` as a list of 3-lists; and the contact phase's index and its
        swing's moved ``(start, target)`` (None in double support), for the update's swing
        replanning."""
        t = float(time) - self._start_time_s
        swing = None
        plan = plan or self._plan
        trajectory = plan.trajectory
        vrp, dcm, dcm_dot, com, com_dot = trajectory.references_into(t, self._references)  # (rows: views)
        index = plan.contact_phase_index(t)
        phase, constant = plan.contact_schedule[index], self._phase_outputs[index]
        foot_refs, foot_targets, progress = constant["foot_refs"][:], constant["foot_targets"], 0.0
        if offsets is not None:  # the feet stand (or will land) where the step adjuster moved them
            foot_targets = foot_targets[:]
            for i, side in enumerate(SIDES):
                k = self._standing[index][side]
                if k >= 0:
                    for j, offset in enumerate(offsets[k]):
                        foot_refs[10 * i + j] += offset
                        foot_targets[4 * i + j] += offset
        if phase.swing_side is not None:
            elapsed = min(max(t - phase.start_s, 0.0), phase.duration_s)
            progress = elapsed / phase.duration_s
            swing = start, target = self._moved_swing(plan, index, offsets)
            p, v, a, yaw = swing_reference_floats(start, target, phase.duration_s, elapsed, self._swing)
            i = 10 * SIDES.index(phase.swing_side)
            foot_refs[i : i + 3], foot_refs[i + 3 : i + 6], foot_refs[i + 6 : i + 9], foot_refs[i + 9] = p, v, a, yaw
        yaw_left, yaw_right = foot_refs[9], foot_refs[19]
        mean_yaw = yaw_left + 0.5 * math.remainder(yaw_right - yaw_left, math.tau)
        values = (vrp, dcm, dcm_dot, com, com_dot, constant["contact_state"], foot_targets, foot_refs,
                  [0.0, 0.0, mean_yaw], [progress])
        return values, index, swing

    def _moved_swing(self, plan, index, offsets):
        """Start and target poses (lists) of the swing of contact phase ``index``, moved by ``offsets``."""
        phase = plan.contact_schedule[index]
        start, target = list(phase.swing_start.pose), list(phase.swing_target.pose)
        if offsets is not None:
            start_k, target_k = self._swing_indices[index]
            for pose, k in ((start, start_k), (target, target_k)):
                if k >= 0:
                    pose[:3] = [x + offset for x, offset in zip(pose, offsets[k])]
        return start, target

    def _update(self, context, discrete_state):
        # On the tick grid, so phase switches do not depend on how the clock's rounding accumulated.
        next_tick = (round(context.get_time() / self._period) + 1) * self._period
        offsets = None
        if self._offsets.HasValue(context):
            offsets = self._offsets.Eval(context).reshape(-1, 3)[: len(self._plan.footsteps)].tolist()
        plan = self._plan.retimed(self._durations.Eval(context)) if self._durations.HasValue(context) else self._plan
        stored = context.get_discrete_state(self._phase_state)
        rest = self._rest_id(next_tick, offsets is not None) if plan is self._plan else 0
        if rest and stored.GetAtIndex(1) == rest:  # at rest, and stored in this piece: nothing changes
            return
        values, index, swing = self._sample(next_tick, offsets, plan)
        if offsets is not None and swing is not None:  # (the swing computed once, by _sample)
            self._replan_swing(plan, next_tick - self._start_time_s, index, swing, values[_FOOT_REFS], discrete_state)
        same_phase = stored.GetAtIndex(0) == index
        if not same_phase or stored.GetAtIndex(1) != rest:
            discrete_state.set_value(self._phase_state, np.array([float(index), float(rest)]))
        if not same_phase:
            moving = range(len(values))
        elif offsets is not None:
            moving = _MOVING_WITH_OFFSETS
        else:
            moving = _MOVING_IN_DOUBLE_SUPPORT if swing is None else _MOVING_IN_SINGLE_SUPPORT
        # set_value: one call into Drake a group; from an array, as converting a list costs more.
        groups = self._state_groups
        for k in moving:
            value = values[k]
            discrete_state.set_value(groups[k], value if isinstance(value, np.ndarray) else np.array(value))

    def _replan_swing(self, plan, t, index, swing, foot_refs, discrete_state):
        """Moves the swing foot horizontally towards its (moving) target without a jump.

        Each tick, a quintic from the position, velocity and acceleration of the last tick to the
        current target at rest, at the end of the horizontal travel, is evaluated one tick on
        (:func:`~dcm_drake.method.swing.quintic_to_rest_at`). With a fixed target this reproduces the nominal smoothstep; a
        moved target bends the path with continuous position, velocity and acceleration. From
        ``2 period`` before the end of the travel on, the target is held.

        A swing hurried in the air (its touchdown moved earlier by step-timing adaptation) would
        jump to a later point of the nominal height profile, so from then on its height too follows
        such quintics, to the target height ``HURRIED_SETTLE_S`` before touchdown.
        """
        phase = plan.contact_schedule[index]
        start, target = swing  # (target is changed below: _sample's own copy)
        lift, travel_end = self._swing.travel_window(phase.duration_s)
        tau = t - phase.start_s  # local time of the tick computed now
        tau_prev = tau - self._period
        previous = discrete_state.get_value(self._swing_state).tolist()
        rest = [0.0, 0.0]
        if tau_prev < lift:  # travel has not begun: it starts at rest on the start position
            p0, v0, a0, tau0 = start[:2], rest, rest, lift
        else:
            p0, v0, a0, tau0 = previous[0:2], previous[2:4], previous[4:6], tau_prev
            if travel_end - tau0 <= 2.0 * self._period:
                target[:2] = previous[6:8]  # held: the foot is (about to be) at rest over it
        if tau <= lift:
            p, v, a = start[:2], rest, rest
        elif tau >= travel_end:
            p, v, a = target[:2], rest, rest
        else:
            p, v, a = quintic_to_rest_at(p0, v0, a0, target[:2], travel_end - tau0, tau - tau0)
        i = 10 * SIDES.index(phase.swing_side)
        foot_refs[i : i + 2], foot_refs[i + 3 : i + 5], foot_refs[i + 6 : i + 8] = p, v, a
        began_with, hurried = (phase.end_s, 0.0) if tau_prev < 0.0 else (previous[11], previous[12])
        if phase.end_s != began_with:
            hurried = 1.0
        if hurried:
            z0, vz0, az0 = previous[8:11]
            remaining = phase.duration_s - HURRIED_SETTLE_S - tau_prev
            if remaining > 2.0 * self._period:
                z, vz, az = quintic_to_rest_at([z0], [vz0], [az0], [target[2]], remaining, self._period)
            else:
                z, vz, az = [target[2]], [0.0], [0.0]
            foot_refs[i + 2], foot_refs[i + 5], foot_refs[i + 8] = z[0], vz[0], az[0]
        vertical = [foot_refs[i + 2], foot_refs[i + 5], foot_refs[i + 8]]
        discrete_state.set_value(self._swing_state, np.array([*p, *v, *a, *target[:2], *vertical, began_with, hurried]))
