"""The robot in Drake: plant set-up from a robot description, ground, terrain, standing pose.

World frame: z up, x forward (walking direction), y left; SI units (m, kg, s, rad, N, N m)
throughout the package.

What is robot-specific lives in a :class:`~dcm_drake.robots.RobotDescription` (YAML, one per robot
under ``dcm_drake/robots/``); :func:`resolve_robot` checks it against the parsed model and
computes what follows from it (mass, the standing pose's CoM height and step width, contact
points in the foot frames) into a :class:`RobotInfo`, which the controllers take. The default
robot is ``humanoid``: our Toro-sized biped (``models/humanoid.urdf``; 75.6 kg, two 6-DoF legs, a
torso yaw joint, 3-DoF arms, four small contact spheres per foot).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
from types import MappingProxyType
from typing import Mapping

import numpy as np
from pydrake.geometry import Box, HalfSpace
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import ModelInstanceIndex

from dcm_drake.method.walking_plan import SIDES
from dcm_drake.robots import DEFAULT_ROBOT, ModelError, RobotDescription, load_robot_description
from dcm_drake.robots.checks import require_body, require_frame, require_joint
from dcm_drake.robots.model import (  # noqa: F401  (re-exported: the contact material)
    HUNT_CROSSLEY_DISSIPATION,
    POINT_CONTACT_STIFFNESS,
    RELAXATION_TIME,
    add_robot_model,
    contact_properties,
    filter_self_collisions,
    sole_pose_in_body,
    srdf_group_state,
)

#: Soles count as level in the standing pose within this tilt [rad].
LEVEL_TOLERANCE_RAD = 0.01


def _read_only(array) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@dataclasses.dataclass(frozen=True)
class FootInfo:
    """One foot, resolved against the model.

    ``contact_points`` (k, 3): where the sole touches the ground, in the foot *body* frame;
    ``outline`` (k, 2): the same points in the sole frame, in convex-hull order (counter-clockwise)."""

    body: str
    sole_frame: str
    contact_points: np.ndarray
    outline: np.ndarray
    leg_joints: tuple


@dataclasses.dataclass(frozen=True)
class RobotInfo:
    """A robot description resolved against its parsed model (names checked, numbers computed).

    Per-side maps are keyed ``'left'``, ``'right'``."""

    description: RobotDescription
    base_body: str
    feet: Mapping[str, FootInfo]
    upper_body_frames: tuple
    #: Every 1-DoF joint's standing angle [rad].
    standing_joint_angles: Mapping[str, float]
    #: Posture weight per joint named in a joint group.
    posture_weights: Mapping[str, float]
    #: Actuated joints in actuator order (= the plant's actuation input order).
    actuated_joint_names: tuple
    mass: float
    #: CoM height above the soles in the standing pose [m]: the VRP height ``dz_vrp``.
    com_height: float
    #: Lateral distance between the sole frames in the standing pose [m].
    stance_width: float
    #: Base (floating body) height above the soles standing [m].
    base_height: float

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def step_width(self) -> float:
        """Nominal step width [m]: the description's, else the standing pose's."""
        return self.description.step_width_m or self.stance_width

    @property
    def leg_joint_names(self) -> Mapping[str, tuple]:
        return MappingProxyType({side: foot.leg_joints for side, foot in self.feet.items()})

    @property
    def sole_frame_names(self) -> Mapping[str, str]:
        return MappingProxyType({side: foot.sole_frame for side, foot in self.feet.items()})

    @property
    def foot_body_names(self) -> Mapping[str, str]:
        return MappingProxyType({side: foot.body for side, foot in self.feet.items()})


def add_ground(plant: MultibodyPlant, friction: float = 1.0):
    """Adds the ground z = 0 as a half-space with the soles' contact material; returns its id."""
    ground = plant.RegisterCollisionGeometry(
        plant.world_body(), HalfSpace.MakePose([0, 0, 1], [0, 0, 0]), HalfSpace(), "ground",
        contact_properties(friction),
    )
    # A thin slab just below z = 0 to show the ground in Meshcat.
    plant.RegisterVisualGeometry(
        plant.world_body(), RigidTransform([0, 0, -0.005]), Box(20.0, 20.0, 0.01), "ground_visual",
        np.array([0.55, 0.6, 0.55, 1.0]),
    )
    return ground


def add_terrain_box(plant: MultibodyPlant, name: str, center, size, friction: float = 1.0):
    """Adds a fixed box (e.g. a stair) with the ground's contact material; returns its id."""
    pose, box = RigidTransform(np.asarray(center, dtype=float)), Box(*size)
    plant.RegisterVisualGeometry(plant.world_body(), pose, box, f"{name}_visual", np.array([0.6, 0.55, 0.5, 1.0]))
    return plant.RegisterCollisionGeometry(plant.world_body(), pose, box, name, contact_properties(friction))


