"""Checks of the humanoid model and of the plant built around it (dcm_drake.robot)."""

import numpy as np
import pytest
from pydrake.geometry import Role, Sphere
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from dcm_drake.baseline import pd_standing_diagram
from dcm_drake.method.walking_plan import SIDES
from dcm_drake.robot import (
    HUNT_CROSSLEY_DISSIPATION,
    POINT_CONTACT_STIFFNESS,
    RELAXATION_TIME,
    add_robot,
    build_plant,
    robot_info,
    standing_positions,
)
from dcm_drake.robots import load_robot_description

HUMANOID = robot_info("humanoid")
PREFIX = {"left": "l", "right": "r"}  # our humanoid's joint and link names


@pytest.fixture(scope="module")
def model():
    builder = DiagramBuilder()
    plant, scene_graph, instance = build_plant(builder)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, standing_positions(plant, instance))
    return plant, scene_graph, instance, context


def revolute_joints(plant):
    joints = (plant.get_joint(i) for i in plant.GetJointIndices())
    return [j for j in joints if isinstance(j, RevoluteJoint)]


def geometries(plant, scene_graph, body, role):
    """(id, shape, X_WG) of a body's geometries with the given role; needs a plant context."""
    inspector = scene_graph.model_inspector()
    for geometry_id in inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index()), role):
        yield geometry_id, inspector.GetShape(geometry_id), inspector.GetPoseInFrame(geometry_id)


def sphere_bottoms_in_world(plant, scene_graph, context, side):
    foot = plant.GetBodyByName(HUMANOID.feet[side].body)
    X_WF = plant.EvalBodyPoseInWorld(context, foot)
    bottoms = []
    for _, shape, X_FG in geometries(plant, scene_graph, foot, Role.kProximity):
        assert isinstance(shape, Sphere)
        bottoms.append(X_WF.multiply(X_FG.translation()) - [0, 0, shape.radius()])
    return np.array(bottoms)


def test_mass(model):
    plant, _, _, context = model
    mass = plant.CalcTotalMass(context)
    assert 70.0 <= mass <= 85.0
    assert mass == pytest.approx(HUMANOID.mass) == pytest.approx(75.6)


def test_standing_com_and_height(model):
    plant, scene_graph, _, context = model
    com = plant.CalcCenterOfMassPositionInWorld(context)
    assert 0.90 <= com[2] <= 0.95
    # The CoM is over the middle of the stance (the nominal angles are chosen for that).
    np.testing.assert_allclose(com[:2], 0.0, atol=0.01)
    head = plant.GetBodyByName("head")
    X_WH = plant.EvalBodyPoseInWorld(context, head)
    top = max(
        X_WH.multiply(X_HG.translation())[2] + shape.radius()
        for _, shape, X_HG in geometries(plant, scene_graph, head, Role.kIllustration)
        if isinstance(shape, Sphere)
    )
    assert 1.65 <= top <= 1.80


def test_stance_keeps_leg_extension_reserve(model):
    """The nominal knee bend leaves the legs room to stretch (long steps, stairs): the hip pitch
    axis is at most ~88 % of the straight-leg distance from the ankle axes, with an upright pelvis
    and flat soles (hip_pitch + ankle_pitch = knee)."""
    plant, _, _, context = model
    angles = HUMANOID.standing_joint_angles
    for side in (PREFIX[s] for s in SIDES):
        assert angles[f"{side}_hip_pitch"] + angles[f"{side}_ankle_pitch"] == \
            pytest.approx(angles[f"{side}_knee"])
        knee = plant.GetJointByName(f"{side}_knee")
        ankle = plant.GetJointByName(f"{side}_ankle_pitch")
        full = (np.linalg.norm(knee.frame_on_parent().GetFixedPoseInBodyFrame().translation())
                + np.linalg.norm(ankle.frame_on_parent().GetFixedPoseInBodyFrame().translation()))
        p_hip = plant.GetBodyByName(f"{side}_thigh").EvalPoseInWorld(context).translation()
        p_ankle = plant.GetBodyByName(f"{side}_ankle_link").EvalPoseInWorld(context).translation()
        assert np.linalg.norm(p_hip - p_ankle) <= 0.885 * full
        # Pitch joints keep >= 0.3 rad to their limits in the stance (walking and stairs need it).
        for name in ("hip_pitch", "knee", "ankle_pitch"):
            joint = plant.GetJointByName(f"{side}_{name}")
            angle = angles[joint.name()]
            assert joint.position_lower_limits()[0] + 0.3 <= angle <= \
                joint.position_upper_limits()[0] - 0.3


def test_legs_are_six_revolute_dof_chains(model):
    plant, _, _, _ = model
    joint_to_child = {j.child_body().name(): j for j in revolute_joints(plant)}
    for side in SIDES:
        # Walk from the foot up to the pelvis: exactly the six named leg joints, no others.
        chain, body = [], HUMANOID.feet[side].body
        while body != "pelvis":
            joint = joint_to_child[body]
            chain.append(joint.name())
            body = joint.parent_body().name()
        assert tuple(reversed(chain)) == HUMANOID.feet[side].leg_joints


