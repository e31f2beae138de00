"""The controller's rigid-body tree (dcm_drake.control.rigid_body) against Drake's own model
queries on three robots, against finite differences of its own kinematics, and its errors."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    BallRpyJoint,
    BodyIndex,
    FixedOffsetFrame,
    JacobianWrtVariable,
    QuaternionFloatingJoint,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.framework import DiagramBuilder

from dcm_drake.control.kernels import orientation_pd, orientation_rows
from dcm_drake.control.rigid_body import TreeState, frame_jacobian_and_bias, point_jacobians
from dcm_drake.robot import build_plant
from dcm_drake.systems.centroidal import MeasuredKinematics
from dcm_drake.systems.model_tree import rigid_body_tree

kV = JacobianWrtVariable.kV


def _model(robot):
    plant, _, _ = build_plant(DiagramBuilder(), robot=robot)
    context = plant.CreateDefaultContext()
    return plant, context, rigid_body_tree(plant, context)


def _random_state(plant, context, rng):
    q = plant.GetPositions(context) + 0.4 * rng.standard_normal(plant.num_positions())
    return np.r_[q, rng.standard_normal(plant.num_velocities())]


def _frame_quantities(tree, state, row, points_B, p_BF):
    J_points = np.zeros((3 * points_B.shape[1], tree.nv))
    point_jacobians(state.S, tree.supports[row], state.R[row], state.p[row], points_B, J_points)
    J, bias, p = np.zeros((6, tree.nv)), np.zeros(6), np.zeros(3)
    frame_jacobian_and_bias(state.S, tree.supports[row], state.R[row], state.p[row], state.V[row],
                            state.A_bias[row], p_BF, J, bias, p)
    return J_points, J, bias, p


@pytest.mark.parametrize("robot", ["humanoid", "talos", "g1"])
def test_tree_is_drakes_model(robot):
    """M, h = C v - tau_g, CoM and its velocity, every body's pose, point Jacobians, frame
    Jacobians and bias accelerations equal Drake's at random states (quaternion not normalised)."""
    plant, context, tree = _model(robot)
    state, rng, W = TreeState(tree), np.random.default_rng(7), plant.world_frame()
    for _ in range(3):
        x = _random_state(plant, context, rng)
        plant.SetPositionsAndVelocities(context, x)
        state.evaluate(tree, x)
        np.testing.assert_allclose(state.M, plant.CalcMassMatrix(context), rtol=0, atol=1e-11)
        h = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        np.testing.assert_allclose(state.h, h, rtol=0, atol=1e-10)
        np.testing.assert_allclose(state.com, plant.CalcCenterOfMassPositionInWorld(context), atol=1e-13)
        np.testing.assert_allclose(state.com_velocity, plant.CalcCenterOfMassTranslationalVelocityInWorld(context),
                                   atol=1e-12)
        for row, index in enumerate(tree.body_index):
            body = plant.get_body(BodyIndex(int(index)))
            X = plant.EvalBodyPoseInWorld(context, body)
            np.testing.assert_allclose(state.R[row], X.rotation().matrix(), atol=1e-13)
            np.testing.assert_allclose(state.p[row], X.translation(), atol=1e-13)
            points, offset = rng.standard_normal((3, 3)), rng.standard_normal(3)
            J_points, J, bias, p = _frame_quantities(tree, state, row, points, offset)
            frame = body.body_frame()
            np.testing.assert_allclose(J_points, plant.CalcJacobianTranslationalVelocity(
                context, kV, frame, points, W, W), atol=1e-12)
            np.testing.assert_allclose(J, plant.CalcJacobianSpatialVelocity(context, kV, frame, offset, W, W),
                                       atol=1e-12)
            np.testing.assert_allclose(bias, plant.CalcBiasSpatialAcceleration(
                context, kV, frame, offset, W, W).get_coeffs(), atol=1e-10)
            np.testing.assert_allclose(p, X.multiply(offset), atol=1e-13)


def _advanced(plant, context, x, dt):
    """The state after ``dt`` at constant v (q integrated by Drake's MapVelocityToQDot)."""
    plant.SetPositionsAndVelocities(context, x)
    qdot = plant.MapVelocityToQDot(context, x[plant.num_positions():])
    return np.r_[x[:plant.num_positions()] + dt * qdot, x[plant.num_positions():]]


def test_jacobians_and_bias_are_the_derivatives_of_the_trees_own_kinematics():
    """Independent of Drake's queries: J v is the rate of the tree's own point positions, and
    the bias is the rate of J v at constant v (central differences of the tree itself)."""
    plant, context, tree = _model("humanoid")
    rng = np.random.default_rng(3)
    x = _random_state(plant, context, rng)
    x[:4] /= np.linalg.norm(x[:4])
    v, dt = x[plant.num_positions():], 1e-6
    before, now, after = TreeState(tree), TreeState(tree), TreeState(tree)
    now.evaluate(tree, x)
    before.evaluate(tree, _advanced(plant, context, x, -dt))
    after.evaluate(tree, _advanced(plant, context, x, dt))
    offset = np.array([0.05, -0.02, -0.1])
    for row in range(tree.n_bodies):
        (_, J_before, _, p_before), (_, J, bias, _), (_, J_after, _, p_after) = (
            _frame_quantities(tree, s, row, np.zeros((3, 1)), offset) for s in (before, now, after))
        np.testing.assert_allclose(J[3:] @ v, (p_after - p_before) / (2 * dt), atol=1e-7)
        np.testing.assert_allclose(bias, (J_after @ v - J_before @ v) / (2 * dt), atol=1e-5)
        dR = (after.R[row] - before.R[row]) / (2 * dt) @ now.R[row].T  # the skew matrix of w
        np.testing.assert_allclose(J[:3] @ v, [dR[2, 1], dR[0, 2], dR[1, 0]], atol=1e-7)


