"""``WholeBodyController``: the 1 kHz whole-body inverse-dynamics QP that turns the DCM controller's
VRP command into joint torques (Englsberger et al. IROS 2017, Sec. II: the desired CoM force
``F = (m / b^2)(x - v)`` is distributed over the contacts by a QP).

Each tick it reads the plant state, evaluates its own model there (mass matrix, bias, gravity,
contact-point and sole Jacobians, bias accelerations: one call of the compiled rigid-body tree,
shared with the estimator through :class:`~dcm_drake.systems.centroidal.MeasuredKinematics`),
assembles the QP of :mod:`dcm_drake.control.qp` and solves it on the previous tick's active set
while that stays optimal, else with DAQP (warm-started from its last active set).
The torques are held in discrete state, i.e. they reach the plant one tick after the state they
were computed from.
"""

import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake._array_table import ArrayTable
from dcm_drake.control.kernels import (
    CONTROLLER_ROWS_TABLE_ARRAYS,
    all_finite,
    controller_rows_from_table,
    desired_force_sum,
)
from dcm_drake.control.qp import ContactSurface, WholeBodyQp, rpy_to_rotation
from dcm_drake.method.walking_plan import GRAVITY
from dcm_drake.method.walking_plan import SIDES
from dcm_drake.robot import RobotInfo, robot_info
from dcm_drake.systems.centroidal import MeasuredKinematics


