"""The StepAdjuster LeafSystem in isolation, and step adjustment in simulation."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from conftest import per_tick_change, worst_jump
from dcm_drake import plan_walk
from dcm_drake.method.step_adjustment import modifiable_footsteps
from dcm_drake.scenarios import load_scenario
from dcm_drake.simulation import simulate
from dcm_drake.systems.step_adjuster import StepAdjuster


def test_a_known_dcm_error_gives_the_expected_adjustment():
    plan = plan_walk(4, step_length=0.2)
    footsteps = modifiable_footsteps(plan)
    swing = footsteps[1]
    t = 0.5 * (swing.lift_off_s + swing.touchdown_s)
    error = np.array([0.01, 0.02, 0.005])
    builder = DiagramBuilder()
    adjuster = builder.AddSystem(StepAdjuster(plan))
    dcm = builder.AddSystem(ConstantVectorSource(plan.trajectory.dcm(t) + error))
    builder.Connect(dcm.get_output_port(), adjuster.GetInputPort("dcm"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    # start the adjuster already at footstep 1 (footstep 0 landed where planned)
    adjuster_context = adjuster.GetMyMutableContextFromRoot(context)
    adjuster_context.get_mutable_discrete_state(2).SetFromVector([1.0])
    context.SetTime(t)
    simulator.Initialize()
    simulator.AdvanceTo(t + 1e-4)  # one update, at t
    dv = adjuster.GetOutputPort("dv_adj").Eval(adjuster_context)
    # (32): dv = A_adj xi_err = xi_err / s, horizontal only on flat ground
    np.testing.assert_allclose(dv, [error[0] / swing.s, error[1] / swing.s, 0.0], atol=1e-9)
    offsets = adjuster.GetOutputPort("footstep_offsets").Eval(adjuster_context).reshape(-1, 3)
    np.testing.assert_allclose(offsets[1], dv)
    np.testing.assert_allclose(offsets[[0, 2, 3]], 0.0)
    d_phi = adjuster.GetOutputPort("d_phi").Eval(adjuster_context).reshape(3, 3)
    assert 0.0 < d_phi[0, 0] < 1.0 and d_phi[2, 2] == 0.0
    with pytest.raises(ValueError, match="period"):
        StepAdjuster(plan, period=0.0)
    with pytest.raises(ValueError, match="needs k_xi"):
        StepAdjuster(plan, blend_s=0.05)
    with pytest.raises(ValueError, match="blend_s"):
        StepAdjuster(plan, blend_s=-1.0, k_xi=3.0)


def test_an_error_beyond_two_steps_hurries_the_timing():
    """With step-timing adaptation a DCM error towards the stance side, which no footstep can take
    at the nominal timing, shortens the swing under way and the next ones; the phase durations are
    discrete state and an output (for the planner). The hurried reference differs, but the
    hand-over gives the commanded VRP of (41) the fixed timing's value at that tick."""
    from dcm_drake.method.step_adjustment import StepTiming, shortened_durations
    from dcm_drake.method.tracking import dcm_tracking_law

    plan = plan_walk(4, step_length=0.2)
    swing = modifiable_footsteps(plan)[1]  # a left swing: its stance foot is on the right
    t = swing.lift_off_s + 0.2
    dcm = plan.trajectory.dcm(t) + [0.0, -0.07, 0.0]
    k_xi, timing = 3.0, StepTiming()

    def one_update(step_timing):
        builder = DiagramBuilder()
        adjuster = builder.AddSystem(StepAdjuster(plan, timing=step_timing, blend_s=0.05, k_xi=k_xi))
        source = builder.AddSystem(ConstantVectorSource(dcm))
        builder.Connect(source.get_output_port(), adjuster.GetInputPort("dcm"))
        simulator = Simulator(builder.Build())
        context = adjuster.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        context.get_mutable_discrete_state(2).SetFromVector([1.0])  # footstep 1 is modifiable
        simulator.get_mutable_context().SetTime(t - 5e-4)
        simulator.Initialize()
        simulator.AdvanceTo(t + 5e-4)  # one update, at t
        outputs = {name: adjuster.GetOutputPort(name).Eval(context).copy()
                   for name in ("vrp_adj", "dcm_adj", "phase_durations")}
        return outputs, adjuster.plan_in(context)

    hurried, hurried_plan = one_update(timing)
    fixed, fixed_plan = one_update(None)
    np.testing.assert_allclose(hurried["phase_durations"],
                               shortened_durations(plan.trajectory.durations, 1, t, 1.0, timing), atol=1e-12)
    np.testing.assert_allclose(fixed["phase_durations"], plan.trajectory.durations)
    assert hurried_plan.contact_schedule[3].end_s == pytest.approx(t + timing.min_remaining_swing_s)
    assert fixed_plan.contact_schedule[3].end_s == pytest.approx(swing.touchdown_s)
    command = lambda refs: dcm_tracking_law(refs["vrp_adj"], refs["dcm_adj"], dcm, k_xi, plan.b)  # noqa: E731
    assert np.linalg.norm(hurried["dcm_adj"] - fixed["dcm_adj"]) > 0.01
    # the hand-over: the fixed timing's command, up to its one tick of motion (the update stores t + 1 ms)
    assert np.linalg.norm(command(hurried) - command(fixed)) < 5e-3


@pytest.fixture(scope="module")
def lateral_push():
    return simulate_with_and_without("walk_push_lateral", lambda scenario, on: setattr(scenario, "step_adjustment", on))


