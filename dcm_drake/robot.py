"""The humanoid model in Drake: parsing, ground, plant configuration, nominal standing pose.

World frame: z up, x forward (walking direction), y left; SI units (m, kg, s, rad, N, N m)
throughout the package.

The model (``models/humanoid.urdf``) is a Toro-sized biped (75.6 kg, 1.71 m in the nominal
stance, 0.43 m thigh and shank): floating base ``pelvis``, two 6-DoF legs, a torso yaw joint,
3-DoF arms and a fixed head; every revolute joint has an actuator of the same name. Contact is
only through four small spheres per foot at the sole corners. The URDF's header comment documents the sources and the joint sign convention (pitch
joints: positive = flexion; roll/yaw axes not mirrored).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, HalfSpace, ProximityProperties
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import ModelInstanceIndex

from dcm_drake.resources import model_path

MODEL_PATH = model_path("humanoid.urdf")  # from the installed package (dcm_drake/resources.py)

# Contact material of the sole spheres, repeated here for the ground (tests check they match the
# URDF). Drake combines two point-contact stiffnesses in series, so the sole/ground pair sees
# 1e6 N/m: ~0.1 mm sinkage at 1/8 of the weight per sphere. SAP uses the relaxation time
# (0.01 s: overdamped, steady contact); Hunt-Crossley dissipation only matters for the
# TAMSI/lagged/similar approximations.
POINT_CONTACT_STIFFNESS = 2.0e6  # N/m, per geometry
RELAXATION_TIME = 0.01  # s
HUNT_CROSSLEY_DISSIPATION = 20.0  # s/m

SIDES = ("l", "r")
_LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
_ARM_JOINTS = ("shoulder_pitch", "shoulder_roll", "elbow")


def _read_only(array) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class HumanoidInfo:
    """Names and nominal geometry of the humanoid model; keys of the per-side maps are "l", "r"."""

    #: Leg joints from hip to ankle, per side.
    leg_joint_names: Mapping[str, tuple[str, ...]] = field(
        default_factory=lambda: MappingProxyType(
            {s: tuple(f"{s}_{j}" for j in _LEG_JOINTS) for s in SIDES}
        )
    )
    #: All actuated joints in actuator order (= the plant's actuation input order): left leg,
    #: right leg, torso, left arm, right arm. Actuator names equal joint names.
    actuated_joint_names: tuple[str, ...] = (
        tuple(f"{s}_{j}" for s in SIDES for j in _LEG_JOINTS)
        + ("torso_yaw",)
        + tuple(f"{s}_{j}" for s in SIDES for j in _ARM_JOINTS)
    )
    foot_body_names: Mapping[str, str] = field(
        default_factory=lambda: MappingProxyType({s: f"{s}_foot" for s in SIDES})
    )
    #: Frames on the sole plane at the sole centre, axes parallel to the foot frame (z up).
    sole_frame_names: Mapping[str, str] = field(
        default_factory=lambda: MappingProxyType({s: f"{s}_sole" for s in SIDES})
    )
    #: Sole centre in the foot frame (origin at the ankle axes); same for both feet.
    p_foot_sole: tuple[float, float, float] = (0.02, 0.0, -0.09)
    #: Half the sole length (x) and width (y); the contact spheres' lowest points are the corners.
    sole_half_length: float = 0.11
    sole_half_width: float = 0.055
    #: Lateral distance of each sole centre from the mid-stance point in the standing pose.
    stance_half_width: float = 0.10
    #: Standing pose: knees bent 0.98 rad, so the hip-pitch-axis-to-ankle distance is 88 % of the
    #: fully stretched leg (room to stretch in long steps and on stairs); CoM 0.922 m above the
    #: soles. hip_pitch + ankle_pitch = knee keeps the pelvis upright and the soles flat, and the
    #: 0.503/0.477 split puts the CoM over the sole centres.
    nominal_joint_angles: Mapping[str, float] = field(
        default_factory=lambda: MappingProxyType(
            {
                **{f"{s}_{j}": 0.0 for s in SIDES for j in _LEG_JOINTS + _ARM_JOINTS},
                **{f"{s}_hip_pitch": 0.503 for s in SIDES},
                **{f"{s}_knee": 0.98 for s in SIDES},
                **{f"{s}_ankle_pitch": 0.477 for s in SIDES},
                **{f"{s}_elbow": 0.30 for s in SIDES},
                "torso_yaw": 0.0,
            }
        )
    )
    mass: float = 75.6  # kg, sum of the URDF link masses
    #: Contact points (sphere bottoms) in the foot frame, per side, 4x3: counter-clockwise seen
    #: from above, starting at the front-right corner.
    sole_corners: Mapping[str, np.ndarray] = field(init=False)

    def __post_init__(self):
        signs = np.array([[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]])
        corners = np.column_stack(
            [signs * [self.sole_half_length, self.sole_half_width], np.zeros(4)]
        ) + np.asarray(self.p_foot_sole)
        object.__setattr__(
            self, "sole_corners", MappingProxyType({s: _read_only(corners) for s in SIDES})
        )


HUMANOID = HumanoidInfo()


def add_humanoid(plant: MultibodyPlant, model_path: Path | str = MODEL_PATH) -> ModelInstanceIndex:
    """Parses the humanoid into ``plant`` (not finalised) and returns its model instance."""
    path = Path(model_path)
    if not path.is_file():
        # Drake's parser would fail with a generic RuntimeError; name the file instead.
        raise FileNotFoundError(f"humanoid model not found: {path}")
    (instance,) = Parser(plant).AddModels(str(path))
    return instance


def _terrain_properties(friction: float) -> ProximityProperties:
    """Contact material of the ground and terrain: the soles' stiffness and dissipation."""
    properties = ProximityProperties()
    AddContactMaterial(
        dissipation=HUNT_CROSSLEY_DISSIPATION,
        point_stiffness=POINT_CONTACT_STIFFNESS,
        friction=CoulombFriction(friction, friction),
        properties=properties,
    )
    properties.AddProperty("material", "relaxation_time", RELAXATION_TIME)
    return properties


