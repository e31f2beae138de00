"""Checks of the whole-body QP controller (dcm_drake.control.qp and
dcm_drake.systems.whole_body_controller): one-tick isolation, failure fallback, argument checks,
and closed-loop simulations (standing, standing on one leg, pushes) with a test-local DCM law."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from conftest import needs_robot_data

from dcm_drake.control.qp import WholeBodyQp, rotation_log, rpy_to_rotation
from dcm_drake.method.walking_plan import SIDES
from dcm_drake.robot import build_plant, robot_info, standing_positions

HUMANOID = robot_info("humanoid")
from dcm_drake.systems.whole_body_controller import (
    WholeBodyController,
    WholeBodyControllerParams,
)

PARAMS = WholeBodyControllerParams(b=math.sqrt(0.94 / 9.81))  # the tests' own DCM law uses the same b


# ---------------------------------------------------------------------------------------------
# Test-local helpers: a DCM tracking law, foot references, a push source.

def quintic(s):
    """Smooth 0 -> 1 step (zero velocity and acceleration at both ends), with derivatives."""
    s = min(max(s, 0.0), 1.0)
    return (10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4,
            60 * s - 180 * s**2 + 120 * s**3)


class DcmLaw(LeafSystem):
    """v = xi_ref + (1 + k_xi b)(xi - xi_ref), xi = x + b xdot, from the plant state.

    ``xi_ref(t)`` = ``start`` moved to ``goal`` (x, y only) by a quintic over
    [t_move, t_move + move_duration]; z = the initial CoM height."""

    def __init__(self, plant, start, goal=None, t_move=0.0, move_duration=1.0, k_xi=3.0,
                 b=PARAMS.b):
        super().__init__()
        self._plant, self._ctx = plant, plant.CreateDefaultContext()
        self._start = np.asarray(start, float)
        self._goal = self._start if goal is None else np.asarray(goal, float)
        self._t_move, self._T, self._k, self._b = t_move, move_duration, k_xi, b
        self._nq = plant.num_positions()
        self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("vrp_cmd", 3, self._calc)

    def xi_ref(self, t):
        s, sd, _ = quintic((t - self._t_move) / self._T)
        return self._start + s * (self._goal - self._start)

    def _calc(self, context, output):
        x = self.get_input_port().Eval(context)
        self._plant.SetPositionsAndVelocities(self._ctx, x)
        com = self._plant.CalcCenterOfMassPositionInWorld(self._ctx)
        com_dot = self._plant.CalcCenterOfMassTranslationalVelocityInWorld(self._ctx)
        xi = com + self._b * com_dot
        xi_ref = self.xi_ref(context.get_time())
        output.SetFromVector(xi_ref + (1.0 + self._k * self._b) * (xi - xi_ref))


class FootRefs(LeafSystem):
    """foot_refs (20) and contact_state (2): feet at ``sole_positions``; optionally the right foot
    released at ``t_release`` and raised by ``lift`` m with a quintic over ``rise_duration``."""

    def __init__(self, sole_positions, t_release=None, lift=0.0, rise_duration=1.0):
        super().__init__()
        self._p = np.asarray(sole_positions, float)
        self._t_release, self._lift, self._T = t_release, lift, rise_duration
        self.DeclareVectorOutputPort("foot_refs", 20, self._calc_refs)
        self.DeclareVectorOutputPort("contact_state", 2, self._calc_contact)

    def _released(self, t):
        return self._t_release is not None and t >= self._t_release

    def _calc_refs(self, context, output):
        refs = np.zeros(20)
        for i in range(2):
            refs[10 * i:10 * i + 3] = self._p[i]
        t = context.get_time()
        if self._released(t):
            s, sd, sdd = quintic((t - self._t_release) / self._T)
            refs[10 + 2] += self._lift * s
            refs[10 + 5] = self._lift * sd / self._T
            refs[10 + 8] = self._lift * sdd / self._T**2
        output.SetFromVector(refs)

    def _calc_contact(self, context, output):
        output.SetFromVector([1.0, 0.0 if self._released(context.get_time()) else 1.0])


class Push(LeafSystem):
    """A constant world-frame force at the pelvis origin during [t0, t0 + duration)."""

    def __init__(self, plant, force, t0, duration):
        super().__init__()
        self._body = plant.GetBodyByName("pelvis").index()
        self._force, self._t0, self._t1 = np.asarray(force, float), t0, t0 + duration
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc)

    def _calc(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body
        push.p_BoBq_B = np.zeros(3)
        t = context.get_time()
        force = self._force if self._t0 <= t < self._t1 else np.zeros(3)
        push.F_Bq_W = SpatialForce(np.zeros(3), force)
        output.set_value([push])


def standing_reference(robot="humanoid"):
    """(plant, instance, q0, CoM, sole positions) of the robot's standing pose."""
    builder = DiagramBuilder()
    plant, _, instance = build_plant(builder, robot=robot)
    q0 = standing_positions(plant, instance, robot_info(robot))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    com = plant.CalcCenterOfMassPositionInWorld(context)
    soles = np.array([plant.GetFrameByName(robot_info(robot).feet[s].sole_frame)
                      .CalcPoseInWorld(context).translation() for s in SIDES])
    return plant, instance, q0, com, soles


