"""The walking diagram's structure and its small systems in isolation."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

import dcm_drake
from dcm_drake.robot import build_plant, standing_positions
from dcm_drake.scenarios import Push, Scenario, resolve_for_robot
from dcm_drake.systems.centroidal import CentroidalStateEstimator
from dcm_drake.systems.dcm_tracking import DcmTrackingController
from dcm_drake.systems.pushes import ExternalPushes

B = 0.31


@pytest.fixture(scope="module")
def plant_and_q0():
    plant, _, instance = build_plant(DiagramBuilder())
    return plant, standing_positions(plant, instance)


def test_diagram_names_and_ports():
    diagram = dcm_drake.build_walking_diagram(dcm_drake.load_scenario("stand"))
    for name in ("plant", "planner", "whole_body_controller", "estimator", "dcm_tracking", "pushes"):
        assert diagram.HasSubsystemNamed(name), name
    for name, size in (("plant_state", None), ("com", 3), ("dcm", 3), ("dcm_ref", 3), ("vrp_ref", 3), ("vrp_cmd", 3)):
        port = diagram.GetOutputPort(name)
        assert size is None or port.size() == size
    plant = diagram.GetSubsystemByName("plant")
    assert plant.time_step() == pytest.approx(1e-3)
    assert diagram.GetSubsystemByName("whole_body_controller").GetUniquePeriodicDiscreteUpdateAttribute().period_sec() == pytest.approx(1e-3)


def test_estimator_matches_the_definitions(plant_and_q0):
    plant, q0 = plant_and_q0
    estimator = CentroidalStateEstimator(plant, B)
    context = estimator.CreateDefaultContext()
    v = np.zeros(plant.num_velocities())
    v[3:6] = [0.2, -0.1, 0.05]  # floating base linear velocity (after the angular part)
    estimator.GetInputPort("plant_state").FixValue(context, np.concatenate([q0, v]))
    com = estimator.GetOutputPort("com").Eval(context)
    com_velocity = estimator.GetOutputPort("com_velocity").Eval(context)
    # a pure base translation moves every body, hence the CoM, with the base velocity
    np.testing.assert_allclose(com_velocity, [0.2, -0.1, 0.05], atol=1e-12)
    np.testing.assert_allclose(estimator.GetOutputPort("dcm").Eval(context), com + B * com_velocity)
    np.testing.assert_allclose(estimator.GetOutputPort("linear_momentum").Eval(context), estimator.mass * com_velocity)
    assert 0.90 < com[2] < 0.95
    with pytest.raises(ValueError, match="positive"):
        CentroidalStateEstimator(plant, -1.0)


def test_tracking_law_system():
    system = DcmTrackingController(B, [2.0, 3.0, 4.0])
    context = system.CreateDefaultContext()
    system.GetInputPort("dcm_ref").FixValue(context, [0.1, 0.0, 0.9])
    system.GetInputPort("vrp_ref").FixValue(context, [0.0, 0.0, 0.9])
    system.GetInputPort("dcm").FixValue(context, [0.12, -0.01, 0.9])
    expected = np.array([0.0, 0.0, 0.9]) + (1 + np.array([2.0, 3.0, 4.0]) * B) * np.array([0.02, -0.01, 0.0])
    np.testing.assert_allclose(system.GetOutputPort("vrp_cmd").Eval(context), expected)


def test_pushes_ramp_and_apply_at_the_body(plant_and_q0):
    plant, q0 = plant_and_q0
    push = Push(body="pelvis", start_s=1.0, duration_s=1.0, force_N=[10.0, -20.0, 0.0], ramp_s=0.25)
    system = ExternalPushes(plant, [push])
    context = system.CreateDefaultContext()
    system.GetInputPort("plant_state").FixValue(context, np.concatenate([q0, np.zeros(plant.num_velocities())]))
    for t, scale in ((0.9, 0.0), (1.125, 0.5), (1.5, 1.0), (1.875, 0.5), (2.1, 0.0)):
        context.SetTime(t)
        np.testing.assert_allclose(system.GetOutputPort("total_force").Eval(context), scale * np.array([10.0, -20.0, 0.0]))
        (applied,) = system.GetOutputPort("spatial_forces").Eval(context)
        assert applied.body_index == plant.GetBodyByName("pelvis").index()
        np.testing.assert_allclose(applied.F_Bq_W.translational(), scale * np.array([10.0, -20.0, 0.0]))
    with pytest.raises(ValueError, match="unknown body"):
        ExternalPushes(plant, [Push(body="tail")])
    with pytest.raises(ValueError, match="ramp_s"):
        Scenario(pushes=[Push(duration_s=0.1, ramp_s=0.1)]).validate()


def test_pushes_follow_the_applied_force_and_edited_pushes(plant_and_q0):
    # The system sets a body's spatial force only when it changed: each evaluation must still give
    # the forces of now, also when they change back, or a push is edited after the system was made.
    plant, _ = plant_and_q0
    push = Push(body="pelvis", start_s=1.0, duration_s=1.0, force_N=[10.0, -20.0, 0.0])
    system = ExternalPushes(plant, [push], applied_body="pelvis")
    context = system.CreateDefaultContext()
    port = system.GetOutputPort("spatial_forces")
    for t, applied, force_N in ((0.5, [1.0, 2.0, 3.0], [10.0, -20.0, 0.0]), (1.5, [1.0, 2.0, 3.0], [10.0, -20.0, 0.0]),
                                (1.6, [0.0, 0.0, 0.0], [10.0, -20.0, 0.0]), (1.7, [1.0, 2.0, 3.0], [5.0, 0.0, 0.0]),
                                (2.5, [1.0, 2.0, 3.0], [5.0, 0.0, 0.0])):
        push.force_N = force_N
        context.SetTime(t)
        system.GetInputPort("applied_force").FixValue(context, applied)
        pushed, extra = port.Eval(context)
        np.testing.assert_array_equal(pushed.F_Bq_W.translational(), push.scale(t) * np.array(force_N))
        np.testing.assert_array_equal(extra.F_Bq_W.translational(), applied)
        np.testing.assert_array_equal(system.forces_at(t)[0], push.scale(t) * np.array(force_N))


def test_default_vrp_height_is_the_models_standing_com_height(plant_and_q0):
    plant, q0 = plant_and_q0
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    com_height = plant.CalcCenterOfMassPositionInWorld(context)[2]
    assert resolve_for_robot(Scenario()).controller.dz_vrp == pytest.approx(com_height, abs=1e-12)


def test_simulations_are_deterministic():
    """The same scenario twice (fresh diagrams, same process) gives bit-identical plant states."""
    from dcm_drake.simulation import simulate

    scenario = dcm_drake.load_scenario("walk_push_lateral")
    # through a step, the push and the step adjustment
    runs = [simulate(scenario, duration_s=5.2).logs["plant_state"] for _ in range(2)]
    np.testing.assert_array_equal(runs[0], runs[1])
