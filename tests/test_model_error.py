"""The controller's own model, and a simulated robot that differs from it (``model_error``)."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from dcm_drake.diagram import build_walking_diagram
from dcm_drake.robot import build_controller_plant, build_robot_plant, upper_body_links
from dcm_drake.robots import ModelError
from dcm_drake.scenarios import ScenarioError, load_scenario


@pytest.fixture(scope="module")
def model():
    return build_controller_plant("humanoid")


def simulated(error):
    return build_robot_plant(DiagramBuilder(), "humanoid", model_error=error)


def mass_and_com(made, bodies=None):
    """Total mass and CoM at the standing pose of ``bodies`` (names; default all), summed by hand."""
    plant, context = made.plant, made.plant.CreateDefaultContext()
    names = bodies or [plant.get_body(i).name() for i in plant.GetBodyIndices(made.instance)]
    total, moment = 0.0, np.zeros(3)
    for name in names:
        body = plant.GetBodyByName(name, made.instance)
        m = body.get_mass(context)
        p = plant.EvalBodyPoseInWorld(context, body).multiply(body.CalcCenterOfMassInBodyFrame(context))
        total, moment = total + m, moment + m * p
    return total, moment / total


def test_the_controller_model_is_the_description_alone(model):
    plant = model.plant
    assert plant.is_finalized() and plant.time_step() == 0.0
    assert not plant.geometry_source_is_registered()
    sim = simulated(None)
    assert plant.num_multibody_states() == sim.plant.num_multibody_states()
    np.testing.assert_array_equal(model.q0, sim.q0)
    assert model.info.mass == sim.info.mass and model.info.com_height == sim.info.com_height


def test_upper_body_is_above_the_base_and_off_the_legs(model):
    upper = upper_body_links(model.plant, model.instance, model.info)
    assert set(upper) == {"torso", "head", "l_shoulder_link", "l_upper_arm", "l_forearm",
                          "r_shoulder_link", "r_upper_arm", "r_forearm"}


def test_mass_scale_scales_every_link_and_keeps_the_com(model):
    m0, c0 = mass_and_com(model)
    m1, c1 = mass_and_com(simulated(ModelError(mass_scale=0.9)))
    assert m1 == pytest.approx(0.9 * m0, rel=1e-12)
    np.testing.assert_allclose(c1, c0, atol=1e-12)
    sim = simulated(ModelError(mass_scale=1.1))
    torso = sim.plant.GetBodyByName("torso")
    inertia = torso.CalcSpatialInertiaInBodyFrame(sim.plant.CreateDefaultContext()).CalcRotationalInertia()
    nominal = model.plant.GetBodyByName("torso").CalcSpatialInertiaInBodyFrame(
        model.plant.CreateDefaultContext()).CalcRotationalInertia()
    np.testing.assert_allclose(inertia.CopyToFullMatrix3(), 1.1 * nominal.CopyToFullMatrix3(), rtol=1e-12)


def test_torso_com_offset_moves_the_upper_body_com_by_it(model):
    offset = np.array([0.03, -0.01, 0.02])
    upper = upper_body_links(model.plant, model.instance, model.info)
    sim = simulated(ModelError(torso_com_offset_m=list(offset)))
    m_upper, c_upper = mass_and_com(model, upper)
    np.testing.assert_allclose(mass_and_com(sim, upper)[1] - c_upper, offset, atol=1e-12)
    # The whole robot's CoM moves by the upper body's share of the mass; the legs stay.
    m, c = mass_and_com(model)
    np.testing.assert_allclose(mass_and_com(sim)[1] - c, m_upper / m * offset, atol=1e-12)
    legs = [b for b in ("l_thigh", "r_shank", "pelvis")]
    np.testing.assert_allclose(mass_and_com(sim, legs)[1], mass_and_com(model, legs)[1], atol=1e-12)


def test_link_mass_scale_names_a_link():
    m0 = simulated(None).info.mass
    sim = simulated(ModelError(link_mass_scale={"torso": 1.5}))
    assert sim.info.mass == pytest.approx(m0 + 0.5 * 21.0)
    with pytest.raises(ValueError, match="unknown link 'torsoo'; closest in the model: torso"):
        simulated(ModelError(link_mass_scale={"torsoo": 1.5}))


def test_the_diagram_simulates_the_erroneous_robot_and_controls_with_the_model():
    scenario = load_scenario("stand")
    scenario.model_error = ModelError(mass_scale=1.1)
    diagram = build_walking_diagram(scenario)
    plant, controller = diagram.GetSubsystemByName("plant"), diagram.GetSubsystemByName("whole_body_controller")
    true_mass = plant.CalcTotalMass(plant.CreateDefaultContext())
    assert true_mass == pytest.approx(1.1 * controller.mass, rel=1e-12)
    assert diagram.GetSubsystemByName("estimator").mass == controller.mass


@pytest.mark.parametrize("text, message", [
    ("model_error: {mass_scale: 0.0}", "model_error.mass_scale must be positive"),
    ("model_error: {torso_com_offset_m: [0.03, 0.0]}", "model_error.torso_com_offset_m must be 3 finite numbers"),
    ("model_error: {link_mass_scale: {torso: -1.0}}", "model_error.link_mass_scale\\['torso'\\] must be positive"),
    ("model_error: {link_mass_scale: [1.0]}", "model_error.link_mass_scale must be a mapping"),
    ("sensing: {latency_ticks: -2}", "sensing.latency_ticks must be a whole number >= 0"),
    ("sensing: {joint_position_noise_rad: -0.1}", "sensing.joint_position_noise_rad must be a finite number >= 0"),
    ("sensing: {latency: 2}", "unknown field 'latency' in section 'sensing'; did you mean 'latency_ticks'"),
])
def test_bad_model_error_and_sensing_fields_are_named(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)


def test_model_error_and_sensing_load_from_yaml(tmp_path):
    path = tmp_path / "robust.yaml"
    path.write_text("model_error: {mass_scale: 1.1, torso_com_offset_m: [0.03, 0, 0], link_mass_scale: {head: 2.0}}\n"
                    "sensing: {joint_position_noise_rad: 0.001, latency_ticks: 2, seed: 4}\n")
    scenario = load_scenario(path)
    assert scenario.model_error == ModelError(1.1, [0.03, 0.0, 0.0], {"head": 2.0})
    assert (scenario.sensing.joint_position_noise_rad, scenario.sensing.latency_ticks, scenario.sensing.seed) == (
        0.001, 2, 4)
