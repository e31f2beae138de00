"""Robot descriptions: everything robot-specific, as YAML-loadable dataclasses.

One file per robot beside this module (``humanoid.yaml``, ``talos.yaml``, ``g1.yaml``); a
description outside the package is loaded by path. Loaded with Drake's typed loader
(:func:`pydrake.common.yaml.yaml_load_typed`), so an unknown key is an error.

A description names things in the model (bodies, frames, joints) and gives the numbers the
controller needs that the model does not hold: where the soles are and where they touch the
ground, which joints make each leg, the standing pose, the footstep reach, gains that differ from
the defaults. Everything it computes from the model (mass, CoM height, step width, ``dz_vrp``)
is computed, not typed: see :func:`dcm_drake.robot.resolve_robot`.

No Drake import here; :mod:`dcm_drake.robots.model` parses the model into a plant.
"""


import dataclasses
import math
from pathlib import Path
from typing import Dict, List, Optional

from dcm_drake.method.walking_plan import SIDES, FootstepLimits

ROBOT_DIR = Path(__file__).resolve().parent
DEFAULT_ROBOT = "humanoid"


@dataclasses.dataclass
class FootDescription:
    """One foot.

    Args:
        body: the body the sole is fixed to (the last body of the leg).
        sole_frame: name of the sole frame: on the sole plane, x forward, z up (out of the sole).
            Footsteps are poses of this frame. If the model has no frame of this name, one is
            added at ``sole_xyz`` / ``sole_rpy``; if it has one, it must be there.
        sole_xyz, sole_rpy: the sole frame's pose in ``body`` [m, rad].
        contact_points: where the sole touches the ground, ``[x, y]`` in the sole frame (on its
            plane) [m]: at least 3, in any convex layout (counter-clockwise is not required).
        leg_joints: the joints from the floating base to ``body``, hip first (6 for the QP's
            reduced form: see :mod:`dcm_drake.control.qp`).
    """

    body: str = ""
    sole_frame: str = ""
    sole_xyz: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    sole_rpy: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    contact_points: list[list[float]] = dataclasses.field(default_factory=list)
    leg_joints: List[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class JointGroup:
    """Joints sharing one posture weight in the whole-body QP (see
    :class:`~dcm_drake.systems.whole_body_controller.WholeBodyControllerParams`: joints in no
    group get ``posture_weight``, leg joints ``leg_posture_weight``)."""

    joints: List[str] = dataclasses.field(default_factory=list)
    posture_weight: float = 0.1


@dataclasses.dataclass
class StandingPose:
    """The standing pose: joint angles [rad]; joints not named stand at 0.

    ``srdf`` (a path or ``package://`` URL) and ``srdf_state`` take the angles from an SRDF
    ``group_state`` (e.g. Talos's ``half_sitting``); ``joint_angles`` then override some.
    """

    joint_angles: Dict[str, float] = dataclasses.field(default_factory=dict)
    srdf: str = ""
    srdf_state: str = ""


@dataclasses.dataclass
class ContactGeometry:
    """How the feet touch the ground in simulation.

    ``use_model``: keep the model's own collision geometry (our humanoid: four spheres per foot,
    exactly at the contact points). Otherwise every collision geometry of the model is dropped
    and one sphere of ``sphere_radius_m`` is added per contact point, its lowest point on it.
    """

    use_model: bool = False
    sphere_radius_m: float = 0.01


@dataclasses.dataclass
class RobotDescription:
    """Everything robot-specific. Lengths in m, angles in rad, SI units, z up.

    Args:
        name: a label.
        model: the model file: a path (relative to the description file) or a ``package://``
            URL, resolved through ``package_map``.
        package_map: package name -> location: a path (relative to the description file),
            ``dist:DISTRIBUTION/path`` (inside an installed Python distribution, e.g.
            ``dist:example-robot-data/cmeel.prefix/share/example-robot-data``) or
            ``module:python.package`` (an importable package's directory).
        requires: pip requirement that provides the model files, for the error if it is missing.
        base_body: the floating-base body.
        feet: ``left`` and ``right``.
        upper_body_frames: frames held upright by orientation tasks (zero or more).
        joint_groups: posture weights by group.
        standing: the standing pose.
        add_missing_actuators: give every movable joint without an actuator (the model has no
            ``<transmission>`` for it) one, with the joint's URDF ``<limit effort>``.
        contact: simulated foot contact.
        reach: where a swing foot may land relative to the stance sole (step adjustment clamps to
            it; plans are checked against it).
        step_length_m, step_width_m (0: the standing pose's), swing_apex_m: nominal gait sizes,
            the defaults of scenarios that do not set them.
        fall_base_height_m: the robot has fallen when its base is this low ...
        fall_tilt_rad: ... or tilts this far from upright.
        k_xi: DCM tracking gains (24) if not the defaults.
        whole_body: whole-body QP parameters that differ from the defaults (name -> value).
    """

    name: str = ""
    model: str = ""
    package_map: Dict[str, str] = dataclasses.field(default_factory=dict)
    requires: str = ""
    base_body: str = ""
    feet: Dict[str, FootDescription] = dataclasses.field(default_factory=dict)
    upper_body_frames: List[str] = dataclasses.field(default_factory=list)
    joint_groups: List[JointGroup] = dataclasses.field(default_factory=list)
    standing: StandingPose = dataclasses.field(default_factory=StandingPose)
    add_missing_actuators: bool = False
    contact: ContactGeometry = dataclasses.field(default_factory=ContactGeometry)
    reach: FootstepLimits = dataclasses.field(default_factory=FootstepLimits)
    step_length_m: float = 0.2
    step_width_m: float = 0.0
    swing_apex_m: float = 0.06
    fall_base_height_m: float = 0.5
    fall_tilt_rad: float = 1.0
    k_xi: List[float] = dataclasses.field(default_factory=list)
    whole_body: Dict[str, float] = dataclasses.field(default_factory=dict)
    #: The directory relative paths are resolved against (set by the loader; not in YAML).
    base_dir: str = ""

    def validate(self) -> None:
        """Checks what needs no model; raises ValueError naming the description and field."""
        where = f"robot description {self.name or '?'}"
        if not self.model:
            raise ValueError(f"{where}: 'model' is empty")
        if not self.base_body:
            raise ValueError(f"{where}: 'base_body' is empty")
        if sorted(self.feet) != sorted(SIDES):
            raise ValueError(f"{where}: 'feet' must be exactly {list(SIDES)}, got {sorted(self.feet)}")
        for side, foot in self.feet.items():
            field = f"{where}: feet.{side}"
            if not foot.body or not foot.sole_frame:
                raise ValueError(f"{field}: 'body' and 'sole_frame' are required")
            if len(foot.contact_points) < 3:
                raise ValueError(f"{field}.contact_points: need at least 3 points, got {len(foot.contact_points)}")
            for point in foot.contact_points:
                if len(point) != 2 or not all(math.isfinite(c) for c in point):
                    raise ValueError(f"{field}.contact_points: each point must be 2 finite numbers [x, y], got {point}")
            for name in ("sole_xyz", "sole_rpy"):
                values = getattr(foot, name)
                if len(values) != 3 or not all(math.isfinite(v) for v in values):
                    raise ValueError(f"{field}.{name}: must be 3 finite numbers, got {values}")
            if not foot.leg_joints:
                raise ValueError(f"{field}.leg_joints: empty")
        for name in ("step_length_m", "swing_apex_m", "fall_base_height_m", "fall_tilt_rad"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{where}: {name} must be positive, got {value}")
        if not (math.isfinite(self.step_width_m) and self.step_width_m >= 0.0):
            raise ValueError(f"{where}: step_width_m must be >= 0 (0: from the standing pose), got {self.step_width_m}")
        if not (self.contact.sphere_radius_m > 0.0):
            raise ValueError(f"{where}: contact.sphere_radius_m must be positive")
        if self.k_xi and len(self.k_xi) != 3:
            raise ValueError(f"{where}: k_xi must be 3 numbers, got {self.k_xi}")
        for group in self.joint_groups:
            if not (math.isfinite(group.posture_weight) and group.posture_weight >= 0.0):
                raise ValueError(f"{where}: joint group posture_weight must be >= 0, got {group.posture_weight}")

    def resolve_path(self, path: str) -> Path:
        """A description-relative path, or a ``package://`` URL, as a filesystem path."""
        from dcm_drake.robots.paths import resolve_url

        return resolve_url(path, self)


@dataclasses.dataclass
class ModelError:
    """How the simulated robot differs from its description's model, which the controller uses.

    Args:
        mass_scale: every link's mass and rotational inertia times this (its CoM stays).
        torso_com_offset_m: shift of the upper body's CoM [m, world axes in the standing pose]:
            every link above the base that is not on a leg (torso, head, arms) has its CoM moved
            by this, so their common CoM moves by it too.
        link_mass_scale: link name -> a further scale of that link's mass and inertia.
    """

    mass_scale: float = 1.0
    torso_com_offset_m: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    link_mass_scale: Dict[str, float] = dataclasses.field(default_factory=dict)

    def validate(self) -> None:
        """Raises ValueError naming ``model_error.field`` for a bad field."""
        if not (math.isfinite(self.mass_scale) and self.mass_scale > 0.0):
            raise ValueError(f"model_error.mass_scale must be positive, got {self.mass_scale}")
        offset = self.torso_com_offset_m
        if len(offset) != 3 or not all(math.isfinite(c) for c in offset):
            raise ValueError(f"model_error.torso_com_offset_m must be 3 finite numbers [x, y, z], got {offset}")
        for link, scale in self.link_mass_scale.items():
            if not (math.isfinite(scale) and scale > 0.0):
                raise ValueError(f"model_error.link_mass_scale[{link!r}] must be positive, got {scale}")

    @property
    def is_exact(self) -> bool:
        """The simulated robot is the model."""
        return self.mass_scale == 1.0 and not any(self.torso_com_offset_m) and all(
            s == 1.0 for s in self.link_mass_scale.values())


def builtin_robots() -> List[str]:
    """Names of the built-in robot descriptions."""
    return sorted(path.stem for path in ROBOT_DIR.glob("*.yaml"))


def load_robot_description(name_or_path: str | Path = DEFAULT_ROBOT) -> RobotDescription:
    """A built-in description by name (see :func:`builtin_robots`) or a YAML file by path.

    A string with no suffix and no path separator is a built-in name; anything else is a path."""
    from pydrake.common.yaml import yaml_load_typed

    text = str(name_or_path)
    if Path(text).suffix or "/" in text or "\\" in text:
        path = Path(text)
        if not path.is_file():
            raise FileNotFoundError(f"robot description file not found: {path}")
    else:
        path = ROBOT_DIR / f"{text}.yaml"
        if not path.is_file():
            raise ValueError(f"unknown robot {text!r}; built-in: {', '.join(builtin_robots())}")
    try:
        description = yaml_load_typed(schema=RobotDescription, filename=str(path))
    except RuntimeError as error:
        raise ValueError(f"robot description {path}: {error}") from None
    description.base_dir = str(path.resolve().parent)
    if not description.name:
        description.name = path.stem
    description.validate()
    return description