class Rig:
    """Plant + controller + DCM law + feet references (+ optional push), ready to simulate."""

    def __init__(self, params=PARAMS, vrp_goal=None, t_move=0.0, move_duration=1.5,
                 t_release=None, lift=0.0, push=None, k_xi=3.0):
        builder = DiagramBuilder()
        plant, _, instance = build_plant(builder)
        self.plant = plant
        self.q0 = standing_positions(plant, instance)
        ctx = plant.CreateDefaultContext()
        plant.SetPositions(ctx, self.q0)
        self.com0 = plant.CalcCenterOfMassPositionInWorld(ctx)
        self.soles0 = np.array([self.sole_frame(s).CalcPoseInWorld(ctx).translation()
                                for s in SIDES])
        self.controller = builder.AddSystem(WholeBodyController(plant, params))
        goal = None if vrp_goal is None else np.r_[vrp_goal, self.com0[2]]
        self.law = builder.AddSystem(DcmLaw(plant, self.com0, goal, t_move, move_duration,
                                            k_xi, params.b))
        refs = builder.AddSystem(FootRefs(self.soles0, t_release, lift))
        c = self.controller
        builder.Connect(plant.get_state_output_port(), c.GetInputPort("plant_state"))
        builder.Connect(plant.get_state_output_port(), self.law.get_input_port())
        builder.Connect(self.law.get_output_port(), c.GetInputPort("vrp_cmd"))
        builder.Connect(refs.GetOutputPort("foot_refs"), c.GetInputPort("foot_refs"))
        builder.Connect(refs.GetOutputPort("contact_state"), c.GetInputPort("contact_state"))
        builder.Connect(c.GetOutputPort("joint_torques"), plant.get_actuation_input_port(instance))
        if push is not None:
            pusher = builder.AddSystem(Push(plant, *push))
            builder.Connect(pusher.get_output_port(), plant.get_applied_spatial_force_input_port())
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.controller_context = c.GetMyContextFromRoot(self.context)
        plant.SetPositions(self.plant_context, self.q0)

    def sole_frame(self, side):
        return self.plant.GetFrameByName(HUMANOID.feet[side].sole_frame)

    def observe(self):
        ctx = self.plant_context
        return {
            "com": self.plant.CalcCenterOfMassPositionInWorld(ctx),
            "soles": np.array([self.sole_frame(s).CalcPoseInWorld(ctx).translation()
                               for s in SIDES]),
            "tau": self.controller.GetOutputPort("joint_torques").Eval(self.controller_context),
            "failures": self.controller.GetOutputPort("qp_failures")
            .Eval(self.controller_context)[0],
        }

    def run(self, t_end, dt=0.01):
        """Simulates to t_end, sampling observe() every dt; returns times and samples."""
        times, samples = [], []
        t = 0.0
        self.simulator.Initialize()
        while t < t_end - 1e-9:
            t = min(t + dt, t_end)
            self.simulator.AdvanceTo(t)
            times.append(t)
            samples.append(self.observe())
        return np.array(times), samples


def standing_inputs(com, soles):
    refs = np.zeros(20)
    for i in range(2):
        refs[10 * i:10 * i + 3] = soles[i]
    return refs


# ---------------------------------------------------------------------------------------------
# Pure helpers.

def test_rotation_log_inverts_rpy():
    rng = np.random.default_rng(1)
    for _ in range(50):
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0.0, math.pi - 1e-3)
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
        np.testing.assert_allclose(rotation_log(R), angle * axis, atol=1e-7)
    # Near pi the axis is still recovered (up to the sign that pi makes irrelevant).
    R = np.diag([1.0, -1.0, -1.0])
    np.testing.assert_allclose(np.abs(rotation_log(R)), [math.pi, 0, 0], atol=1e-9)
    # Drake's convention.
    from pydrake.math import RollPitchYaw
    rpy = [0.3, -0.2, 1.1]
    np.testing.assert_allclose(rpy_to_rotation(rpy), RollPitchYaw(rpy).ToRotationMatrix().matrix(),
                               atol=1e-12)


# ---------------------------------------------------------------------------------------------
# Construction.

