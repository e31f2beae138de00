"""Parse a described robot into a MultibodyPlant, fixing in memory what Drake 1.51 refuses.

Upstream models are not edited on disk: the URDF is read, fixed as text (an XML tree) and parsed
from the string. The fixes (each one a Drake 1.51 behaviour measured on Talos and G1):

- mesh URIs: ``package://`` (also the malformed ``package:///``) and relative paths are resolved
  through the description's package map to absolute paths;
- visual meshes in .stl, which Drake's Meshcat does not show, are converted once to .obj (with
  ``trimesh``) into the cache directory (:func:`dcm_drake.robots.paths.cache_dir`);
- collision geometry: unless the description keeps the model's own, every collision element is
  dropped (Drake refuses .stl/.dae collision meshes under point contact, and the controller's
  contact model is the described contact points) and one small sphere per contact point is added;
- ``<mimic>`` on fixed joints (Drake: "which has 0 DOF cannot mimic") is removed;
- joint ``friction`` (unsupported, a warning per joint) and non-SimpleTransmission transmissions
  (ignored with a warning) are removed;
- a ``<material>`` defined twice under one name ("previously defined") gets a unique name;
- actuators missing for lack of a supported ``<transmission>`` are added from the joint's
  ``<limit effort>`` (with ``add_missing_actuators``);
- collisions within the robot are filtered (:func:`filter_self_collisions`): Drake does not read
  SRDF collision-disable lists, and only the feet should touch anything.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.geometry import AddContactMaterial, CollisionFilterDeclaration, ProximityProperties, Sphere
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import FixedOffsetFrame

from dcm_drake.robots import RobotDescription
from dcm_drake.robots.checks import require_body
from dcm_drake.resources import cache_dir

# Drake's URDF parser matches "drake:..." tag names literally: keep the prefix when re-serialising.
ET.register_namespace("drake", "http://drake.mit.edu")

#: Contact material of the sole spheres (our humanoid's URDF states the same, tests check it).
#: Drake combines two point-contact stiffnesses in series, so sole/ground sees 1e6 N/m.
POINT_CONTACT_STIFFNESS = 2.0e6  # N/m, per geometry
RELAXATION_TIME = 0.01  # s (SAP)
HUNT_CROSSLEY_DISSIPATION = 20.0  # s/m (TAMSI/lagged/similar only)


def contact_properties(friction: float = 1.0) -> ProximityProperties:
    """The sole spheres' (and the ground's) contact material."""
    properties = ProximityProperties()
    AddContactMaterial(
        dissipation=HUNT_CROSSLEY_DISSIPATION,
        point_stiffness=POINT_CONTACT_STIFFNESS,
        friction=CoulombFriction(friction, friction),
        properties=properties,
    )
    properties.AddProperty("material", "relaxation_time", RELAXATION_TIME)
    return properties


def sole_pose_in_body(foot) -> RigidTransform:
    """X_BS: the described sole frame in its foot body."""
    return RigidTransform(RollPitchYaw(foot.sole_rpy), np.asarray(foot.sole_xyz, dtype=float))


def model_path(description: RobotDescription) -> Path:
    path = description.resolve_path(description.model)
    if not path.is_file():
        raise FileNotFoundError(f"robot {description.name}: model file not found: {path}")
    return path


def _obj_for(stl: Path) -> Path:
    """The cached .obj conversion of a visual .stl mesh (converted on first use)."""
    stat = stl.stat()
    key = hashlib.sha1(f"{stl.resolve()}|{stat.st_size}|{stat.st_mtime_ns}".encode()).hexdigest()[:16]
    obj = cache_dir() / "meshes" / f"{stl.stem}-{key}.obj"
    if not obj.is_file():
        try:
            import trimesh
        except ImportError:
            raise ImportError(
                "converting .stl visual meshes for Meshcat needs trimesh: pip install 'dcm_drake[robots]'"
            ) from None
        obj.parent.mkdir(parents=True, exist_ok=True)
        mesh = trimesh.load(str(stl), force="mesh")
        partial = obj.with_suffix(f".{np.random.default_rng().integers(1 << 30)}.tmp")
        mesh.export(str(partial), file_type="obj")
        partial.replace(obj)  # atomic: parallel workers never read half a file
    return obj


def _fix_meshes(root, description, model_dir: Path) -> None:
    for element in root.iter():
        if element.tag not in ("visual", "collision"):
            continue
        for mesh in element.iter("mesh"):
            url = mesh.get("filename", "")
            path = description.resolve_path(url) if url.startswith("package://") else (model_dir / url)
            if element.tag == "visual" and path.suffix.lower() == ".stl":
                path = _obj_for(path)
            mesh.set("filename", path.resolve().as_uri())  # a string model needs absolute URIs


def _drop_collisions(root) -> None:
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            link.remove(collision)


def _drop_fixed_mimics(root) -> None:
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and joint.get("type") == "fixed":
            joint.remove(mimic)


def _drop_unsupported(root) -> None:
    """Joint friction (MultibodyPlant has none: a warning per joint) and transmissions of types
    other than SimpleTransmission (ignored with a warning; their joints then get actuators from
    ``add_missing_actuators``)."""
    for dynamics in root.iter("dynamics"):
        dynamics.attrib.pop("friction", None)
    for transmission in root.findall("transmission"):
        kind = transmission.find("type")
        kind = transmission.get("type", "") if kind is None else (kind.text or "")
        if not kind.strip().endswith("SimpleTransmission"):
            root.remove(transmission)


def _rename_repeated_materials(root) -> None:
    """A material defined (with a colour or texture) more than once gets a fresh name each time."""
    defined = {}
    for material in root.iter("material"):
        if material.find("color") is None and material.find("texture") is None:
            continue  # a reference, not a definition
        name = material.get("name", "")
        count = defined.get(name, 0)
        defined[name] = count + 1
        if count:
            material.set("name", f"{name}__{count}")


def _edit_inertials(root, edits) -> None:
    """Scales and shifts link inertias: ``edits[link] = (scale, shift)``, the link's mass and
    rotational inertia times ``scale`` and its CoM moved by ``shift`` (3, in the link frame; the
    rotational inertia about the CoM stays)."""
    links = {link.get("name"): link for link in root.iter("link")}
    for name, (scale, shift) in edits.items():
        inertial = links[name].find("inertial")
        if inertial is None:
            continue  # a massless link
        mass = inertial.find("mass")
        mass.set("value", repr(scale * float(mass.get("value"))))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                if inertia.get(key) is not None:
                    inertia.set(key, repr(scale * float(inertia.get(key))))
        origin = inertial.find("origin")
        if origin is None:
            origin = ET.SubElement(inertial, "origin")
        xyz = np.array([float(c) for c in origin.get("xyz", "0 0 0").split()]) + np.asarray(shift, dtype=float)
        origin.set("xyz", " ".join(repr(float(c)) for c in xyz))


def fixed_model_tree(description: RobotDescription, inertia_edits=None):
    """The model's URDF as an XML tree, with the fixes of the module docstring applied (and the
    ``inertia_edits`` of :func:`_edit_inertials`: the simulated robot's model error)."""
    path = model_path(description)
    if path.suffix.lower() != ".urdf":
        raise ValueError(f"robot {description.name}: only URDF models are supported, got {path.name}")
    root = ET.parse(path).getroot()
    _fix_meshes(root, description, path.parent)
    if not description.contact.use_model:
        _drop_collisions(root)
    _drop_fixed_mimics(root)
    _drop_unsupported(root)
    _rename_repeated_materials(root)
    if inertia_edits:
        _edit_inertials(root, inertia_edits)
    return root