@dataclass
class WholeBodyControllerParams:
    """Gains and weights of :class:`WholeBodyController` (YAML-loadable: floats and ints only).

    Weights multiply squared errors: force errors in N, accelerations in m/s^2 or rad/s^2. Only
    their ratios matter; the force-sum task dominates so the CoM follows the DCM law first.
    """

    #: DCM time constant b = sqrt(dz_vrp / g) [s]. MUST equal the b of the DCM law feeding
    #: ``vrp_cmd``: the desired CoM force is (m / b^2)(x - vrp_cmd). 0: from the robot's standing
    #: CoM height (the diagram sets the scenario's).
    b: float = 0.0
    #: Friction coefficient of the QP's linearised pyramid [-]. Below the simulated 1.0 so the
    #: commanded forces keep a margin against slipping; smaller = less tangential force allowed.
    friction_coefficient: float = 0.7
    #: Minimum normal force at each contact point of a stance foot [N]. Keeps every corner loaded
    #: (CoP strictly inside the sole, no tipping about an edge); larger = less CoP range.
    min_normal_force: float = 5.0
    #: Weight of the contact-force-sum task [1/N^2]: how strictly the total contact force follows
    #: the DCM law's demand.
    force_sum_weight: float = 1.0
    #: Pelvis orientation PD towards ``torso_rpy_ref``: stiffness [1/s^2], damping [1/s], weight.
    #: Stiffer or heavier = the upper body stays upright against pushes, at the cost of CoP
    #: authority: at 10 (vs the force-sum weight 1) a 25 N s lateral push in mid-step is lost
    #: that weight 1 survives (the orientation task fights the force the DCM law asks for).
    pelvis_kp: float = 100.0
    pelvis_kd: float = 20.0
    pelvis_weight: float = 1.0
    #: Orientation PD of each of the robot's ``upper_body_frames`` (e.g. the torso) towards
    #: ``torso_rpy_ref``.
    torso_kp: float = 100.0
    torso_kd: float = 20.0
    torso_weight: float = 1.0
    #: Swinging-foot PD + feed-forward on the sole frame: position stiffness [1/s^2] and damping
    #: [1/s], orientation (level sole, reference yaw) stiffness and damping, task weight.
    swing_kp: float = 400.0
    swing_kd: float = 40.0
    swing_rot_kp: float = 400.0
    swing_rot_kd: float = 40.0
    swing_weight: float = 10.0
    #: Stance-foot no-slip: the sole's spatial acceleration is constrained to -stance_kd * its
    #: spatial velocity [1/s] (0 = pure rigid contact; > 0 damps residual foot motion).
    stance_kd: float = 10.0
    #: Joint posture PD towards the robot's standing joint angles: stiffness [1/s^2], damping [1/s].
    posture_kp: float = 50.0
    posture_kd: float = 14.0
    #: Posture weight of the joints outside the legs (torso, arms, head) that no joint group of the
    #: robot description weights: their only task, so it sets how much the QP may swing the arms
    #: to help the force/orientation tasks (larger = arms stay put).
    posture_weight: float = 0.1
    #: Posture weight of the leg joints: a regulariser only (feet and pelvis tasks fix the legs);
    #: larger values pull a swinging foot off its reference (0.1 left 5 mm of a 5 cm lift).
    leg_posture_weight: float = 1e-3
    #: Regularisation weights on the contact forces [1/N^2] and on vdot: keep the QP strictly
    #: convex; the force term spreads the load evenly over the points.
    force_regularization: float = 1e-5
    acceleration_regularization: float = 1e-4
    #: Joint position limits (the model's, less ``joint_limit_margin``) bound the accelerations of
    #: the joints no stance foot fixes (swing leg, upper body) so that, held this long [s], they
    #: stop the joint before its limit (0: no joint limits in the QP). Without them the simulated
    #: joint stops at its limit unknown to the QP: G1's ankle roll (+-0.26 rad) did, when a push
    #: moved its swing foot 16 cm out, and the robot fell.
    joint_limit_horizon_s: float = 0.05
    joint_limit_margin: float = 0.02
    #: Fraction of each actuator's URDF effort limit the QP may use [-], in (0, 1].
    torque_limit_fraction: float = 0.9
    #: Fallback after a failed solve: the held torques are multiplied by this each failed tick
    #: [-], in [0, 1] (0 = go limp at once; 1 = hold the last good torques).
    fallback_decay: float = 0.9
    #: DAQP iteration limit per solve (reaching it counts as a failure).
    max_iterations: int = 200

    def validate(self) -> None:
        """Raises ValueError naming the first bad field."""
        for name, value in asdict(self).items():
            if not np.isfinite(value):
                raise ValueError(f"WholeBodyControllerParams.{name} must be finite, got {value}")
            if value < 0:
                raise ValueError(f"WholeBodyControllerParams.{name} must be >= 0, got {value}")
        for name in ("friction_coefficient", "force_sum_weight", "force_regularization",
                     "acceleration_regularization", "torque_limit_fraction"):
            if not getattr(self, name) > 0:
                raise ValueError(f"WholeBodyControllerParams.{name} must be > 0, "
                                 f"got {getattr(self, name)}")
        if self.torque_limit_fraction > 1.0:
            raise ValueError(f"WholeBodyControllerParams.torque_limit_fraction must be <= 1, "
                             f"got {self.torque_limit_fraction}")
        if self.fallback_decay > 1.0:
            raise ValueError(f"WholeBodyControllerParams.fallback_decay must be <= 1, "
                             f"got {self.fallback_decay}")
        if int(self.max_iterations) != self.max_iterations or self.max_iterations < 1:
            raise ValueError(f"WholeBodyControllerParams.max_iterations must be a positive "
                             f"integer, got {self.max_iterations}")