def test_ports_and_sizes():
    plant, *_ = standing_reference()
    c = WholeBodyController(plant)
    sizes = {c.get_input_port(i).get_name(): c.get_input_port(i).size()
             for i in range(c.num_input_ports())}
    assert sizes == {"plant_state": plant.num_multibody_states(), "vrp_cmd": 3,
                     "perturbation_force": 3, "contact_state": 2, "foot_refs": 20,
                     "torso_rpy_ref": 3}
    outputs = {c.get_output_port(i).get_name(): c.get_output_port(i).size()
               for i in range(c.num_output_ports())}
    assert outputs == {"joint_torques": 19, "contact_force_cmd": 3, "qp_failures": 1}


def test_bad_arguments_raise():
    plant, *_ = standing_reference()
    with pytest.raises(ValueError, match="period"):
        WholeBodyController(plant, period=0.0)
    with pytest.raises(ValueError, match="period"):
        WholeBodyController(plant, period=-1e-3)
    with pytest.raises(ValueError, match="swing_kp"):
        WholeBodyController(plant, replace(PARAMS, swing_kp=-1.0))
    with pytest.raises(ValueError, match="torque_limit_fraction"):
        WholeBodyController(plant, replace(PARAMS, torque_limit_fraction=1.5))
    with pytest.raises(ValueError, match="b must be >= 0"):
        WholeBodyController(plant, replace(PARAMS, b=-1.0))
    with pytest.raises(ValueError, match="pelvis_weight must be finite"):
        WholeBodyController(plant, replace(PARAMS, pelvis_weight=float("nan")))
    info = replace(HUMANOID, actuated_joint_names=HUMANOID.actuated_joint_names[:-1])
    with pytest.raises(ValueError, match="actuated_joint_names"):
        WholeBodyController(plant, robot=info)
    from pydrake.multibody.plant import MultibodyPlant
    with pytest.raises(ValueError, match="finalized"):
        WholeBodyController(MultibodyPlant(1e-3))


def test_params_load_from_yaml():
    from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
    loaded = yaml_load_typed(schema=WholeBodyControllerParams, data="swing_kp: 300.0\n")
    assert loaded.swing_kp == 300.0 and loaded.b == WholeBodyControllerParams().b
    assert yaml_load_typed(schema=WholeBodyControllerParams,
                           data=yaml_dump_typed(PARAMS)) == PARAMS


# ---------------------------------------------------------------------------------------------
# 1. Isolation: one update at the static standing state.

def isolated_controller(params=PARAMS, state=None, vrp=None):
    """Controller in a diagram with constant inputs; returns (controller, root context, ...)."""
    plant, instance, q0, com, soles = standing_reference()
    builder = DiagramBuilder()
    plant2, _, _ = build_plant(builder)
    c = builder.AddSystem(WholeBodyController(plant2, params))
    x0 = np.r_[q0, np.zeros(plant.num_velocities())] if state is None else state
    sources = {
        "plant_state": x0,
        "vrp_cmd": com if vrp is None else vrp,
        "contact_state": np.ones(2),
        "foot_refs": standing_inputs(com, soles),
    }
    for name, value in sources.items():
        src = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(src.get_output_port(), c.GetInputPort(name))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return c, diagram, context, plant2, com, soles


def test_static_standing_single_update():
    c, diagram, context, plant, com, soles = isolated_controller()
    ctx = c.GetMyContextFromRoot(context)
    updated = c.EvalUniquePeriodicDiscreteUpdate(ctx)
    tau = updated.get_vector(0).value()
    force_cmd = updated.get_vector(1).value()
    result = c.last_result
    assert result.success
    weight = c.mass * 9.81
    np.testing.assert_allclose(result.force_sum, [0, 0, weight], atol=0.01 * weight)
    np.testing.assert_allclose(force_cmd, result.force_sum)
    # Floating-base accelerations ~ 0 (angular rad/s^2, linear m/s^2).
    assert np.max(np.abs(result.vdot[:6])) < 1e-3
    assert np.all(np.isfinite(tau))
    assert np.all(np.abs(tau) <= PARAMS.torque_limit_fraction * c.torque_limits + 1e-9)
    assert updated.get_vector(2).value()[0] == 0
    # The crouched stance loads the knees (~60 N m each, half the weight on a ~0.16 m lever), so
    # not all torques are zero, but a static stance needs well under half of every effort limit ...
    assert 10.0 < np.max(np.abs(tau)) and np.all(np.abs(tau) < 0.5 * c.torque_limits)
    # ... and the symmetric stance gives the same pitch torques on both legs.
    names = HUMANOID.actuated_joint_names
    for joint in ("hip_pitch", "knee", "ankle_pitch"):
        left, right = tau[names.index(f"l_{joint}")], tau[names.index(f"r_{joint}")]  # humanoid names
        assert abs(left - right) < 0.02 * max(abs(left), 1.0), (joint, left, right)
    # Each foot's CoP (in its foot frame) inside the sole; forces within the QP's pyramid.
    for i, side in enumerate(SIDES):
        f = result.forces[4 * i:4 * i + 4]
        assert np.all(f[:, 2] >= PARAMS.min_normal_force - 1e-6)
        assert np.all(np.abs(f[:, :2]) <= PARAMS.friction_coefficient * f[:, 2:3] + 1e-6)
        foot = HUMANOID.feet[side]
        cop = f[:, 2] @ foot.contact_points / f[:, 2].sum()  # in the foot body frame
        sole = plant.GetFrameByName(foot.sole_frame).GetFixedPoseInBodyFrame()
        cop_in_sole = sole.inverse().multiply(cop)[:2]
        low, high = foot.outline.min(axis=0), foot.outline.max(axis=0)
        assert np.all((low < cop_in_sole) & (cop_in_sole < high))
    # The torques reproduce the QP's accelerations through the plant's own dynamics.
    plant_ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(plant_ctx, c.GetInputPort("plant_state").Eval(ctx))
    M = plant.CalcMassMatrix(plant_ctx)
    h = plant.CalcBiasTerm(plant_ctx) - plant.CalcGravityGeneralizedForces(plant_ctx)
    Jc = np.vstack([plant.CalcJacobianTranslationalVelocity(
        plant_ctx, JacobianWrtVariable.kV,
        plant.GetBodyByName(HUMANOID.feet[s].body).body_frame(),
        HUMANOID.feet[s].contact_points.T, plant.world_frame(), plant.world_frame()) for s in SIDES])
    residual = M @ result.vdot + h - plant.MakeActuationMatrix() @ tau - Jc.T @ result.forces.ravel()
    assert np.max(np.abs(residual)) < 1e-6