def joint_effort_limits(root) -> dict:
    """``{joint name: <limit effort>}`` of a URDF tree, for the joints that state one."""
    limits = {}
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("effort") is not None:
            limits[joint.get("name")] = float(limit.get("effort"))
    return limits


def add_robot_model(plant, description: RobotDescription, inertia_edits=None):
    """Parses the described robot into ``plant`` (not finalised): fixed model, sole frames,
    contact spheres (when the plant has a scene graph), missing actuators. ``inertia_edits``:
    see :func:`_edit_inertials`. Returns the model instance."""
    root = fixed_model_tree(description, inertia_edits)  # the file is read once: the limits come from it too
    (instance,) = Parser(plant).AddModelsFromString(ET.tostring(root, encoding="unicode"), "urdf")
    _add_sole_frames_and_spheres(plant, instance, description)
    if description.add_missing_actuators:
        _add_missing_actuators(plant, instance, description, joint_effort_limits(root))
    return instance


def _add_sole_frames_and_spheres(plant, instance, description):
    for side, foot in description.feet.items():
        body = require_body(plant, instance, foot.body, f"feet.{side}.body", description)
        X_BS = sole_pose_in_body(foot)
        if not plant.HasFrameNamed(foot.sole_frame, instance):
            plant.AddFrame(FixedOffsetFrame(foot.sole_frame, body.body_frame(), X_BS))
        if description.contact.use_model or not plant.geometry_source_is_registered():
            continue  # (a controller's model has no geometry)
        radius = description.contact.sphere_radius_m
        for k, (x, y) in enumerate(foot.contact_points):
            # The sphere's lowest point (in the sole frame, z up) is the contact point.
            X_BG = X_BS @ RigidTransform([x, y, radius])
            plant.RegisterCollisionGeometry(body, X_BG, Sphere(radius), f"{side}_contact_{k}", contact_properties())


def _add_missing_actuators(plant, instance, description, efforts: dict):
    # (GetJointActuatorIndices(instance) is empty before Finalize: look at them all.)
    actuated = {int(plant.get_joint_actuator(i).joint().index()) for i in plant.GetJointActuatorIndices()}
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() != 1 or int(index) in actuated:
            continue
        effort = efforts.get(joint.name(), 0.0)
        if not effort > 0.0:
            raise ValueError(
                f"robot {description.name}: joint {joint.name()} has no actuator and no positive "
                f"<limit effort> to make one from"
            )
        plant.AddJointActuator(joint.name(), joint, effort)


def filter_self_collisions(plant, scene_graph, instance) -> None:
    """No collisions between two geometries of the robot (only the feet touch the world)."""
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(instance)]
    geometries = plant.CollectRegisteredGeometries(bodies)
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(geometries))


def srdf_group_state(path: Path, state: str) -> dict:
    """``{joint: angle}`` of an SRDF ``group_state`` (single-value joints only)."""
    if not path.is_file():
        raise FileNotFoundError(f"SRDF file not found: {path}")
    root = ET.parse(path).getroot()
    names = []
    for group_state in root.iter("group_state"):
        names.append(group_state.get("name"))
        if group_state.get("name") == state:
            angles = {}
            for joint in group_state.iter("joint"):
                values = joint.get("value", "").split()
                if len(values) == 1:
                    angles[joint.get("name")] = float(values[0])
            return angles
    raise ValueError(f"SRDF {path}: no group_state {state!r} (has: {', '.join(names) or 'none'})")