def test_every_joint_limited_damped_and_actuated(model):
    plant, _, _, _ = model
    joints = revolute_joints(plant)
    assert len(joints) == plant.num_actuators() == len(HUMANOID.actuated_joint_names)
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    assert tuple(a.joint().name() for a in actuators) == HUMANOID.actuated_joint_names
    for actuator in actuators:
        joint = actuator.joint()
        assert joint.name() == actuator.name()
        assert np.all(np.isfinite(joint.position_lower_limits()))
        assert np.all(np.isfinite(joint.position_upper_limits()))
        assert np.all(np.isfinite(joint.velocity_upper_limits()))
        assert 0 < actuator.effort_limit() < np.inf
        assert joint.default_damping() > 0
        assert actuator.default_rotor_inertia() > 0
        assert actuator.default_gear_ratio() > 0
        angle = HUMANOID.standing_joint_angles[joint.name()]
        assert joint.position_lower_limits()[0] <= angle <= joint.position_upper_limits()[0]


def test_soles_touch_ground_and_match_info(model):
    plant, scene_graph, _, context = model
    inspector = scene_graph.model_inspector()
    for side in SIDES:
        bottoms = sphere_bottoms_in_world(plant, scene_graph, context, side)
        assert len(bottoms) == 4
        np.testing.assert_allclose(bottoms[:, 2], 0.0, atol=1e-3)
        sole = plant.GetFrameByName(HUMANOID.feet[side].sole_frame)
        np.testing.assert_allclose(
            sole.CalcPoseInWorld(context).translation(),
            [0.0, 0.5 * HUMANOID.stance_width * (1 if side == "left" else -1), 0.0],
            atol=1e-9,
        )
        # The description's contact points are the sphere bottoms, in the foot frame.
        foot = plant.GetBodyByName(HUMANOID.feet[side].body)
        X_FW = plant.EvalBodyPoseInWorld(context, foot).inverse()
        in_foot = sorted(map(tuple, (X_FW.multiply(b) for b in bottoms)))
        np.testing.assert_allclose(in_foot, sorted(map(tuple, HUMANOID.feet[side].contact_points)),
                                   atol=1e-12)
        # The ground material in robot.py repeats the soles' one.
        for geometry_id, _, _ in geometries(plant, scene_graph, foot, Role.kProximity):
            props = inspector.GetProximityProperties(geometry_id)
            assert props.GetProperty("material", "point_contact_stiffness") == \
                POINT_CONTACT_STIFFNESS
            assert props.GetProperty("material", "relaxation_time") == RELAXATION_TIME
            assert props.GetProperty("material", "hunt_crossley_dissipation") == \
                HUNT_CROSSLEY_DISSIPATION


def test_missing_model_raises_naming_the_path(tmp_path):
    missing = tmp_path / "no_such_humanoid.urdf"
    description = load_robot_description("humanoid")
    description.model = str(missing)
    with pytest.raises(FileNotFoundError, match=str(missing)):
        add_robot(MultibodyPlant(1e-3), description)


def test_pd_held_stance_is_steady():
    diagram, plant, scene_graph, q0 = pd_standing_diagram()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, q0)
    pelvis = plant.GetBodyByName("pelvis")
    soles = [plant.GetFrameByName(HUMANOID.feet[s].sole_frame) for s in SIDES]

    def observe():
        return (plant.EvalBodyPoseInWorld(plant_context, pelvis).translation()[2],
                np.array([f.CalcPoseInWorld(plant_context).translation()[:2] for f in soles]))

    height0, feet0 = observe()
    # The PD has no gravity feed-forward, so the pose first sags into contact (knee ~60 N m /
    # 2000 N m/rad) and sways at ~1 Hz; the sway decays at the same rate as with the former
    # straighter 0.40 m legs, but starts ~4x larger in the deeper 0.98 rad knee stance, hence
    # 2.5 s (was 1.5 s) before checking that it has settled.
    simulator.AdvanceTo(2.5)
    height, feet = observe()
    assert abs(height - height0) < 0.02
    assert np.max(np.linalg.norm(feet - feet0, axis=1)) < 2e-3
    # Eight steady sphere/ground contacts (a rocking foot would drop some).
    contacts = plant.get_contact_results_output_port().Eval(plant_context)
    assert contacts.num_point_pair_contacts() == 8
    assert np.linalg.norm(plant.GetVelocities(plant_context)) < 1e-2
    # Sinkage under the full weight stays below 1 mm.
    for side in SIDES:
        bottoms = sphere_bottoms_in_world(plant, scene_graph, plant_context, side)
        assert np.all(bottoms[:, 2] > -1e-3)