def make_plant_config() -> MultibodyPlantConfig:
    """1 kHz discrete plant, point contact, SAP, chosen explicitly.

    Drake 1.51's defaults are hydroelastic-with-fallback contact and the "lagged" approximation.
    Point contact between small sole spheres and the ground gives steady contacts at about half
    the cost of hydroelastic box feet; SAP is convex (robust at 1 ms with stiff contact), honours
    actuator PD gains if ever used, and supports mimic joints.
    """
    return MultibodyPlantConfig(
        time_step=1e-3, contact_model="point", discrete_contact_approximation="sap"
    )


def as_description(robot) -> RobotDescription:
    """A :class:`RobotDescription` from a description, a built-in name or a YAML path."""
    return robot if isinstance(robot, RobotDescription) else load_robot_description(robot)


def add_robot(plant: MultibodyPlant, robot=DEFAULT_ROBOT) -> ModelInstanceIndex:
    """Parses the robot (description, built-in name or YAML path) into ``plant`` (not finalised)."""
    return add_robot_model(plant, as_description(robot))


@dataclasses.dataclass
class RobotPlant:
    """What :func:`build_robot_plant` made."""

    plant: MultibodyPlant
    scene_graph: object
    instance: ModelInstanceIndex
    info: RobotInfo
    q0: np.ndarray  # the standing positions (also the plant's default positions)


def build_robot_plant(builder, robot=DEFAULT_ROBOT, config: MultibodyPlantConfig | None = None,
                      friction: float = 1.0, terrain=(), model_error: ModelError | None = None,
                      model: RobotPlant | None = None) -> RobotPlant:
    """Adds plant + scene graph + robot + ground (+ terrain boxes) to ``builder``, finalises the
    plant, filters the robot's self-collisions and sets the standing pose as default.

    ``model_error``: the simulated robot differs from the description's model by this
    (:class:`~dcm_drake.robots.ModelError`); the returned ``info`` is then the simulated robot's
    (its mass, CoM height), while a controller keeps the model's (:func:`build_controller_plant`,
    which ``model`` may pass in if already built)."""
    description = as_description(robot)
    edits = None
    if model_error is not None and not model_error.is_exact:
        model_error.validate()
        edits = model_error_edits(model or build_controller_plant(description), model_error)
    plant, scene_graph = AddMultibodyPlant(config or make_plant_config(), builder)
    instance = add_robot_model(plant, description, edits)
    add_ground(plant, friction=friction)
    for i, box in enumerate(terrain):
        add_terrain_box(plant, f"terrain_{i}", box.center, box.size, friction)
    plant.Finalize()
    filter_self_collisions(plant, scene_graph, instance)
    info = resolve_robot(plant, instance, description)
    q0 = standing_positions(plant, instance, info)
    plant.SetDefaultPositions(q0)
    return RobotPlant(plant, scene_graph, instance, info, q0)


def build_controller_plant(robot=DEFAULT_ROBOT) -> RobotPlant:
    """The controller's own model of the robot: a finalised continuous MultibodyPlant of the
    description alone, outside any diagram (no scene graph, no ground), for the estimator, the
    whole-body controller and the observer to query. Its state has the same layout as the
    simulated plant's (the world's geometry adds no state). ``scene_graph`` is None."""
    description = as_description(robot)
    plant = MultibodyPlant(time_step=0.0)
    instance = add_robot_model(plant, description)
    plant.Finalize()
    info = resolve_robot(plant, instance, description)
    q0 = standing_positions(plant, instance, info)
    plant.SetDefaultPositions(q0)
    return RobotPlant(plant, None, instance, info, q0)


def upper_body_links(plant: MultibodyPlant, instance: ModelInstanceIndex, info: RobotInfo) -> list:
    """Names of the bodies above the base that are not on a leg: those joined to the base by at
    least one movable joint and by no leg joint (the torso, head, arms; not what is welded to the
    base, which moves with it)."""
    legs = {name for foot in info.feet.values() for name in foot.leg_joints}
    parents = {plant.get_joint(i).child_body().index(): plant.get_joint(i) for i in plant.GetJointIndices(instance)}
    base = plant.GetBodyByName(info.base_body, instance).index()
    names = []
    for index in plant.GetBodyIndices(instance):
        body, movable, on_leg = plant.get_body(index), False, False
        while body.index() != base and body.index() in parents:
            joint = parents[body.index()]
            movable |= joint.num_velocities() > 0
            on_leg |= joint.name() in legs
            body = joint.parent_body()
        if body.index() == base and movable and not on_leg:
            names.append(plant.get_body(index).name())
    return names


