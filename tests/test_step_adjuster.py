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


@pytest.fixture(scope="module")
def lateral_push():
    runs = {}
    for adjust in (True, False):
        scenario = load_scenario("walk_push_lateral")
        scenario.step_adjustment = adjust
        runs[adjust] = simulate(scenario)
    return runs


def test_the_lateral_push_topples_the_robot_without_step_adjustment_only(lateral_push):
    assert lateral_push[False].fell
    result = lateral_push[True]
    assert not result.fell, result.summary()
    # the footstep that was swinging when pushed (+y) landed further out to the left
    push = result.scenario.pushes[0]
    start = result.scenario.walking.start_s
    swing = next(p for p in result.plan.contact_schedule if p.swing_side and start + p.start_s <= push.start_s < start + p.end_s)
    sample = int(np.searchsorted(result.times, start + swing.end_s + 0.05))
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
    impact, fails this: without ``swing_land_s`` the touchdown stepped it by 18 mm."""
    result = lateral_push[True]
    window = after_the_push(result)
    commanded = per_tick_change(result.logs["vrp_cmd"])[window]
    reference = per_tick_change(result.logs["vrp_adj"])[window]
    assert commanded.max() <= 1.1 * reference.max(), (commanded.max(), reference.max())