@pytest.mark.parametrize("robot, left_pyramid", [
    ("humanoid", None),
    ("humanoid", (0.4, 12.0)),  # the left foot's own friction margin and minimum normal force
    pytest.param("g1", None, marks=needs_robot_data()),  # off-centre, non-rectangular points
    pytest.param("talos", None, marks=needs_robot_data()),
])
def test_reduced_qp_matches_full_qp(robot, left_pyramid):
    """The eliminated QP gives the optimum of the full (f, vdot) problem, solved here directly,
    for each robot's contacts (each with its own points, friction margin, minimum normal force)."""
    import daqp
    plant, instance, q0, com, soles = standing_reference(robot)
    c = WholeBodyController(plant, PARAMS, robot=robot_info(robot))
    if left_pyramid is not None:
        mu, f_min = left_pyramid
        c.contacts = (replace(c.contacts[0], friction_coefficient=mu, min_normal_force=f_min), c.contacts[1])
        c.qp = WholeBodyQp(nv=c.qp.nv, floating_velocity_indices=c.qp.fb, actuated_velocity_indices=c.qp.act,
                           contacts=c.contacts, torque_limits=c.qp.tau_limits, n_task_rows=c.qp.n_task,
                           force_sum_weight=PARAMS.force_sum_weight, force_regularization=PARAMS.force_regularization,
                           acceleration_regularization=PARAMS.acceleration_regularization,
                           posture_weights=c.qp._posture_w, max_iterations=PARAMS.max_iterations,
                           position_limits=(c.qp.q_lower, c.qp.q_upper),
                           limit_horizon_s=PARAMS.joint_limit_horizon_s)
    foot_of_point = np.repeat(np.arange(2), [contact.n_points for contact in c.contacts])
    rng = np.random.default_rng(3)
    x = np.r_[q0, 0.05 * rng.standard_normal(plant.num_velocities())]
    x[7:plant.num_positions()] += 0.02 * rng.standard_normal(plant.num_positions() - 7)
    refs = standing_inputs(com, soles)
    refs[12] += 0.03
    drake = plant.CreateDefaultContext()  # Drake's own model at x, for the full problem
    plant.SetPositionsAndVelocities(drake, x)
    for contact in ([True, True], [True, False]):
        r = c.solve_qp(x, com + [0.01, -0.02, 0.0], np.zeros(3), contact, refs, [0.0, 0.05, 0.1])
        assert r.success
        qp, nf, nv = c.qp, c.qp.nf, c.qp.nv
        # Full problem in x = [f (24), vdot (25)].
        H = np.zeros((nf + nv, nf + nv))
        g = np.zeros(nf + nv)
        S = np.tile(np.eye(3), (1, qp.nc))
        H[:nf, :nf] = PARAMS.force_sum_weight * S.T @ S + PARAMS.force_regularization * np.eye(nf)
        g[:nf] = -PARAMS.force_sum_weight * S.T @ c.desired_contact_force(
            plant.CalcCenterOfMassPositionInWorld(drake), com + [0.01, -0.02, 0.0])
        WJ = c._task_w[:, None] * c._task_J
        H[nf:, nf:] = qp._H_vv_const + c._task_J.T @ WJ
        g[nf:] = -c._task_rhs @ WJ
        M = plant.CalcMassMatrix(drake)
        h = (plant.CalcBiasTerm(drake) - plant.CalcGravityGeneralizedForces(drake)
             + c._damping * x[plant.num_positions():])
        v = x[plant.num_positions():]
        g[nf + qp.joints] -= qp._posture_w * (
            PARAMS.posture_kp * (c._q_nominal - x[c._q_index]) - PARAMS.posture_kd * v[qp.joints])
        rows, lo, hi = [], [], []
        def add(row, low, high):
            rows.append(row); lo.append(low); hi.append(high)
        for i in range(6):
            add(np.r_[-c._Jc[:, i], M[i]], -h[i], -h[i])
        for foot in range(2):
            for k in range(6):
                if contact[foot]:
                    b = c._foot_rhs[6 * foot + k]
                    add(np.r_[np.zeros(nf), c._foot_J[6 * foot + k]], b, b)
        for j, (vi, lim) in enumerate(zip(qp.act, qp.tau_limits)):
            add(np.r_[-c._Jc[:, vi], M[vi]], -lim - h[vi], lim - h[vi])
        # Joint limits on the joints no stance foot fixes: vdot within 2 (q_lim - q - h v) / h^2.
        fixed = {vi for foot in range(2) if contact[foot] for vi in c.contacts[foot].velocity_indices}
        hz = PARAMS.joint_limit_horizon_s
        for j, vi in enumerate(qp.joints):
            if vi in fixed:
                continue
            drift = x[c._q_index[j]] + hz * v[vi]
            upper = 2.0 / hz**2 * (qp.q_upper[j] - drift)
            lower = min(2.0 / hz**2 * (qp.q_lower[j] - drift), upper)
            add(np.r_[np.zeros(nf), np.eye(nv)[vi]], max(lower, -1e30), min(upper, 1e30))
        for p in range(qp.nc):
            for axis in (0, 1):
                for sign in (1.0, -1.0):
                    row = np.zeros(nf + nv)
                    row[3 * p + axis] = sign
                    row[3 * p + 2] = -c.contacts[foot_of_point[p]].friction_coefficient
                    add(row, -1e30, 0.0)
        n_eq_rows = 6 + 6 * sum(contact)
        bl_s = np.full(nf, -1e30)
        bu_s = np.full(nf, 1e30)
        for p in range(qp.nc):
            if contact[foot_of_point[p]]:
                bl_s[3 * p + 2] = c.contacts[foot_of_point[p]].min_normal_force
            else:
                bl_s[3 * p:3 * p + 3] = bu_s[3 * p:3 * p + 3] = 0.0
        sense = np.zeros(nf + len(rows), dtype=np.int32)
        sense[nf:nf + n_eq_rows] = 5
        sense[:nf][bl_s == bu_s] = 5
        xf, _, flag, _ = daqp.solve(H, g, np.array(rows), np.r_[bu_s, hi], np.r_[bl_s, lo], sense)
        assert flag == 1
        np.testing.assert_allclose(r.forces.ravel(), xf[:nf], atol=1e-4)
        np.testing.assert_allclose(r.vdot, xf[nf:], atol=1e-5)


