"""One evaluation of the model per measured state (MeasuredKinematics)."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

import dcm_drake
from dcm_drake.robot import build_plant, standing_positions
from dcm_drake.systems.centroidal import CentroidalStateEstimator, MeasuredKinematics


@pytest.fixture(scope="module")
def plant_and_state():
    plant, _, instance = build_plant(DiagramBuilder())
    q0 = standing_positions(plant, instance)
    v = np.random.default_rng(1).normal(scale=0.2, size=plant.num_velocities())
    return plant, np.concatenate([q0, v])


def _fresh_com(plant, x):
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, x)
    return (plant.CalcCenterOfMassPositionInWorld(context),
            plant.CalcCenterOfMassTranslationalVelocityInWorld(context))


def test_measured_kinematics_match_a_fresh_context_and_follow_the_state(plant_and_state):
    """The CoM and its velocity are Drake's (to rounding: the controller's own model computes them)."""
    plant, x = plant_and_state
    kinematics = MeasuredKinematics(plant)
    for state in (x, x + 0.01, x):  # a new state, then back: always the state asked for
        com, com_velocity = _fresh_com(plant, state)
        np.testing.assert_allclose(kinematics.com(state), com, rtol=0, atol=1e-14)
        np.testing.assert_allclose(kinematics.com_velocity(state), com_velocity, rtol=0, atol=1e-14)
    first = kinematics.com(x)
    assert kinematics.com(x.copy()) is first  # same bytes: not computed again
    with pytest.raises(ValueError):
        first[0] = 1.0  # shared with every caller: read-only


def test_systems_refuse_kinematics_of_another_plant(plant_and_state):
    plant, _ = plant_and_state
    other, _, _ = build_plant(DiagramBuilder())
    with pytest.raises(ValueError, match="same plant"):
        CentroidalStateEstimator(plant, 0.3, MeasuredKinematics(other))


def test_walking_diagram_evaluates_the_model_once_per_state():
    """The estimator and the whole-body controller share one MeasuredKinematics: after a tick,
    the controller's queries and the estimator's three ports evaluate the model once. The model they
    query is the controller's own, not the simulated plant."""
    diagram = dcm_drake.build_walking_diagram(dcm_drake.load_scenario("stand"))
    estimator = diagram.GetSubsystemByName("estimator")
    controller = diagram.GetSubsystemByName("whole_body_controller")
    assert estimator._kinematics is controller._kinematics
    kinematics, plant = estimator._kinematics, estimator._kinematics.plant
    assert plant is not diagram.GetSubsystemByName("plant") and plant is controller._plant
    calls = []
    state = kinematics._state
    original = state.evaluate

    def counting(tree, x):  # counts the evaluations of the shared model
        calls.append(1)
        return original(tree, x)

    state.evaluate = counting
    context = diagram.CreateDefaultContext()
    diagram.ForcedPublish(context)
    controller.EvalUniquePeriodicDiscreteUpdate(controller.GetMyContextFromRoot(context))
    for name in ("com", "com_velocity", "dcm"):
        diagram.GetOutputPort(name).Eval(context)
    assert len(calls) == 1


def test_controller_force_demand_is_the_observer_formula():
    """The controller's per-tick F_des (constants folded once) is compensated_contact_force."""
    from dcm_drake.method.observer import compensated_contact_force
    from dcm_drake.systems.whole_body_controller import WholeBodyController

    plant, _, _ = build_plant(DiagramBuilder())
    controller = WholeBodyController(plant)
    rng = np.random.default_rng(2)
    for perturbation in (None, rng.normal(size=3)):
        com, vrp = rng.normal(size=3), rng.normal(size=3)
        expected = compensated_contact_force(com, vrp, np.zeros(3) if perturbation is None else perturbation,
                                             controller.mass, controller.params.b, 9.81)
        np.testing.assert_allclose(controller.desired_contact_force(com, vrp, perturbation), expected, rtol=1e-14)