def test_mass_matrix_gives_the_kinetic_energy_of_the_bodies():
    """1/2 v^T M v (less the rotors' share) is the sum of the bodies' kinetic energies, from the
    tree's own body velocities and inertias."""
    plant, context, tree = _model("humanoid")
    x = _random_state(plant, context, np.random.default_rng(5))
    state = TreeState(tree)
    state.evaluate(tree, x)
    v = x[plant.num_positions():]
    energy = 0.0
    for row in range(tree.n_bodies):
        R, w = state.R[row], state.V[row, :3]
        c = state.p[row] + R @ tree.com[row]
        v_c = state.V[row, 3:] + np.cross(w, c)
        energy += 0.5 * tree.mass[row] * v_c @ v_c + 0.5 * w @ R @ tree.inertia[row] @ R.T @ w
    rotors = 0.5 * tree.reflected_inertia @ v**2
    assert 0.5 * v @ state.M @ v - rotors == pytest.approx(energy, rel=1e-12)


def test_orientation_rows_are_the_frames_angular_pd():
    """orientation_rows: the frame's angular Jacobian rows and PD - bias, by Drake's queries."""
    plant, context, tree = _model("humanoid")
    kinematics = MeasuredKinematics(plant)
    x = _random_state(plant, context, np.random.default_rng(2))
    plant.SetPositionsAndVelocities(context, x)
    state = kinematics.tree_state(x)
    frame = plant.GetBodyByName("torso").body_frame()
    row, R_des = kinematics.body_row(frame.body()), RotationMatrix.MakeYRotation(0.1).matrix()
    R_BF = RotationMatrix.MakeZRotation(0.3).matrix()
    J_rows, rhs = np.zeros((3, tree.nv)), np.zeros(3)
    orientation_rows(state.S, tree.supports[row], state.R[row], state.V[row], state.A_bias[row], R_BF, R_des,
                     100.0, 20.0, J_rows, rhs)
    W = plant.world_frame()
    J = plant.CalcJacobianSpatialVelocity(context, kV, frame, np.zeros(3), W, W)[:3]
    bias = plant.CalcBiasSpatialAcceleration(context, kV, frame, np.zeros(3), W, W).rotational()
    R = frame.CalcRotationMatrixInWorld(context).matrix() @ R_BF
    np.testing.assert_allclose(J_rows, J, atol=1e-12)
    np.testing.assert_allclose(rhs, orientation_pd(R, J @ x[plant.num_positions():], R_des, 100.0, 20.0) - bias,
                               atol=1e-10)


def test_measured_kinematics_evaluates_once_per_state():
    plant, _, _ = _model("humanoid")
    kinematics = MeasuredKinematics(plant)
    x = _random_state(plant, plant.CreateDefaultContext(), np.random.default_rng(1))
    first = kinematics.tree_state(x)
    M = first.M.copy()
    assert kinematics.tree_state(x.copy()) is first and np.array_equal(first.M, M)
    kinematics.tree_state(x + 0.01)
    assert not np.array_equal(first.M, M)  # buffers reused: valid until the next state
    with pytest.raises(ValueError):
        first.M[0, 0] = 1.0  # read-only for callers


def _two_bodies(joint):
    """A floating body with a child on ``joint(plant, parent, child)``."""
    plant = MultibodyPlant(0.0)
    inertia = SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.1))
    parent = plant.AddRigidBody("parent", inertia)
    child = plant.AddRigidBody("child", inertia)
    joint(plant, parent, child)
    plant.Finalize()
    return plant


def test_unsupported_joints_are_named():
    plant = _two_bodies(lambda plant, parent, child: plant.AddJoint(
        BallRpyJoint("shoulder", parent.body_frame(), child.body_frame())))
    with pytest.raises(ValueError, match="'shoulder' is a ball_rpy joint"):
        MeasuredKinematics(plant)


def test_floating_joint_with_an_offset_frame_is_refused():
    def joints(plant, parent, child):
        frame = plant.AddFrame(FixedOffsetFrame("offset", parent.body_frame(), RigidTransform([0.0, 0.0, 0.1])))
        plant.AddJoint(QuaternionFloatingJoint("base", plant.world_frame(), frame))
        plant.AddJoint(RevoluteJoint("hinge", parent.body_frame(), child.body_frame(), [0.0, 0.0, 1.0]))

    with pytest.raises(ValueError, match="floating joint 'base' must join the world frame and its body's frame"):
        MeasuredKinematics(_two_bodies(joints))


def test_evaluating_another_tree_uses_its_arrays():
    """TreeState.evaluate reads the tree it is given (its arrays' table is rebuilt for a new tree)."""
    import dataclasses

    plant, context, tree = _model("humanoid")
    heavier = dataclasses.replace(tree, mass=2.0 * tree.mass, inertia=2.0 * tree.inertia)
    x = _random_state(plant, context, np.random.default_rng(4))
    state = TreeState(tree)
    state.evaluate(tree, x)
    M = state.M.copy()
    state.evaluate(heavier, x)
    fresh = TreeState(heavier)
    fresh.evaluate(heavier, x)
    assert np.array_equal(state.M, fresh.M) and not np.array_equal(state.M, M)
    np.testing.assert_allclose(state.M - np.diag(tree.reflected_inertia),
                               2.0 * (M - np.diag(tree.reflected_inertia)), rtol=1e-12, atol=1e-12)