@pytest.mark.parametrize("robot", ["humanoid", pytest.param("talos", marks=needs_robot_data())])
def test_task_rows_are_drakes_jacobians_and_the_pd_laws(robot):
    """One foot in contact, one swinging: the rows the controller hands its QP are Drake's
    Jacobians of the contact points, soles, base and upper-body frames, with right-hand sides the
    PD laws less Drake's bias accelerations."""
    from dcm_drake.control.kernels import orientation_pd
    plant, _, q0, com, soles = standing_reference(robot)
    info = robot_info(robot)
    c = WholeBodyController(plant, PARAMS, robot=info)
    rng = np.random.default_rng(11)
    x = np.r_[q0, 0.3 * rng.standard_normal(plant.num_velocities())]
    x[7:plant.num_positions()] += 0.05 * rng.standard_normal(plant.num_positions() - 7)
    refs = standing_inputs(com, soles)
    refs[10:13] += [0.05, 0.02, 0.04]
    refs[19] = 0.2
    rpy = np.array([0.02, 0.05, 0.1])
    assert c.solve_qp(x, com, np.zeros(3), [True, False], refs, rpy).success
    context, W, kV = plant.CreateDefaultContext(), plant.world_frame(), JacobianWrtVariable.kV
    plant.SetPositionsAndVelocities(context, x)
    v = x[plant.num_positions():]
    k = 0
    for i, side in enumerate(SIDES):
        foot = info.feet[side]
        corners = np.asarray(foot.contact_points, dtype=float).T
        np.testing.assert_allclose(c._Jc[k:k + corners.size], plant.CalcJacobianTranslationalVelocity(
            context, kV, plant.GetBodyByName(foot.body).body_frame(), corners, W, W), atol=1e-12)
        k += corners.size
        sole = plant.GetFrameByName(foot.sole_frame)
        J = plant.CalcJacobianSpatialVelocity(context, kV, sole, np.zeros(3), W, W)
        bias = plant.CalcBiasSpatialAcceleration(context, kV, sole, np.zeros(3), W, W).get_coeffs()
        np.testing.assert_allclose(c._foot_J[6 * i:6 * i + 6], J, atol=1e-12)
        if i == 0:  # stance: no slip, damped
            np.testing.assert_allclose(c._foot_rhs[:6], -PARAMS.stance_kd * J @ v - bias, atol=1e-9)
        else:  # swing: PD + feed-forward towards the reference, level sole at its yaw
            rows = slice(c._feet_row0 + 6, c._feet_row0 + 12)
            X = sole.CalcPoseInWorld(context)
            a_lin = (refs[16:19] + PARAMS.swing_kp * (refs[10:13] - X.translation())
                     + PARAMS.swing_kd * (refs[13:16] - (J @ v)[3:]))
            a_ang = orientation_pd(X.rotation().matrix(), (J @ v)[:3], rpy_to_rotation([0.0, 0.0, 0.2]),
                                   PARAMS.swing_rot_kp, PARAMS.swing_rot_kd)
            np.testing.assert_allclose(c._task_J[rows], J, atol=1e-12)
            np.testing.assert_allclose(c._task_rhs[rows], np.r_[a_ang, a_lin] - bias, atol=1e-9)
            assert np.all(c._task_w[rows] == PARAMS.swing_weight)
    assert np.all(c._task_w[c._feet_row0:c._feet_row0 + 6] == 0.0)
    frames = [plant.GetBodyByName(info.base_body).body_frame()] + [plant.GetFrameByName(n) for n in info.upper_body_frames]
    for k, frame in enumerate(frames):
        kp, kd = (PARAMS.pelvis_kp, PARAMS.pelvis_kd) if k == 0 else (PARAMS.torso_kp, PARAMS.torso_kd)
        J = plant.CalcJacobianSpatialVelocity(context, kV, frame, np.zeros(3), W, W)[:3]
        bias = plant.CalcBiasSpatialAcceleration(context, kV, frame, np.zeros(3), W, W).rotational()
        R = frame.CalcRotationMatrixInWorld(context).matrix()
        np.testing.assert_allclose(c._task_J[3 * k:3 * k + 3], J, atol=1e-12)
        np.testing.assert_allclose(c._task_rhs[3 * k:3 * k + 3],
                                   orientation_pd(R, J @ v, rpy_to_rotation(rpy), kp, kd) - bias, atol=1e-9)


