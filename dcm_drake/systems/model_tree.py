"""Reads a :class:`~dcm_drake.control.rigid_body.RigidBodyTree` off a MultibodyPlant: the bodies in
topological order with their joints, inertias (the plant's parameters in ``context``: a scaled
model's masses included), rotor inertias and gravity."""

from __future__ import annotations

import numpy as np

from dcm_drake.control.rigid_body import FLOATING, PRISMATIC, REVOLUTE, WELD, RigidBodyTree

_JOINT_TYPES = {"weld": WELD, "revolute": REVOLUTE, "prismatic": PRISMATIC, "quaternion_floating": FLOATING}


def _pose(rigid_transform):
    return rigid_transform.rotation().matrix(), np.asarray(rigid_transform.translation(), dtype=float)


def _is_identity(R, p) -> bool:
    return bool(np.array_equal(R, np.eye(3)) and not p.any())


def _body_order(plant):
    """``[(body, joint)]`` with each body after its parent (breadth first from the world)."""
    joint_of = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        joint_of[joint.child_body().index()] = joint
    children = {}
    for joint in joint_of.values():
        children.setdefault(joint.parent_body().index(), []).append(joint.child_body().index())
    order, frontier = [], [plant.world_body().index()]
    while frontier:
        frontier = [child for body in frontier for child in sorted(children.get(body, []))]
        order += frontier
    return [(plant.get_body(b), joint_of[b]) for b in order]


def rigid_body_tree(plant, context) -> RigidBodyTree:
    """The tree of ``plant`` (finalised) with its parameters in ``context``.

    Raises ValueError naming a joint of a type the tree does not model (it models revolute,
    prismatic and weld joints and quaternion floating joints on the world), or a plant whose
    velocities are not one per joint degree of freedom.
    """
    bodies = _body_order(plant)
    nv = plant.num_velocities()
    row_of = {plant.world_body().index(): -1}
    columns = {name: [] for name in ("parent", "joint_type", "q_start", "v_start", "R_PF", "p_PF", "axis",
                                     "R_MB", "p_MB", "mass", "com", "inertia")}
    dof_body = np.full(nv, -1, dtype=np.int64)
    for row, (body, joint) in enumerate(bodies):
        row_of[body.index()] = row
        kind = _JOINT_TYPES.get(joint.type_name())
        if kind is None:
            raise ValueError(f"joint {joint.name()!r} is a {joint.type_name()} joint: the controller's model "
                             f"handles {', '.join(_JOINT_TYPES)} joints only")
        R_PF, p_PF = _pose(joint.frame_on_parent().GetFixedPoseInBodyFrame())
        R_BM, p_BM = _pose(joint.frame_on_child().GetFixedPoseInBodyFrame())
        if kind == FLOATING and not (joint.parent_body().index() == plant.world_body().index()
                                     and _is_identity(R_PF, p_PF) and _is_identity(R_BM, p_BM)):
            raise ValueError(f"floating joint {joint.name()!r} must join the world frame and its body's frame "
                             f"(no offset frames)")
        axis = np.zeros(3)
        if kind == REVOLUTE:
            axis = np.asarray(joint.revolute_axis(), dtype=float)
        elif kind == PRISMATIC:
            axis = np.asarray(joint.translation_axis(), dtype=float)
        inertia = body.CalcSpatialInertiaInBodyFrame(context)
        com = np.asarray(inertia.get_com(), dtype=float)
        columns["parent"].append(row_of[joint.parent_body().index()])
        columns["joint_type"].append(kind)
        columns["q_start"].append(joint.position_start())
        columns["v_start"].append(joint.velocity_start())
        columns["R_PF"].append(R_PF)
        columns["p_PF"].append(p_PF)
        columns["axis"].append(axis)
        columns["R_MB"].append(R_BM.T)
        columns["p_MB"].append(-R_BM.T @ p_BM)
        columns["mass"].append(inertia.get_mass())
        columns["com"].append(com)
        columns["inertia"].append(inertia.Shift(com).CalcRotationalInertia().CopyToFullMatrix3())
        dof_body[joint.velocity_start():joint.velocity_start() + joint.num_velocities()] = row
    if np.any(dof_body < 0):
        raise ValueError("the plant has velocities that belong to no joint")
    reflected = np.zeros(nv)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        reflected[actuator.joint().velocity_start()] += actuator.default_reflected_inertia()
    parent = np.array(columns.pop("parent"), dtype=np.int64)
    supports = np.zeros((len(bodies), nv), dtype=bool)
    for row in range(len(bodies)):
        if parent[row] >= 0:
            supports[row] = supports[parent[row]]
        supports[row, dof_body == row] = True
    ints = {name: np.array(columns.pop(name), dtype=np.int64) for name in ("joint_type", "q_start", "v_start")}
    floats = {name: np.array(value, dtype=float).reshape(len(bodies), *np.shape(value[0])) for name, value in columns.items()}
    arrays = dict(parent=parent, **ints, **floats, reflected_inertia=reflected,
                  gravity=np.asarray(plant.gravity_field().gravity_vector(), dtype=float),
                  dof_body=dof_body, supports=supports,
                  body_index=np.array([int(body.index()) for body, _ in bodies], dtype=np.int64))
    for value in arrays.values():
        value.setflags(write=False)
    return RigidBodyTree(**arrays)