def model_error_edits(model: RobotPlant, error: ModelError) -> dict:
    """Per link, ``(mass scale, CoM shift in the link frame)`` making the simulated robot differ
    from ``model`` (the description's, standing at ``model.q0``) by ``error``."""
    plant, instance = model.plant, model.instance
    links = [plant.get_body(i).name() for i in plant.GetBodyIndices(instance)]
    for name in error.link_mass_scale:
        if name not in links:
            close = difflib.get_close_matches(name, links, n=3, cutoff=0.5)
            raise ValueError(f"model_error.link_mass_scale: unknown link {name!r}"
                             + (f"; closest in the model: {', '.join(close)}" if close else ""))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, model.q0)
    offset = np.asarray(error.torso_com_offset_m, dtype=float)
    upper = set(upper_body_links(plant, instance, model.info)) if offset.any() else set()
    edits = {}
    for name in links:
        scale = error.mass_scale * error.link_mass_scale.get(name, 1.0)
        shift = np.zeros(3)
        if name in upper:
            R_WL = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(name, instance)).rotation()
            shift = R_WL.inverse().multiply(offset)
        if scale != 1.0 or shift.any():
            edits[name] = (scale, shift)
    return edits


def build_plant(builder, config: MultibodyPlantConfig | None = None, robot=DEFAULT_ROBOT):
    """:func:`build_robot_plant` as ``(plant, scene_graph, model_instance)``."""
    made = build_robot_plant(builder, robot, config)
    return made.plant, made.scene_graph, made.instance


@functools.lru_cache(maxsize=16)
def robot_info(robot=DEFAULT_ROBOT) -> RobotInfo:
    """The :class:`RobotInfo` of a built-in robot name or description path (cached)."""
    from pydrake.systems.framework import DiagramBuilder

    return build_robot_plant(DiagramBuilder(), robot).info


# --------------------------------------------------------------------------------------------
def _standing_angles(plant, instance, description) -> dict:
    pose = description.standing
    angles = {}
    if pose.srdf:
        angles.update(srdf_group_state(description.resolve_path(pose.srdf), pose.srdf_state))
    angles.update(pose.joint_angles)
    movable = {}
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() == 1:
            movable[joint.name()] = 0.0
    for name, angle in angles.items():
        if name not in movable:
            if pose.joint_angles.get(name) is not None:
                require_joint(plant, instance, name, "standing.joint_angles", description)
            continue  # an SRDF may list joints the model variant does not have
        if not math.isfinite(angle):
            raise ValueError(f"robot {description.name}: standing angle of {name} is not finite: {angle}")
        movable[name] = float(angle)
    return movable


def _leg_chain(plant, instance, base, foot_body, description, side):
    """The 1-DoF joints from ``base`` down to ``foot_body``, hip first; checks the description's."""
    chain, body = [], foot_body
    parents = {plant.get_joint(i).child_body().index(): plant.get_joint(i) for i in plant.GetJointIndices(instance)}
    while body.index() != base.index():
        joint = parents.get(body.index())
        if joint is None:
            raise ValueError(f"robot {description.name}: feet.{side}.body {foot_body.name()} is not below the base {base.name()}")
        if joint.num_velocities() == 1:
            chain.append(joint.name())
        elif joint.num_velocities() != 0:
            raise ValueError(f"robot {description.name}: leg {side} has a {joint.type_name()} joint {joint.name()}")
        body = joint.parent_body()
    return tuple(reversed(chain))


def _convex_order(points_2d: np.ndarray) -> np.ndarray:
    """The points ordered counter-clockwise around their mean; raises if one is not a hull vertex."""
    centre = points_2d.mean(axis=0)
    order = np.argsort(np.arctan2(points_2d[:, 1] - centre[1], points_2d[:, 0] - centre[0]))
    ring = points_2d[order]
    edges = np.roll(ring, -1, axis=0) - ring
    following = np.roll(edges, -1, axis=0)
    cross = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
    if np.any(cross <= 1e-12):
        raise ValueError("contact points are not in convex position (a point is inside or on an edge)")
    return ring