def test_a_still_optimal_active_set_is_solved_directly():
    """A tick whose previous active set is still optimal is solved on it (0 DAQP iterations),
    and gives what DAQP, set up from scratch on the same problem, gives."""
    plant, _, q0, com, soles = standing_reference()
    c = WholeBodyController(plant, PARAMS, robot=robot_info())
    x = np.r_[q0, np.zeros(plant.num_velocities())]
    refs = standing_inputs(com, soles)
    first = c.solve_qp(x, com, np.zeros(3), [True, True], refs, np.zeros(3))
    x[plant.num_positions():] = 1e-3  # the next tick: a slightly different state and command
    inputs = (x, com + [0.003, -0.002, 0.0], np.zeros(3), [True, True], refs, np.zeros(3))
    fast = c.solve_qp(*inputs)
    assert first.success and first.iterations > 0 and fast.success and fast.iterations == 0
    c.qp._configuration(np.array([True, True])).needs_setup = True  # DAQP from scratch
    cold = c.solve_qp(*inputs)
    assert cold.success and cold.iterations > 0
    np.testing.assert_allclose(fast.tau, cold.tau, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fast.forces, cold.forces, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fast.vdot, cold.vdot, rtol=0, atol=1e-8)



def test_the_qp_reads_the_arrays_it_is_given():
    """WholeBodyQp.solve reads its inputs through a table of their addresses, kept while the caller
    passes the same arrays: other arrays (or the same ones refilled), non-contiguous ones included,
    give bit for bit what the same QP gives on the same data, and each result is the caller's own."""
    plant, _, q0, com, soles = standing_reference()
    controllers = [WholeBodyController(plant, PARAMS, robot=robot_info()) for _ in range(3)]
    x = np.r_[q0, 1e-3 * np.ones(plant.num_velocities())]
    for c in controllers:  # (fills each controller's rows: the QP's inputs)
        c.solve_qp(x, com, np.zeros(3), [True, True], standing_inputs(com, soles), np.zeros(3))

    def inputs(c):
        return [c._kinematics.tree_state(x).M, c._h, c._Jc, np.array([True, True]), c._foot_J, c._foot_rhs,
                c._task_J, c._task_rhs, c._task_w, c._posture_rhs, c._F_des, c._q_joints, c._v_joints]

    first = [c.qp.solve(*inputs(c)) for c in controllers]
    kept = first[0].tau.copy()
    new_values = [a.copy() for a in inputs(controllers[0])]
    new_values[10] = new_values[10] + [5.0, -3.0, 20.0]  # another desired force sum
    # Other arrays; the same arrays refilled; other, non-contiguous arrays.
    other = controllers[0].qp.solve(*new_values)
    same = inputs(controllers[1])
    for array, value in zip(same, new_values):
        if array.flags.writeable:
            array[...] = value
        else:
            np.testing.assert_array_equal(array, value)
    refilled = controllers[1].qp.solve(*same)
    strided = controllers[2].qp.solve(*[np.asfortranarray(a) if a.ndim == 2 else np.repeat(a, 2)[::2]
                                        for a in new_values])
    assert not np.array_equal(other.force_sum, first[0].force_sum)
    for result in (refilled, strided):
        for name in ("vdot", "forces", "tau", "force_sum"):
            assert np.array_equal(getattr(result, name), getattr(other, name)), name
    assert np.array_equal(first[0].tau, kept)  # (a result is a copy: later solves leave it)


