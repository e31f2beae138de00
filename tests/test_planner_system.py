"""The DcmPlanner LeafSystem in isolation: constructed, simulated, compared with the pure plan."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from dcm_drake import DcmPlanner, plan_walk

PORTS = {
    "vrp_ref": 3,
    "dcm_ref": 3,
    "dcm_ref_dot": 3,
    "com_ref": 3,
    "com_ref_dot": 3,
    "contact_state": 2,
    "foot_targets": 8,
    "foot_refs": 20,
    "torso_rpy_ref": 3,
    "swing_progress": 1,
}


@pytest.fixture(scope="module")
def plan():
    return plan_walk(3, step_length=0.25)


def test_ports_and_periodic_update(plan):
    planner = DcmPlanner(plan)
    for name, size in PORTS.items():
        assert planner.GetOutputPort(name).size() == size
    assert planner.num_input_ports() == 2  # footstep_offsets, phase_durations: optional (from the step adjuster)
    assert planner.GetInputPort("phase_durations").size() == plan.trajectory.n_phases
    assert planner.GetInputPort("footstep_offsets").size() == 3 * len(plan.footsteps)
    assert planner.GetUniquePeriodicDiscreteUpdateAttribute().period_sec() == pytest.approx(1e-3)


def test_logged_outputs_match_the_pure_plan(plan):
    start = 0.5
    builder = DiagramBuilder()
    planner = builder.AddSystem(DcmPlanner(plan, start_time_s=start))
    loggers = {name: LogVectorOutput(planner.GetOutputPort(name), builder, 1e-3) for name in ("dcm_ref", "vrp_ref", "com_ref", "contact_state")}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(start + 2.5)
    context = simulator.get_context()
    log = loggers["dcm_ref"].FindLog(context)
    times = log.sample_times()
    assert times.size > 2000
    # No tick of delay: the sample logged at t is the plan at t.
    t_plan = times - start
    np.testing.assert_allclose(log.data().T, plan.trajectory.dcm(t_plan), atol=1e-12)
    np.testing.assert_allclose(loggers["vrp_ref"].FindLog(context).data().T, plan.trajectory.vrp(t_plan), atol=1e-12)
    np.testing.assert_allclose(loggers["com_ref"].FindLog(context).data().T, plan.trajectory.com(t_plan), atol=1e-12)
    contact = loggers["contact_state"].FindLog(context).data().T
    expected = [[plan.contact_phase_at(t).in_contact(s) for s in ("left", "right")] for t in t_plan]
    switches = np.array([p.start_s for p in plan.contact_schedule])
    on_a_switch = np.min(np.abs(t_plan[:, None] - switches[None, :]), axis=1) < 1e-9  # ambiguous by rounding
    np.testing.assert_array_equal(contact[~on_a_switch], np.array(expected, dtype=float)[~on_a_switch])
    assert contact.min() == 0.0  # a foot did swing in this window


def test_sample_and_state_agree_in_a_bare_context(plan):
    planner = DcmPlanner(plan)
    simulator = Simulator(planner)
    simulator.AdvanceTo(1.3005)
    context = simulator.get_context()
    expected = planner.sample(1.301)  # the update at t = 1.300 stored the plan for the next tick
    for name in PORTS:
        np.testing.assert_allclose(planner.GetOutputPort(name).Eval(context), expected[name], atol=1e-12)
    # during the first single support the right foot swings towards its first footstep
    assert expected["contact_state"].tolist() == [1.0, 0.0]
    np.testing.assert_allclose(expected["foot_targets"][4:7], plan.footsteps[0].position)
    assert 0.0 < expected["swing_progress"][0] < 1.0
    # the swinging right foot is in the air, on its way; the left stands still where it started
    right_ref = expected["foot_refs"][10:20]
    assert right_ref[2] > 0.01 and np.linalg.norm(right_ref[3:6]) > 0.0
    np.testing.assert_allclose(expected["foot_refs"][:3], plan.initial_feet["left"].position)
    np.testing.assert_allclose(expected["foot_refs"][3:9], 0.0)


def _standing_plan(plan):
    """A standing plan at rest, bit for bit, through its one phase too (at some VRP heights its CoM
    constant rounds to 1e-16 instead of 0: then that phase is rightly not at rest)."""
    from dcm_drake.diagram import standing_plan

    standing = standing_plan(plan.initial_feet, dz_vrp=0.9)
    assert standing.trajectory.pieces_at_rest == (True, True, True)
    return standing


@pytest.mark.parametrize("moved, standing", [(False, False), (True, False), (False, True)])
def test_every_stored_output_is_the_sample_at_the_next_tick(plan, moved, standing):
    """Within a contact phase the update rewrites only what changes (the rest stays in the
    context), and through a piece of the plan at rest (before the start; a standing plan and after
    its end) nothing: at every tick of a walk or a stand, through every phase switch, each output
    is still exactly what sample() gives -- also with moved footsteps (but for the swing, which is
    then replanned from the last tick's)."""
    plan = _standing_plan(plan) if standing else plan
    planner = DcmPlanner(plan, start_time_s=0.2)
    simulator = Simulator(planner)
    context = simulator.get_context()
    offsets = np.zeros((len(plan.footsteps), 3))
    if moved:
        offsets[1] = [0.03, -0.02, 0.0]
        planner.GetInputPort("footstep_offsets").FixValue(context, offsets.ravel())
    names = [name for name in PORTS if not (moved and name in ("foot_refs", "torso_rpy_ref"))]
    ports = [planner.GetOutputPort(name) for name in names]
    phases_seen = set()
    n_ticks = int((plan.trajectory.duration + 0.5) / 1e-3)
    for k in range(n_ticks):
        if moved and k == n_ticks // 3:  # the footsteps move again, in the middle of a phase
            offsets[:] = [-0.02, 0.04, 0.0]
            planner.GetInputPort("footstep_offsets").FixValue(context, offsets.ravel())
        simulator.AdvanceTo((k + 0.5) * 1e-3)
        expected = planner.sample((k + 1) * 1e-3, offsets if moved else None)
        for name, port in zip(names, ports):
            assert port.Eval(context).tobytes() == expected[name].tobytes(), f"{name} at tick {k}"  # (signs of 0 too)
        phases_seen.add(plan.contact_phase_index((k + 1) * 1e-3 - 0.2))
    assert len(phases_seen) == len(plan.contact_schedule)


def test_through_a_piece_at_rest_the_update_writes_nothing(plan):
    """A standing plan is at rest before, through and after its one phase: there the update leaves
    the context's outputs as they are (what a changed value in the context shows), also with
    footsteps connected (no foot stands on one), and it writes them again where a piece begins."""
    planner = DcmPlanner(_standing_plan(plan), start_time_s=0.2)
    simulator = Simulator(planner)
    context = simulator.get_mutable_context()
    simulator.AdvanceTo(0.1)
    vrp = planner.GetOutputPort("vrp_ref").Eval(context)
    state = context.get_mutable_discrete_state(0)  # (the first group: vrp_ref's)
    np.testing.assert_array_equal(state.value(), vrp)
    state.SetFromVector(vrp + 1.0)  # not what the plan gives: stays through the piece
    simulator.AdvanceTo(0.15)
    np.testing.assert_array_equal(planner.GetOutputPort("vrp_ref").Eval(context), vrp + 1.0)
    simulator.AdvanceTo(0.25)  # the plan's phase began at 0.2: written again
    np.testing.assert_array_equal(planner.GetOutputPort("vrp_ref").Eval(context), vrp)
    state.SetFromVector(vrp + 1.0)
    planner.GetInputPort("footstep_offsets").FixValue(context, np.zeros(planner.GetInputPort("footstep_offsets").size()))
    simulator.AdvanceTo(1.1)
    np.testing.assert_array_equal(planner.GetOutputPort("vrp_ref").Eval(context), vrp + 1.0)
    simulator.AdvanceTo(1.25)  # the plan ended at 1.2: written again
    np.testing.assert_array_equal(planner.GetOutputPort("vrp_ref").Eval(context), vrp)


def test_moved_footsteps_are_written_where_a_foot_stands_on_one():
    """Which pieces at rest the update skips: those in double support (not in single support); with
    footsteps connected, only those where no foot stands on a footstep (the offsets move the
    others' foot targets). (A walk whose every piece is declared at rest, for the bookkeeping.)"""
    plan = plan_walk(3, step_length=0.25)
    trajectory = plan.trajectory
    trajectory.__dict__["pieces_at_rest"] = (True,) * (trajectory.n_phases + 2)  # (cached_property)
    planner = DcmPlanner(plan)
    starts = trajectory.phase_start_times
    for piece in range(trajectory.n_phases + 2):
        t = -1.0 if piece == 0 else (starts[-1] + 1.0 if piece > trajectory.n_phases else starts[piece - 1] + 1e-6)
        phase = plan.contact_phase_at(t)
        on_footsteps = any(k >= 0 for k in planner._standing[plan.contact_phase_index(t)].values())
        assert planner._rest_ids[piece] == (0 if phase.swing_side else piece + 1), piece
        assert planner._rest_ids_moved[piece] == (0 if phase.swing_side or on_footsteps else piece + 1), piece
    assert planner._rest_ids_moved[-1] == 0 and planner._rest_ids[-1] != 0  # (the end: on the last footsteps)


@pytest.mark.parametrize("kwargs", [{"period": 0.0}, {"period": float("nan")}, {"start_time_s": float("inf")}])
def test_bad_arguments_raise(plan, kwargs):
    with pytest.raises(ValueError):
        DcmPlanner(plan, **kwargs)


@pytest.mark.parametrize("land_s", [0.0, 0.1])
def test_moving_a_footstep_mid_swing_keeps_the_swing_smooth(plan, land_s):
    """A footstep offset that jumps mid-swing bends the swing-foot path: continuous position,
    velocity and acceleration, and the foot lands on the moved target. Zero offsets change nothing.
    With ``land_s`` the foot is over the moved target, at rest horizontally, that long before it lands."""
    from pydrake.systems.primitives import ConstantVectorSource

    from dcm_drake.method.swing import SwingParams

    params = SwingParams(land_s=land_s)

    swing = [p for p in plan.contact_schedule if p.swing_side][1]  # footstep 1, the left foot
    t_jump = swing.start_s + 0.4 * swing.duration_s
    runs = {}
    for label, offset in (("zero", 0.0), ("moved", 0.05)):
        builder = DiagramBuilder()
        planner = builder.AddSystem(DcmPlanner(plan, params))
        offsets = np.zeros(3 * len(plan.footsteps))
        source = builder.AddSystem(ConstantVectorSource(offsets))
        builder.Connect(source.get_output_port(), planner.GetInputPort("footstep_offsets"))
        logger = LogVectorOutput(planner.GetOutputPort("foot_refs"), builder, 1e-3)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.AdvanceTo(t_jump)
        moved = offsets.copy()
        moved[3 * 1 + 1] = offset  # footstep 1 moves 5 cm to the left, all at once
        source.get_mutable_source_value(source.GetMyContextFromRoot(simulator.get_mutable_context())).set_value(moved)
        simulator.AdvanceTo(swing.end_s + 0.2)
        log = logger.FindLog(simulator.get_context())
        runs[label] = (log.sample_times(), log.data().T[:, :10])  # the left foot's refs
    times, zero = runs["zero"]
    nominal = np.array([planner_sample for planner_sample in (DcmPlanner(plan, params).sample(t)["foot_refs"][:10] for t in times)])
    np.testing.assert_allclose(zero, nominal, atol=1e-9)
    _, moved = runs["moved"]
    p, v, a = moved[:, 0:3], moved[:, 3:6], moved[:, 6:9]
    dt = 1e-3
    assert np.abs(np.diff(p, axis=0)).max() < 2.0 * np.abs(v).max() * dt + 1e-9  # no position jump
    np.testing.assert_allclose(np.diff(p, axis=0) / dt, 0.5 * (v[1:] + v[:-1]), atol=5e-3)  # v is p's rate
    assert np.abs(np.diff(a, axis=0)).max() < 0.5  # m/s^2 per tick: no acceleration jump
    landed = times > swing.end_s
    np.testing.assert_allclose(p[landed, 1], plan.footsteps[1].position[1] + 0.05, atol=1e-9)
    landing = (times > swing.end_s - land_s + 2e-3) & (times <= swing.end_s)
    np.testing.assert_allclose(p[landing, 1], plan.footsteps[1].position[1] + 0.05, atol=1e-9)
    np.testing.assert_allclose(v[landing, :2], 0.0, atol=1e-9)


def test_a_swing_hurried_in_the_air_comes_down_smoothly_and_on_time(plan):
    """The step adjuster's ``phase_durations`` shorten the swing under way: the contact schedule
    follows the new timing, and the height leaves the nominal profile without a jump, reaching the
    ground ``HURRIED_SETTLE_S`` before the new touchdown."""
    from pydrake.systems.primitives import ConstantVectorSource

    from dcm_drake.method.step_adjustment import StepTiming, shortened_durations
    from dcm_drake.method.walking_plan import retimed
    from dcm_drake.systems.planner import HURRIED_SETTLE_S

    swing = [p for p in plan.contact_schedule if p.swing_side][1]  # footstep 1, the left foot
    t_hurry = swing.start_s + 0.25 * swing.duration_s
    durations = shortened_durations(plan.trajectory.durations, 1, t_hurry, 1.0, StepTiming())
    fast = retimed(plan, durations)
    fast_swing = fast.contact_schedule[plan.contact_schedule.index(swing)]
    assert fast_swing.end_s == pytest.approx(t_hurry + StepTiming().min_remaining_swing_s)

    builder = DiagramBuilder()
    planner = builder.AddSystem(DcmPlanner(plan))
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(3 * len(plan.footsteps)))).get_output_port(),
                    planner.GetInputPort("footstep_offsets"))
    timing = builder.AddSystem(ConstantVectorSource(plan.trajectory.durations))
    builder.Connect(timing.get_output_port(), planner.GetInputPort("phase_durations"))
    refs = LogVectorOutput(planner.GetOutputPort("foot_refs"), builder, 1e-3)
    contact = LogVectorOutput(planner.GetOutputPort("contact_state"), builder, 1e-3)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(t_hurry)
    timing.get_mutable_source_value(timing.GetMyContextFromRoot(simulator.get_mutable_context())).set_value(durations)
    simulator.AdvanceTo(fast_swing.end_s + 0.3)
    times = refs.FindLog(simulator.get_context()).sample_times()
    left = refs.FindLog(simulator.get_context()).data().T[:, :10]
    in_contact = contact.FindLog(simulator.get_context()).data().T[:, 0]
    # the contact schedule of the new timing: the left foot lands at the new touchdown
    np.testing.assert_array_equal(in_contact[(times > swing.start_s + 2e-3) & (times < fast_swing.end_s - 2e-3)], 0.0)
    np.testing.assert_array_equal(in_contact[times > fast_swing.end_s + 2e-3], 1.0)
    z, vz, az = left[:, 2], left[:, 5], left[:, 8]
    dt = 1e-3
    assert np.abs(np.diff(z)).max() < 2.0 * np.abs(vz).max() * dt  # no height jump
    np.testing.assert_allclose(np.diff(z) / dt, 0.5 * (vz[1:] + vz[:-1]), atol=5e-3)  # vz is z's rate
    assert np.abs(np.diff(az)).max() < 2.0  # m/s^2 per tick (the descent takes 0.12 s)
    down = times >= fast_swing.end_s - HURRIED_SETTLE_S + 2e-3
    np.testing.assert_allclose(z[down], plan.footsteps[1].position[2], atol=1e-9)
    before = times < t_hurry
    nominal = np.array([DcmPlanner(plan).sample(t)["foot_refs"][2] for t in times[before]])
    np.testing.assert_allclose(z[before], nominal, atol=1e-12)