def resolve_robot(plant: MultibodyPlant, instance: ModelInstanceIndex, description: RobotDescription) -> RobotInfo:
    """Checks the description against the finalised plant and computes the :class:`RobotInfo`.

    Raises ValueError naming the problem: an unknown body, frame or joint (with the closest names
    in the model), a leg whose joints are not the chain to its foot, a model-defined sole frame
    elsewhere than described, contact points not in convex position, an unactuated movable joint,
    standing soles that are not level."""
    name = description.name
    base = require_body(plant, instance, description.base_body, "base_body", description)
    if not base.is_floating_base_body():
        raise ValueError(f"robot {name}: base_body {base.name()} is not a floating body")
    feet = {}
    for side in SIDES:
        foot = description.feet[side]
        body = require_body(plant, instance, foot.body, f"feet.{side}.body", description)
        sole = require_frame(plant, instance, foot.sole_frame, f"feet.{side}.sole_frame", description)
        X_BS = sole_pose_in_body(foot)
        if sole.body().index() != body.index() or not sole.GetFixedPoseInBodyFrame().IsNearlyEqualTo(X_BS, 1e-9):
            raise ValueError(
                f"robot {name}: the model's frame {foot.sole_frame} is not at feet.{side}.sole_xyz/sole_rpy of {foot.body}"
            )
        for joint in foot.leg_joints:
            require_joint(plant, instance, joint, f"feet.{side}.leg_joints", description)
        chain = _leg_chain(plant, instance, base, body, description, side)
        if chain != tuple(foot.leg_joints):
            raise ValueError(f"robot {name}: feet.{side}.leg_joints {list(foot.leg_joints)} are not the joints from "
                             f"{base.name()} to {body.name()}: {list(chain)}")
        points = np.asarray(foot.contact_points, dtype=float)
        try:
            outline = _convex_order(points)
        except ValueError as error:
            raise ValueError(f"robot {name}: feet.{side}.contact_points: {error}") from None
        in_body = np.array([X_BS.multiply([x, y, 0.0]) for x, y in points])
        feet[side] = FootInfo(body.name(), foot.sole_frame, _read_only(in_body), _read_only(outline), chain)
    for frame in description.upper_body_frames:
        require_frame(plant, instance, frame, "upper_body_frames", description)
    weights = {}
    for k, group in enumerate(description.joint_groups):
        for joint in group.joints:
            require_joint(plant, instance, joint, f"joint_groups[{k}]", description)
            weights[joint] = float(group.posture_weight)
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(instance)]
    actuated = tuple(a.joint().name() for a in actuators)
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() == 1 and joint.name() not in actuated:
            raise ValueError(f"robot {name}: joint {joint.name()} has no actuator (set add_missing_actuators: true, "
                             f"or give the model a <transmission>)")
    angles = _standing_angles(plant, instance, description)
    info = RobotInfo(description, base.name(), MappingProxyType(feet), tuple(description.upper_body_frames),
                     MappingProxyType(angles), MappingProxyType(weights), actuated,
                     plant.CalcTotalMass(plant.CreateDefaultContext(), [instance]), 0.0, 0.0, 0.0)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, standing_positions(plant, instance, info))
    soles = {side: plant.GetFrameByName(feet[side].sole_frame, instance).CalcPoseInWorld(context) for side in SIDES}
    for side, pose in soles.items():
        tilt = math.acos(min(1.0, pose.rotation().matrix()[2, 2]))
        if tilt > LEVEL_TOLERANCE_RAD:
            raise ValueError(f"robot {name}: in the standing pose the {side} sole is tilted {tilt:.3f} rad "
                             f"from level (allowed {LEVEL_TOLERANCE_RAD}); fix standing.joint_angles")
    dz = soles["left"].translation()[2] - soles["right"].translation()[2]
    if abs(dz) > 1e-3:
        raise ValueError(f"robot {name}: in the standing pose the soles are {dz * 1000:.1f} mm apart in height")
    com = plant.CalcCenterOfMassPositionInWorld(context, [instance])
    base_z = plant.EvalBodyPoseInWorld(context, base).translation()[2]
    width = abs(soles["left"].inverse().multiply(soles["right"].translation())[1])
    return dataclasses.replace(info, com_height=float(com[2]), stance_width=float(width), base_height=float(base_z))


def standing_positions(plant: MultibodyPlant, model_instance: ModelInstanceIndex, info: RobotInfo | None = None) -> np.ndarray:
    """Full plant position vector of the standing pose.

    Joints at ``info.standing_joint_angles``, base level with identity orientation, placed so the
    midpoint of the two sole frames is the world origin (the soles' contact points on z = 0)."""
    info = info or robot_info()
    context = plant.CreateDefaultContext()
    q = plant.GetPositions(context)
    for name, angle in info.standing_joint_angles.items():
        q[plant.GetJointByName(name, model_instance).position_start()] = angle
    plant.SetPositions(context, q)
    base = plant.GetBodyByName(info.base_body, model_instance)
    soles = [plant.GetFrameByName(info.feet[s].sole_frame, model_instance) for s in SIDES]
    p_base_soles = [plant.CalcRelativeTransform(context, base.body_frame(), sole).translation() for sole in soles]
    plant.SetFreeBodyPose(context, base, RigidTransform(-np.mean(p_base_soles, axis=0)))
    return plant.GetPositions(context)