# ---------------------------------------------------------------------------------------------
# 2. Failures give the documented fallback.

def test_nan_state_falls_back_to_damped_last_torques():
    c, diagram, context, plant, com, soles = isolated_controller()
    ctx = c.GetMyContextFromRoot(context)
    good = c.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).value().copy()
    ctx.SetDiscreteState(0, good)
    # Same controller, NaN state: a second diagram would rebuild; instead feed the state port.
    bad_state = c.GetInputPort("plant_state").Eval(ctx).copy()
    bad_state[5] = np.nan
    c2, _, context2, _, _, _ = isolated_controller(state=bad_state)
    ctx2 = c2.GetMyContextFromRoot(context2)
    ctx2.SetDiscreteState(0, good)
    updated = c2.EvalUniquePeriodicDiscreteUpdate(ctx2)
    tau = updated.get_vector(0).value()
    assert np.all(np.isfinite(tau))
    np.testing.assert_allclose(tau, PARAMS.fallback_decay * good)
    assert updated.get_vector(2).value()[0] == 1
    # Non-finite held torques are replaced by zero, never propagated.
    ctx2.SetDiscreteState(0, np.full(19, np.nan))
    assert np.all(c2.EvalUniquePeriodicDiscreteUpdate(ctx2).get_vector(0).value() == 0.0)


@pytest.mark.parametrize("bad, exitflag", [
    # 500 N per point cannot be pushed with 1e-4 of the torque limits: infeasible.
    (dict(torque_limit_fraction=1e-4, min_normal_force=500.0), -1),
    (dict(max_iterations=1), -4),  # iteration limit
])
def test_failed_solve_falls_back(bad, exitflag):
    params = replace(PARAMS, **bad)
    c, diagram, context, plant, com, soles = isolated_controller(params)
    ctx = c.GetMyContextFromRoot(context)
    previous = np.linspace(-1.0, 1.0, 19)
    ctx.SetDiscreteState(0, previous)
    updated = c.EvalUniquePeriodicDiscreteUpdate(ctx)
    assert not c.last_result.success and c.last_result.exitflag == exitflag
    assert updated.get_vector(2).value()[0] == 1
    np.testing.assert_allclose(updated.get_vector(0).value(), params.fallback_decay * previous)
    # Counting goes on in simulation and the torques stay finite.
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(0.01)
    if exitflag == -1:  # (the iteration-limit case may succeed from a warm start)
        assert c.GetOutputPort("qp_failures").Eval(ctx)[0] >= 10
    assert np.all(np.isfinite(c.GetOutputPort("joint_torques").Eval(ctx)))


# ---------------------------------------------------------------------------------------------
# 3-5. Closed loop with the inline DCM law (k_xi = 3 1/s).

def report(name, **values):
    """Prints measured numbers (visible with pytest -s) for the report."""
    print(f"\n[{name}] " + ", ".join(f"{k}={v:.4g}" for k, v in values.items()))


def test_stands_still_for_3_s():
    rig = Rig()
    _, samples = rig.run(3.0)
    com = np.array([s["com"] for s in samples])
    soles = np.array([s["soles"] for s in samples])
    drift = np.max(np.linalg.norm(com[:, :2] - rig.com0[:2], axis=1))
    feet = np.max(np.linalg.norm(soles - rig.soles0, axis=2))
    report("stand", com_drift_mm=1e3 * drift, com_z_change_mm=1e3 * (com[-1, 2] - rig.com0[2]),
           feet_motion_mm=1e3 * feet)
    assert drift < 5e-3
    assert abs(com[-1, 2] - rig.com0[2]) < 5e-3
    assert feet < 1e-3
    assert all(np.all(np.isfinite(s["tau"])) for s in samples)
    assert samples[-1]["failures"] == 0