class WholeBodyController(LeafSystem):
    """Whole-body QP torque controller (periodic discrete update every ``period`` s).

    Args:
        plant: the finalised MultibodyPlant holding the humanoid (the diagram's own plant is
            fine: the controller evaluates its own model of it, see ``kinematics``).
        params: gains and weights, see :class:`WholeBodyControllerParams`.
        robot: the robot's :class:`~dcm_drake.robot.RobotInfo` (names, contact points, standing
            pose, posture weights); default: the built-in humanoid.
        period: update period [s].
        kinematics: a :class:`~dcm_drake.systems.centroidal.MeasuredKinematics` of ``plant``
            shared with the estimator, so the model is evaluated once per measured state (default:
            its own).

    Input ports:
        ``plant_state`` (nq + nv), ``vrp_cmd`` (3, world, [m]),
        ``perturbation_force`` (3, world, [N], optional, default 0: an estimated external force on
        the robot, e.g. the disturbance observer's ``F_hat`` (47)-(49); see below),
        ``contact_state`` (2: [left, right], 1 = in contact, 0 = swinging; > 0.5 counts as contact),
        ``foot_refs`` (20: per foot, left then right, sole origin [p(3), v(3), a(3), yaw(1)]),
        ``torso_rpy_ref`` (3, optional, default 0: base and upper-body roll/pitch/yaw [rad]).

    Output ports (all served from discrete state):
        ``joint_torques`` (n_u, actuator order = ``robot.actuated_joint_names``) [N m],
        ``contact_force_cmd`` (3): total contact force of the last good solve (world) [N],
        ``qp_failures`` (1): number of failed ticks so far.

    Failure (a non-finite input, DAQP not optimal, e.g. infeasible or iteration limit): the held
    torques are multiplied by ``params.fallback_decay`` (non-finite ones replaced by 0),
    ``contact_force_cmd`` keeps its value and ``qp_failures`` is incremented. The next tick
    solves from scratch. Torques are always finite and within the actuators' effort limits.

    A ``perturbation_force`` ``F_hat`` is taken out of the desired contact-force sum,
    ``F_contact = (m/b^2)(x - vrp_cmd) - m g_vec - F_hat``, and put into the QP's dynamics as a
    force on the floating base (at the pelvis origin, near the CoM). Both matter: with the feet on
    the ground the CoM of a torque-controlled robot does not answer a net force like a free point
    mass, so a QP that leaves ``F_hat`` out plans accelerations (the CoM accelerating at
    ``-F_hat/m``) that the plant does not realise, and its contact forces are then not the ones the
    plant produces (standing pulled at the pelvis by 148 N, the observer's estimate was then 12 %
    off, 18 N of it vertical; with the force in the model it is exact, and for a pull at the
    torso origin, 9 cm higher, within 5 %).

    The initial torques are computed by an initialisation event from the initial inputs, so the
    first simulated step is already balanced.
    """

    def __init__(self, plant, params: WholeBodyControllerParams = WholeBodyControllerParams(),
                 robot: RobotInfo | None = None, period: float = 1e-3,
                 kinematics: MeasuredKinematics | None = None):
        super().__init__()
        if not (np.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be finite and positive, got {period}")
        if not plant.is_finalized():
            raise ValueError("plant must be finalized")
        params.validate()
        info = robot if robot is not None else robot_info()
        if params.b == 0.0:
            params = replace(params, b=math.sqrt(info.com_height / GRAVITY))
        self._params = params
        self._plant = plant
        self._info = info
        self._period = float(period)
        nq, nv, nu = plant.num_positions(), plant.num_velocities(), plant.num_actuators()
        self._nq, self._nv, self._nu = nq, nv, nu

        actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
        names = tuple(a.joint().name() for a in actuators)
        if names != tuple(info.actuated_joint_names):
            raise ValueError(f"plant actuators (of joints {names}) do not match "
                             f"robot.actuated_joint_names {tuple(info.actuated_joint_names)}")
        if kinematics is not None and kinematics.plant is not plant:
            raise ValueError("kinematics must be a MeasuredKinematics of the same plant")
        self._kinematics = kinematics or MeasuredKinematics(plant)
        self._ctx = self._kinematics.default_context
        if len(plant.GetFloatingBaseBodies()) != 1:
            raise ValueError("the plant must have exactly one floating base body")
        pelvis = plant.GetBodyByName(info.base_body)
        if not pelvis.is_floating_base_body():
            raise ValueError(f"robot.base_body {info.base_body} is not the plant's floating base")
        self._pelvis = pelvis
        fb = np.arange(pelvis.floating_velocities_start_in_v(),
                       pelvis.floating_velocities_start_in_v() + 6)
        act_v = np.array([a.joint().velocity_start() for a in actuators])
        self._tau_limits = np.array([a.effort_limit() for a in actuators])
        if not np.all(np.isfinite(self._tau_limits) & (self._tau_limits > 0)):
            raise ValueError(f"actuator effort limits must be finite and positive, "
                             f"got {self._tau_limits}")
        # Viscous joint damping the simulator applies (compensated by the torques).
        self._damping = np.zeros(nv)
        joints = np.setdiff1d(np.arange(nv), fb)
        q_index, q_nominal = np.zeros(len(joints), dtype=int), np.zeros(len(joints))
        v_to_row = {v: r for r, v in enumerate(joints)}
        for i in plant.GetJointIndices():
            joint = plant.get_joint(i)
            if joint.num_velocities() != 1 or joint.velocity_start() in fb:
                continue
            if joint.name() not in info.standing_joint_angles:
                raise ValueError(f"robot.standing_joint_angles has no angle for joint {joint.name()}")
            self._damping[joint.velocity_start()] = joint.GetDampingVector(self._ctx)[0]
            row = v_to_row[joint.velocity_start()]
            q_index[row] = joint.position_start()
            q_nominal[row] = info.standing_joint_angles[joint.name()]
        self._q_index, self._q_nominal = q_index, q_nominal
        self._posture_weights = self._joint_posture_weights(plant, info, params, v_to_row)

        # The feet, for task_rows: each foot body's tree row and contact points (in its frame,
        # stacked foot by foot), each sole frame's tree row and pose in its body.
        corners, soles = [], []
        for side in SIDES:
            foot = info.feet[side]
            points = np.asarray(foot.contact_points, dtype=float)
            if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 3:
                raise ValueError(f"robot.feet[{side!r}].contact_points must be (k >= 3, 3), "
                                 f"got shape {points.shape}")
            corners.append(points.T)
            soles.append(self._frame_on_row(plant.GetFrameByName(foot.sole_frame)))
        self._foot_rows = np.array([self._kinematics.body_row(plant.GetBodyByName(info.feet[side].body))
                                    for side in SIDES], dtype=np.int64)
        self._corners = np.ascontiguousarray(np.hstack(corners))
        self._corner_start = np.cumsum([0] + [c.shape[1] for c in corners]).astype(np.int64)
        self._sole_rows = np.array([row for row, _, _ in soles], dtype=np.int64)
        self._sole_R_BF = np.array([R_BF for _, R_BF, _ in soles])
        self._sole_p_BF = np.array([p_BF for _, _, p_BF in soles])
        #: One contact per foot (left, right): its points, friction margin, minimum normal force.
        self.contacts = tuple(
            ContactSurface(len(info.feet[side].contact_points),
                           tuple(plant.GetJointByName(n).velocity_start() for n in info.feet[side].leg_joints),
                           params.friction_coefficient, params.min_normal_force)
            for side in SIDES)
        # Orientation tasks: the base's body frame, then the upper-body frames (tree row, R_BF, gains).
        upper = [self._frame_on_row(plant.GetFrameByName(name)) for name in info.upper_body_frames]
        frames = [self._frame_on_row(pelvis.body_frame())] + upper
        self._orientation_tree_rows = np.array([row for row, _, _ in frames], dtype=np.int64)
        self._orientation_R_BF = np.array([R_BF for _, R_BF, _ in frames])
        self._orientation_gains = np.array([[params.pelvis_kp, params.pelvis_kd]]
                                           + [[params.torso_kp, params.torso_kd]] * len(upper))
        self._foot_gains = np.array([params.stance_kd, params.swing_kp, params.swing_kd, params.swing_rot_kp,
                                     params.swing_rot_kd, params.swing_weight])
        self._mass = plant.CalcTotalMass(self._ctx)
        self._g_vec = np.asarray(plant.gravity_field().gravity_vector(), dtype=float)

        p = params
        n_upper = 3 * len(upper)
        self._feet_row0 = 3 + n_upper  # task rows: base orientation, upper-body frames, feet
        n_task = self._feet_row0 + 6 * len(SIDES)
        self.qp = WholeBodyQp(
            nv=nv, floating_velocity_indices=fb, actuated_velocity_indices=act_v,
            contacts=self.contacts,
            torque_limits=p.torque_limit_fraction * self._tau_limits,
            n_task_rows=n_task, force_sum_weight=p.force_sum_weight,
            force_regularization=p.force_regularization,
            acceleration_regularization=p.acceleration_regularization,
            posture_weights=self._posture_weights,
            max_iterations=int(p.max_iterations),
            position_limits=self._position_limits(plant, p) if p.joint_limit_horizon_s > 0 else None,
            limit_horizon_s=p.joint_limit_horizon_s or 1.0,
        )
        nc = self.qp.nc
        # The joints' state and posture targets (posture_rows), in the QP's joint order.
        self._v_joint_index = nq + self.qp.joints  # (their velocities' indices in the state)
        self._q_joints, self._v_joints, self._posture_rhs = (np.zeros(len(self.qp.joints)) for _ in range(3))
        self._Jc = np.zeros((3 * nc, nv))
        self._foot_J = np.zeros((6 * len(SIDES), nv))
        self._foot_rhs = np.zeros(6 * len(SIDES))
        self._task_J = np.zeros((n_task, nv))
        self._task_rhs = np.zeros(n_task)
        self._task_w = np.zeros(n_task)
        self._frame_J, self._task_vectors, self._task_mats = np.zeros((6, nv)), np.zeros((4, 6)), np.zeros((3, 3, 3))
        self._task_w[0:3] = p.pelvis_weight
        self._task_w[3:self._feet_row0] = p.torso_weight
        self._h, self._F_des = np.zeros(nv), np.zeros(3)
        self._tau_clipped, self._negative_tau_limits = np.zeros(nu), -self._tau_limits
        self._zero3 = np.zeros(3)
        self._rpy_cached, self._R_des = None, np.eye(3)  # (written in place: the rows' table holds it)
        self._rows_table = self._rows_model = None  # (_controller_rows_table)
        # Per foot: its level sole at the yaw of its swing reference (set when it swings).
        self._level_soles, self._level_yaws = np.tile(np.eye(3), (len(SIDES), 1, 1)), [0.0] * len(SIDES)
        # The floating base's velocities are the pelvis's angular velocity and its origin's
        # velocity, both in world (Drake's quaternion floating joint: the model checks it), so a
        # force at the pelvis origin has the generalised force F on the base's linear rows.
        self._base_linear = slice(int(fb[3]), int(fb[3]) + 3)
        # F_des = (m / b^2)(com - vrp_cmd) - m g_vec - F_hat: the constant factor and term.
        self._force_gain, self._weight_force = self._mass / params.b**2, -self._mass * self._g_vec
        #: Last QP result (diagnostics; not part of the Drake state).
        self.last_result = None
        #: Set to a list to collect per-tick (model and task rows, assembly, solve) times [s].
        self.timings = None

        self._state_port = self.DeclareVectorInputPort("plant_state", nq + nv)
        self._vrp_port = self.DeclareVectorInputPort("vrp_cmd", 3)
        self._perturbation_port = self.DeclareVectorInputPort("perturbation_force", 3)
        self._contact_port = self.DeclareVectorInputPort("contact_state", 2)
        self._foot_refs_port = self.DeclareVectorInputPort("foot_refs", 20)
        self._rpy_port = self.DeclareVectorInputPort("torso_rpy_ref", 3)

        self._tau_index = self.DeclareDiscreteState(BasicVector(np.zeros(nu)))
        self._force_index = self.DeclareDiscreteState(
            BasicVector(-self._mass * self._g_vec))
        self._failures_index = self.DeclareDiscreteState(BasicVector(np.zeros(1)))
        self.DeclareStateOutputPort("joint_torques", self._tau_index)
        self.DeclareStateOutputPort("contact_force_cmd", self._force_index)
        self.DeclareStateOutputPort("qp_failures", self._failures_index)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)

    # ----------------------------------------------------------------------------------------
    @property
    def params(self) -> WholeBodyControllerParams:
        return self._params

    @property
    def robot(self) -> RobotInfo:
        """The robot this controller was built for."""
        return self._info

    @property
    def mass(self) -> float:
        return self._mass

    @property
    def torque_limits(self) -> np.ndarray:
        """URDF effort limits per actuator [N m] (the QP uses ``torque_limit_fraction`` of them)."""
        return self._tau_limits.copy()

    def desired_contact_force(self, com, vrp_cmd, perturbation=None) -> np.ndarray:
        """F_contact = (m / b^2)(x - vrp_cmd) - m g_vec - F_hat [N] (F_hat: ``perturbation``): what
        :func:`~dcm_drake.method.observer.compensated_contact_force` gives, with its constant
        factor and term computed once: the tick's ``F_des`` (``kernels.desired_force_sum``)."""
        force = np.empty(3)
        perturbation = self._zero3 if perturbation is None else np.asarray(perturbation, dtype=float)
        desired_force_sum(np.asarray(com, dtype=float), np.asarray(vrp_cmd, dtype=float), perturbation,
                          self._force_gain, self._weight_force, force)
        return force

    def _update(self, context, discrete_state):
        x = self._state_port.Eval(context)
        vrp = self._vrp_port.Eval(context)
        perturbation = (self._perturbation_port.Eval(context) if self._perturbation_port.HasValue(context)
                        else self._zero3)
        contact_state = self._contact_port.Eval(context)
        foot_refs = self._foot_refs_port.Eval(context)
        rpy = self._rpy_port.Eval(context) if self._rpy_port.HasValue(context) else self._zero3

        result = None
        if all_finite(x, vrp, perturbation, foot_refs, rpy, contact_state):
            result = self.solve_qp(x, vrp, perturbation, contact_state > 0.5, foot_refs, rpy)
        self.last_result = result
        if result is not None and result.success:  # (success: finite torques and forces)
            # Safety only: the QP already keeps |tau| <= torque_limit_fraction * limit.
            tau = np.maximum(result.tau, self._negative_tau_limits, out=self._tau_clipped)
            discrete_state.set_value(self._tau_index, np.minimum(tau, self._tau_limits, out=tau))
            discrete_state.set_value(self._force_index, result.force_sum)
        else:
            previous = context.get_discrete_state(self._tau_index).value()
            tau = np.where(np.isfinite(previous), previous, 0.0) * self._params.fallback_decay
            discrete_state.get_mutable_vector(self._tau_index).SetFromVector(tau)
            failures = context.get_discrete_state(self._failures_index).value()[0]
            discrete_state.get_mutable_vector(self._failures_index).SetFromVector([failures + 1])

    def _position_limits(self, plant, params):
        """(lower, upper) position limits of the joints, in the QP's joint order, less the margin."""
        lower, upper = np.full(len(self._q_index), -np.inf), np.full(len(self._q_index), np.inf)
        plant_lower, plant_upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
        for row, q in enumerate(self._q_index):
            lo, hi = plant_lower[q] + params.joint_limit_margin, plant_upper[q] - params.joint_limit_margin
            if lo <= hi:  # (a range narrower than twice the margin: its middle)
                lower[row], upper[row] = lo, hi
            else:
                lower[row] = upper[row] = 0.5 * (plant_lower[q] + plant_upper[q])
        return lower, upper

    @staticmethod
    def _joint_posture_weights(plant, info, params, v_to_row) -> np.ndarray:
        """Posture weight per joint velocity (rows of ``v_to_row``): the robot's joint groups,
        else ``leg_posture_weight`` for leg joints and ``posture_weight`` for the others."""
        legs = {name for foot in info.feet.values() for name in foot.leg_joints}
        weights = np.zeros(len(v_to_row))
        for i in plant.GetJointIndices():
            joint = plant.get_joint(i)
            if joint.num_velocities() == 1 and joint.velocity_start() in v_to_row:
                default = params.leg_posture_weight if joint.name() in legs else params.posture_weight
                weights[v_to_row[joint.velocity_start()]] = info.posture_weights.get(joint.name(), default)
        return weights

    def _frame_on_row(self, frame):
        """``(tree row of the frame's body, R_BF, p_BF)``: where the frame is on its body."""
        X_BF = frame.CalcPoseInBodyFrame(self._ctx)
        return (self._kinematics.body_row(frame.body()), X_BF.rotation().matrix(),
                np.asarray(X_BF.translation(), dtype=float))

    def _controller_rows_table(self, model) -> ArrayTable:
        """The ArrayTable of ``controller_rows_from_table`` on the evaluated tree ``model`` (a
        :class:`~dcm_drake.control.rigid_body.TreeState`, the same every tick: built once)."""
        arrays = dict(
            damping=self._damping, model_h=model.h, com=model.com, weight_force=self._weight_force, h=self._h,
            force=self._F_des, S=model.S, R=model.R, p=model.p, V=model.V, A_bias=model.A_bias,
            supports=self._kinematics.tree.supports, orientation_rows_of=self._orientation_tree_rows,
            R_BF=self._orientation_R_BF, orientation_gains=self._orientation_gains, R_des=self._R_des,
            foot_rows=self._foot_rows, corners=self._corners, corner_start=self._corner_start,
            sole_rows=self._sole_rows, sole_R_BF=self._sole_R_BF, sole_p_BF=self._sole_p_BF,
            R_level=self._level_soles, gains=self._foot_gains, Jc=self._Jc, foot_J=self._foot_J,
            foot_rhs=self._foot_rhs, task_J=self._task_J, task_rhs=self._task_rhs, task_w=self._task_w,
            frame_J=self._frame_J, vectors=self._task_vectors, mats=self._task_mats, q_index=self._q_index,
            v_index=self._v_joint_index, q_nominal=self._q_nominal, q_joints=self._q_joints,
            v_joints=self._v_joints, posture_rhs=self._posture_rhs)
        self._rows_table, self._rows_model = ArrayTable(arrays[name] for name in CONTROLLER_ROWS_TABLE_ARRAYS), model
        return self._rows_table

    def solve_qp(self, x, vrp_cmd, perturbation, contact, foot_refs, rpy_ref):
        """Evaluates the model and solves one QP (what an update does); returns a QpResult.

        ``contact`` is a bool sequence [left, right]; the other arguments are the input ports'
        values."""
        t0 = time.perf_counter()
        p = self._params
        # (No copies for the ports' float arrays: asarray returns them as they are.)
        x, vrp_cmd = np.asarray(x, dtype=float), np.asarray(vrp_cmd, dtype=float)
        perturbation, rpy_ref = np.asarray(perturbation, dtype=float), np.asarray(rpy_ref, dtype=float)
        contact, foot_refs = np.asarray(contact, dtype=bool), np.asarray(foot_refs, dtype=float)
        model = self._kinematics.tree_state(x)
        # The desired base and upper-body rotation and, for each swinging foot, its level sole at its
        # reference yaw (in place: the rows' table holds these arrays).
        rpy_key = rpy_ref.tobytes()
        if rpy_key != self._rpy_cached:
            self._R_des[:], self._rpy_cached = rpy_to_rotation(rpy_ref), rpy_key
        for i in range(len(SIDES)):
            if not contact[i] and foot_refs[10 * i + 9] != self._level_yaws[i]:
                self._level_yaws[i] = yaw = foot_refs[10 * i + 9]
                self._level_soles[i] = rpy_to_rotation((0.0, 0.0, yaw))
        # h with the joints' damping and F_hat on the floating base (at the pelvis origin), F_des,
        # the orientation, stance and swing rows, and the posture rows: one compiled call.
        table = self._rows_table if model is self._rows_model else self._controller_rows_table(model)
        controller_rows_from_table(table.rows, x, contact, foot_refs, perturbation, vrp_cmd, self._nq,
                                   self._base_linear.start, self._feet_row0, self._force_gain, p.posture_kp,
                                   p.posture_kd)
        t1 = time.perf_counter()
        result = self.qp.solve(model.M, self._h, self._Jc, contact, self._foot_J, self._foot_rhs, self._task_J,
                               self._task_rhs, self._task_w, self._posture_rhs, self._F_des, self._q_joints,
                               self._v_joints)
        if self.timings is not None:
            self.timings.append((t1 - t0, self.qp.t_assembly, self.qp.t_solve))
        return result