def simulate_with_and_without(name, switch):
    """``{True: result, False: result}`` of scenario ``name`` with ``switch(scenario, on)`` applied."""
    runs = {}
    for on in (True, False):
        scenario = load_scenario(name)
        switch(scenario, on)
        runs[on] = simulate(scenario)
    return runs


def pushed_swing(result) -> int:
    """Index in the contact schedule of the swing under way when the (first) push began."""
    push, start = result.scenario.pushes[0], result.scenario.walking.start_s
    return next(i for i, p in enumerate(result.plan.contact_schedule)
                if p.swing_side and start + p.start_s <= push.start_s < start + p.end_s)


def test_the_lateral_push_topples_the_robot_without_step_adjustment_only(lateral_push):
    assert lateral_push[False].fell
    result = lateral_push[True]
    assert not result.fell, result.summary()
    # the footstep that was swinging when pushed (+y) landed further out to the left
    swing = result.plan.contact_schedule[pushed_swing(result)]
    sample = int(np.searchsorted(result.times, result.scenario.walking.start_s + swing.end_s + 0.05))
    landed = result.sole_positions(swing.swing_side, slice(sample, sample + 1))[0]
    assert landed[1] - swing.swing_target.position[1] > 0.05
    assert result.stance_slip() < 5e-3


def after_the_push(result):
    push = result.scenario.pushes[0]
    return (result.times[1:] > push.start_s + push.duration_s + 0.002) & (result.times[1:] < push.start_s + 1.5)


def test_the_adapted_references_stay_continuous_through_the_adjustment(lateral_push):
    """The adapted VRP and DCM references (what (41) tracks) have no jump through the adjustment,
    the touchdown and the hand-over to the next footstep: no per-tick change stands out of its
    neighbourhood (the nominal double-support transfer itself moves the VRP ~3 mm a tick)."""
    result = lateral_push[True]
    window = np.r_[False, after_the_push(result)]
    for name in ("vrp_adj", "dcm_adj"):
        assert worst_jump(result.logs[name], window, 1e-5) < 4.0, name


def test_the_commanded_vrp_stays_continuous_through_the_adjustment(lateral_push):
    """No jump beyond one tick of smooth motion: through the adjustment, the touchdown of the moved
    foot and the next step, the commanded VRP (which also feeds back the measured DCM) never moves
    more in a tick than the smooth adapted reference does at its fastest (in the double support
    after the moved step, ~4 mm a tick). A foot that lands late in its travel, or with a sideways
    impact, fails this: without ``swing_land_s`` the touchdown stepped it by 18 mm. Horizontal:
    the vertical part is the CoM-height feedback, which the vertical observer (on by default since
    the robustness work) moves at touchdown impacts; with it the 3-D change was 4.59 mm against
    4.27 mm without, the horizontal one 3.91 mm in both."""
    result = lateral_push[True]
    window = after_the_push(result)
    commanded = per_tick_change(result.logs["vrp_cmd"][:, :2])[window]
    reference = per_tick_change(result.logs["vrp_adj"][:, :2])[window]
    assert commanded.max() <= 1.1 * reference.max(), (commanded.max(), reference.max())


@pytest.fixture(scope="module")
def inward_push():
    """walk_push_inward (24 N s towards the stance side, early in a left swing), with the paper's
    fixed timing and with step-timing adaptation."""
    return simulate_with_and_without("walk_push_inward",
                                     lambda scenario, on: setattr(scenario.step_adjuster.timing, "enabled", on))


def test_a_push_towards_the_stance_side_needs_step_timing_adaptation(inward_push):
    assert inward_push[False].fell
    result = inward_push[True]
    assert not result.fell, result.summary()
    nominal = load_scenario("walk_push_inward").walking
    durations = result.plan.trajectory.durations
    swing = pushed_swing(result)
    phase = swing + 1  # trajectory phases: init-a, init-b, then the contact schedule's after its first
    assert durations[phase] < 0.6 * nominal.single_support_s  # the pushed swing landed early ...
    assert durations[phase + 1] < nominal.double_support_s  # ... and the next swing began soon after
    assert durations[phase + 2] < 0.5 * nominal.single_support_s
    # the next footstep, the right foot, stepped out far to the right of its planned place
    right = result.plan.contact_schedule[swing + 2]
    assert right.swing_side == "right"
    sample = int(np.searchsorted(result.times, nominal.start_s + right.end_s + 0.05))
    landed = result.sole_positions("right", slice(sample, sample + 1))[0]
    assert landed[1] < right.swing_target.position[1] - 0.15
    assert max(result.landing_errors()) < 0.05


def test_the_handover_keeps_the_commanded_vrp_through_a_new_timing(inward_push):
    """At each new timing the adapted references jump (the DCM reference is planned anew), but the
    part of the commanded VRP they make, ``v_adj - (I + K_xi b) xi_adj`` in (41), moves no more
    in that tick than in the ticks around it (without the hand-over it jumps by ~0.1 m)."""
    result = inward_push[True]
    k_xi, b = np.asarray(result.scenario.controller.k_xi, dtype=float), result.scenario.controller.b
    part = per_tick_change(result.logs["vrp_adj"] - (1.0 + k_xi * b) * result.logs["dcm_adj"])
    changes = np.flatnonzero(np.any(np.diff(result.logs["phase_durations"], axis=0) != 0.0, axis=1))
    assert changes.size >= 1
    for tick in changes:
        neighbourhood = np.r_[part[tick - 10 : tick - 1], part[tick + 2 : tick + 11]]
        assert part[tick - 1 : tick + 2].max() <= 1.1 * neighbourhood.max(), result.times[tick + 1]