def test_stands_on_one_leg_with_right_foot_raised():
    """CoM moved over the left sole in 1.5 s, then the right foot released at 2 s and raised
    5 cm (quintic, 1 s); then 3 s on one leg at the full height (until 6 s)."""
    _, _, _, com0, soles0 = standing_reference()
    rig = Rig(vrp_goal=soles0[0, :2], t_move=0.0, move_duration=1.5, t_release=2.0, lift=0.05)
    times, samples = rig.run(6.0)
    soles = np.array([s["soles"] for s in samples])
    com = np.array([s["com"] for s in samples])
    left_slide = np.max(np.linalg.norm(soles[:, 0] - rig.soles0[0], axis=1))
    raised = times >= 3.0  # rise complete
    lift = soles[raised, 1] - rig.soles0[1]
    report("one leg", left_foot_motion_mm=1e3 * left_slide,
           right_lift_min_mm=1e3 * lift[:, 2].min(), right_lift_max_mm=1e3 * lift[:, 2].max(),
           right_xy_error_mm=1e3 * np.max(np.linalg.norm(lift[:, :2], axis=1)),
           com_to_left_sole_xy_mm=1e3 * np.linalg.norm(com[-1, :2] - rig.soles0[0, :2]))
    assert left_slide < 2e-3
    assert np.all(np.abs(lift[:, 2] - 0.05) < 0.01)
    assert np.max(np.linalg.norm(lift[:, :2], axis=1)) < 0.01
    assert all(np.all(np.isfinite(s["tau"])) for s in samples)
    assert samples[-1]["failures"] == 0


@pytest.mark.parametrize("force", [[150.0, 0.0, 0.0], [0.0, 200.0, 0.0]],
                         ids=["150N-forward", "200N-lateral"])
def test_survives_push(force):
    rig = Rig(push=(force, 0.5, 0.1))
    _, samples = rig.run(3.0)
    com = np.array([s["com"] for s in samples])
    soles = np.array([s["soles"] for s in samples])
    feet = np.max(np.linalg.norm(soles - rig.soles0, axis=2))
    excursion = np.max(np.linalg.norm(com[:, :2] - rig.com0[:2], axis=1))
    report(f"push {force}", feet_motion_mm=1e3 * feet, com_excursion_mm=1e3 * excursion,
           com_final_error_mm=1e3 * np.linalg.norm(com[-1, :2] - rig.com0[:2]),
           max_torque=max(np.abs(s["tau"]).max() for s in samples))
    assert feet < 5e-3
    # Back over the stance after the push, upright.
    assert np.linalg.norm(com[-1, :2] - rig.com0[:2]) < 5e-3
    assert abs(com[-1, 2] - rig.com0[2]) < 0.02
    assert all(np.all(np.isfinite(s["tau"])) for s in samples)
    assert samples[-1]["failures"] == 0


def test_perturbation_force_and_vrp_shift_the_force_sum():
    plant, instance, q0, com, soles = standing_reference()
    c = WholeBodyController(plant)
    x = np.r_[q0, np.zeros(plant.num_velocities())]
    refs = standing_inputs(com, soles)
    F_hat = np.array([-10.0, 5.0, -20.0])
    r = c.solve_qp(x, com, F_hat, [True, True], refs, np.zeros(3))
    np.testing.assert_allclose(r.force_sum, [10.0, -5.0, c.mass * 9.81 + 20.0], atol=0.05)
    # ... and the QP knows F_hat acts on the robot: it plans (almost) no acceleration for it (a QP
    # that left it out of its dynamics would plan the CoM accelerating at -F_hat / m, 0.3 m/s^2)
    assert np.abs(r.vdot[3:6]).max() < 0.01, r.vdot[3:6]
    assert np.abs(r.vdot).max() < 0.01, np.abs(r.vdot).max()
    # VRP 1 cm behind the CoM: F = (m / b^2) * 0.01 m forward.
    r = c.solve_qp(x, com - [0.01, 0.0, 0.0], np.zeros(3), [True, True], refs, np.zeros(3))
    np.testing.assert_allclose(r.force_sum[0], c.mass / c.params.b**2 * 0.01, rtol=1e-3)


def test_joint_limits_can_be_switched_off():
    """joint_limit_horizon_s = 0: no limit bounds in the QP, which solves as before in double and
    single support (the free joints' accelerations get no simple bounds)."""
    plant, _, q0, com, soles = standing_reference()
    c = WholeBodyController(plant, replace(PARAMS, joint_limit_horizon_s=0.0))
    assert not c.qp.has_limits
    x = np.r_[q0, np.zeros(plant.num_velocities())]
    for contact in ([True, True], [True, False]):
        r = c.solve_qp(x, com, np.zeros(3), contact, standing_inputs(com, soles), np.zeros(3))
        assert r.success