def add_ground(plant: MultibodyPlant, friction: float = 1.0):
    """Adds the ground z = 0 as a half-space with the soles' contact material; returns its id."""
    ground = plant.RegisterCollisionGeometry(
        plant.world_body(), HalfSpace.MakePose([0, 0, 1], [0, 0, 0]), HalfSpace(), "ground",
        _terrain_properties(friction),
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
    return plant.RegisterCollisionGeometry(plant.world_body(), pose, box, name, _terrain_properties(friction))


def make_plant_config() -> MultibodyPlantConfig:
    """1 kHz discrete plant, point contact, SAP, chosen explicitly.

    Drake 1.51's defaults are hydroelastic-with-fallback contact and the "lagged" approximation.
    Point contact between the eight sole spheres and the ground gives eight steady contacts per
    double stance at about half the cost of hydroelastic box feet; SAP is convex (robust at 1 ms
    with stiff contact) and, unlike TAMSI (deprecated), honours actuator PD gains if ever used.
    """
    return MultibodyPlantConfig(
        time_step=1e-3, contact_model="point", discrete_contact_approximation="sap"
    )


def build_plant(builder, config: MultibodyPlantConfig | None = None):
    """Adds plant + scene graph + humanoid + ground to ``builder`` and finalises the plant.

    Returns (plant, scene_graph, model_instance)."""
    plant, scene_graph = AddMultibodyPlant(config or make_plant_config(), builder)
    instance = add_humanoid(plant)
    add_ground(plant)
    plant.Finalize()
    return plant, scene_graph, instance


def standing_positions(
    plant: MultibodyPlant, model_instance: ModelInstanceIndex, info: HumanoidInfo = HUMANOID
) -> np.ndarray:
    """Full plant position vector of the nominal stance.

    Joints at ``info.nominal_joint_angles``, pelvis level with identity orientation, placed so the
    midpoint of the two sole centres is the world origin: the sole spheres just touch z = 0 and
    the feet are at y = +-stance_half_width (from the hip spacing of the model)."""
    context = plant.CreateDefaultContext()
    for name, angle in info.nominal_joint_angles.items():
        plant.GetJointByName(name, model_instance).set_angle(context, angle)
    pelvis = plant.GetBodyByName("pelvis", model_instance)
    soles = [plant.GetFrameByName(info.sole_frame_names[s], model_instance) for s in SIDES]
    p_pelvis_soles = [
        plant.CalcRelativeTransform(context, pelvis.body_frame(), sole).translation()
        for sole in soles
    ]
    plant.SetFreeBodyPose(context, pelvis, RigidTransform(-np.mean(p_pelvis_soles, axis=0)))
    return plant.GetPositions(context)
