"""Whole-body inverse-dynamics QP: its assembly (numpy, and the compiled kernels of
:mod:`dcm_drake.control.kernels` for the per-tick arithmetic) plus the DAQP solve (no Drake import).

The problem (per tick), in the unknowns ``f`` (3-D contact forces at the ``n_c`` contact points,
world frame, stacked ``[f_0x, f_0y, f_0z, f_1x, ...]``, grouped foot by foot) and ``vdot``
(generalised accelerations, ``nv``)::

    min  w_F |sum_i f_i - F_des|^2 + sum_k w_k (J_k vdot - r_k)^2 + sum_j w_j (vdot_j - r_j)^2
         + w_fr |f|^2 + w_vr |vdot|^2                                          (all halved)
    s.t. M_u vdot + h_u = J_u^T f                  floating-base rows of the dynamics
         J_foot vdot = rhs_foot                     each stance foot (no-slip, 6 rows)
         f_i = 0                                    points of a swinging foot
         f_iz >= f_min, |f_ix|, |f_iy| <= mu f_iz   points of a stance foot (linearised pyramid)
         -lim <= M_a vdot + h_a - J_a^T f <= lim    actuated rows = joint torques

with ``h = C(q, v) v - tau_g(q) + D v`` (bias, gravity and the joints' viscous damping ``D``, so
the torques also cancel the damping the simulator applies). The task rows ``J_k``, targets ``r_k``
(the caller's PD + feed-forward acceleration minus the bias ``Jdot v``) and weights are stacked by
the caller; posture rows act on the joint velocities.

Solved in reduced form (the equalities are eliminated exactly, not penalised): the floating-base
and stance-leg accelerations ``u`` follow from the free variables ``z = [f_stance, vdot_other]``
through one square solve ``K u = ...`` (``K`` = the floating-base rows of ``M`` and the stance
feet's Jacobians, restricted to the floating-base and stance-leg columns; singular only at a
stretched stance knee). Swinging-foot forces are dropped. This leaves 31 variables in double
support (24 forces + 7 upper-body accelerations) and 25 in single support, whose only constraints
are the friction rows, simple ``f_z`` bounds and the torque rows, so DAQP's per-tick
factorisation is 4-6x cheaper than for the full 49-variable problem. One DAQP workspace per
contact configuration is kept, warm-started from its previous active set. Before DAQP is called,
the KKT system on the previous tick's active set is solved directly (``solve_on_active_set``):
if its solution satisfies every constraint and its multipliers have their signs, it is the
optimum DAQP would return from that warm start, and DAQP's update (a refactorisation of every
constraint row, about two thirds of its time) is skipped. That happens on about 98 % of the ticks
(2000 of 2000 standing, 5885 of 6001 in ``walk_push_lateral``; the solutions agree with a cold DAQP
solve to 1e-8).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from operator import is_

import daqp
import numpy as np

from dcm_drake._array_table import ArrayTable
from dcm_drake.control.kernels import (  # noqa: F401 (orientation_pd, rotation_log: this module's API)
    NEEDS_SOLVER,
    QP_TABLE_ARRAYS,
    SINGULAR,
    SOLVED,
    orientation_pd,
    recover_solution,
    reduced_qp_from_table,
    rotation_log,
)

#: DAQP's infinity: bounds at +-INF are never activated.
INF = 1e30
_NO_VALUE = np.zeros(0)  # (the joint state, when no joint is limited)


@dataclass(frozen=True)
class ContactSurface:
    """One contact of the robot with the world (a foot): its points and their friction pyramid.

    Args:
        n_points: number of contact points (their 3-D forces are QP variables, in this order).
        velocity_indices: velocity indices of the joints between the floating base and this
            contact (a stance contact's no-slip rows fix them; 6 for the reduced form).
        friction_coefficient: mu of each point's linearised pyramid (below the real friction: a
            margin against slipping).
        min_normal_force: lower bound of each point's normal force when in contact [N].
    """

    n_points: int
    velocity_indices: tuple
    friction_coefficient: float
    min_normal_force: float

    def validate(self, index: int) -> None:
        if self.n_points < 3:
            raise ValueError(f"contact {index} needs at least 3 points, got {self.n_points}")
        if len(self.velocity_indices) != 6:
            raise ValueError(f"contact {index} needs 6 velocity indices (a 6-DoF leg), got {len(self.velocity_indices)}")
        if not (self.friction_coefficient > 0.0):
            raise ValueError(f"contact {index}: friction_coefficient must be positive, got {self.friction_coefficient}")
        if not (self.min_normal_force >= 0.0):
            raise ValueError(f"contact {index}: min_normal_force must be >= 0, got {self.min_normal_force}")


@dataclass
class QpResult:
    """One solve's outcome. On success ``vdot``, ``forces`` and ``tau`` are finite; on failure they
    hold NaN."""

    success: bool
    exitflag: int
    iterations: int  # DAQP's; 0 when the previous active set was still optimal (solved on it directly)
    vdot: np.ndarray  # (nv,)
    forces: np.ndarray  # (n_c, 3) world frame (zero rows for swinging feet)
    tau: np.ndarray  # (n_u,) in the order of ``actuated_velocity_indices``
    force_sum: np.ndarray  # (3,) the sum of the forces


class _Configuration:
    """Index sets, constant blocks and the DAQP workspace of one contact configuration."""

    def __init__(self, qp: "WholeBodyQp", contact: tuple):
        self.contact = contact
        stance = [i for i, c in enumerate(contact) if c]
        self.stance = stance
        points = [p for i in stance for p in qp.foot_points[i]]
        mu = [qp.contacts[i].friction_coefficient for i in stance for _ in qp.foot_points[i]]
        f_min = [qp.contacts[i].min_normal_force for i in stance for _ in qp.foot_points[i]]
        self.nfs = nfs = 3 * len(points)
        u = list(qp.fb) + [j for i in stance for j in qp.foot_velocities[i]]
        if len(set(u)) != len(u):
            raise ValueError("feet share velocity indices with each other or the floating base")
        self.u = np.array(u, dtype=int)
        self.o = np.setdiff1d(np.arange(qp.nv), self.u)
        self.nu_, self.no = len(self.u), len(self.o)
        self.nz = nz = nfs + self.no
        # The stance points' force columns (rows of Jc), the stance feet's rows of foot_J, and the
        # scratch space of K [T_u t_u] = RHS (kernels.py).
        self.f_index = np.array([3 * p + k for p in points for k in range(3)], dtype=np.int64)
        self.foot_rows = np.array([6 * i + k for i in stance for k in range(6)], dtype=np.int64)
        self.K = np.zeros((self.nu_, self.nu_))
        self.rhs = np.zeros((self.nu_, nz + 1))
        # T_ext = [T t] maps [z; 1] to vdot: vdot = T z + t; its o rows are a constant identity block.
        self.T_ext = np.zeros((qp.nv, nz + 1))
        self.T_ext[self.o, nfs:nz] = np.eye(self.no)
        # Scratch space of reduced_problem: H_vv [T t] and M_a [T t].
        self.W = np.zeros((qp.nv, nz + 1))
        self.MT = np.zeros((qp.n_act, nz + 1))
        # Constant force-block Hessian and gradient weights.
        n_pts = len(points)
        S = np.tile(np.eye(3), (1, n_pts))
        self.H_const = np.zeros((nz, nz))  # the force block's constant Hessian, zero elsewhere
        self.H_const[:nfs, :nfs] = qp.w_force_sum * S.T @ S + qp.w_force_reg * np.eye(nfs)
        self.force_sum_gradient = np.ascontiguousarray(-qp.w_force_sum * S.T)  # g[:nfs] = this @ force_sum_des + ...
        # Constraints: friction rows (constant), torque rows (per tick).
        n_fric = 4 * n_pts
        self.r_tau = slice(n_fric, n_fric + qp.n_act)
        self.A = np.zeros((n_fric + qp.n_act, nz))
        for i in range(n_pts):
            for k, (axis, sign) in enumerate(((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))):
                self.A[4 * i + k, 3 * i + axis] = sign
                self.A[4 * i + k, 3 * i + 2] = -mu[i]
        # Simple bounds (DAQP: on the first len(bu) - rows(A) variables): the forces' f_z, and with
        # joint limits the free joints' accelerations (z[nfs:] = vdot[o]).
        limited = qp.limited_joint_mask[np.searchsorted(qp.joints, self.o)] if qp.has_limits else np.zeros(self.no, bool)
        n_simple = nz if limited.any() else nfs
        #: Rows of z bounded by a joint limit, and their positions in ``qp.joints``.
        self.z_limited = nfs + np.flatnonzero(limited)
        self.j_limited = np.searchsorted(qp.joints, self.o[limited])
        # Bounds 2 (q_max - q - h v) / h^2: the horizon h and the constant parts (empty: no limits).
        self.limit_horizon = qp.limit_horizon if qp.has_limits else 1.0
        self.limit_scale = 2.0 / self.limit_horizon**2
        q_upper, q_lower = (qp.q_upper, qp.q_lower) if qp.has_limits else (np.zeros(0), np.zeros(0))
        self.limit_upper, self.limit_lower = (self.limit_scale * q[self.j_limited] for q in (q_upper, q_lower))
        m = n_simple + len(self.A)
        self.bu = np.full(m, INF)
        self.bl = np.full(m, -INF)
        self.bl[2:nfs:3] = f_min
        self.bu[n_simple:n_simple + n_fric] = 0.0
        self.b_tau = slice(n_simple + n_fric, m)
        self.H = np.zeros((nz, nz))
        self.g = np.zeros(nz)
        self.A_tau = self.A[self.r_tau]  # (a view: the torque rows of A)
        self.tau_offset = np.zeros(qp.n_act)
        self.has_limits = len(self.z_limited) > 0
        self.model = daqp.Model()
        self.needs_setup = True
        # The active set of the last solve (constraint indices, and which bound), and the scratch
        # space of solve_on_active_set (kernels.py), which re-solves on it while it stays optimal.
        self.active, self.at_upper = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool)
        self.z = np.zeros(nz)
        self.L, self.Y, self.S, self.lam = np.zeros((nz, nz)), np.zeros((nz, nz)), np.zeros((nz, nz)), np.zeros(nz)
        #: The compiled call's ArrayTable (WholeBodyQp._table) and the caller's arrays it holds.
        self.table, self.table_inputs = None, ()

    def remember_active_set(self, multipliers) -> None:
        """The constraints DAQP's solution holds (non-zero multipliers; positive: at the upper bound)."""
        self.active = np.flatnonzero(multipliers).astype(np.int64)
        self.at_upper = multipliers[self.active] > 0.0
        self.table = None  # (it holds the old active set's arrays)


class WholeBodyQp:
    """Preallocated whole-body QP; :meth:`solve` fills it in place and calls DAQP.

    Args:
        nv: number of generalised velocities.
        floating_velocity_indices: indices of the unactuated (floating-base) velocity rows.
        actuated_velocity_indices: velocity index of each actuator, in actuator order.
        contacts: one :class:`ContactSurface` per foot (force variables are grouped contact by
            contact in this order).
        torque_limits: symmetric bound per actuator [N m] (already scaled by any margin).
        n_task_rows: number of stacked acceleration task rows passed to :meth:`solve`.
        force_sum_weight, force_regularization, acceleration_regularization: cost weights.
        posture_weights: weight per joint velocity (length ``nv - len(floating)``), ordered as the
            velocity vector without the floating rows.
        position_limits: optional ``(lower, upper)`` joint positions [rad or m] in the same order
            (infinite: none). The accelerations of the joints no stance foot fixes (swing leg,
            upper body) are then bounded so that, held for ``limit_horizon_s``, they stop the joint
            before the limit: ``vdot <= 2 (q_max - q - h v) / h^2`` (and likewise below). Stance
            leg joints follow the base and are not bounded (the bound could make the QP infeasible).
        limit_horizon_s: that horizon ``h`` [s].
        max_iterations: DAQP iteration limit.
    """

    def __init__(
        self,
        nv: int,
        floating_velocity_indices,
        actuated_velocity_indices,
        contacts,
        torque_limits,
        n_task_rows: int,
        force_sum_weight: float,
        force_regularization: float,
        acceleration_regularization: float,
        posture_weights,
        max_iterations: int = 1000,
        position_limits=None,
        limit_horizon_s: float = 0.05,
    ):
        self.nv = int(nv)
        self.fb = np.asarray(floating_velocity_indices, dtype=int)
        self.act = np.asarray(actuated_velocity_indices, dtype=int)
        self.n_act = len(self.act)
        self.joints = np.setdiff1d(np.arange(self.nv), self.fb)
        self.contacts = tuple(contacts)
        for i, contact in enumerate(self.contacts):
            contact.validate(i)
        self.foot_velocities = [np.asarray(c.velocity_indices, dtype=int) for c in self.contacts]
        self.points_per_foot = tuple(int(c.n_points) for c in self.contacts)
        self.n_feet = len(self.points_per_foot)
        starts = np.cumsum((0,) + self.points_per_foot)
        self.foot_points = [list(range(starts[i], starts[i + 1])) for i in range(self.n_feet)]
        self.nc = int(starts[-1])
        self.nf = 3 * self.nc
        self.n_task = int(n_task_rows)
        torque_limits = np.asarray(torque_limits, dtype=float)
        posture_weights = np.asarray(posture_weights, dtype=float)
        if torque_limits.shape != self.act.shape:
            raise ValueError(
                f"torque_limits has shape {torque_limits.shape}, expected {self.act.shape}"
            )
        if posture_weights.shape != self.joints.shape:
            raise ValueError(
                f"posture_weights has shape {posture_weights.shape}, expected {self.joints.shape}"
            )
        if not (force_regularization > 0.0 and acceleration_regularization > 0.0):
            raise ValueError("force_regularization and acceleration_regularization must be > 0 "
                             "(they make the QP Hessian positive definite)")
        self.tau_limits = np.ascontiguousarray(torque_limits)
        self.w_force_sum = float(force_sum_weight)
        self.w_force_reg = float(force_regularization)
        self.max_iterations = int(max_iterations)
        #: Tolerances of the active-set check, DAQP's own defaults: constraint violation, and
        #: multiplier sign.
        self.primal_tol, self.dual_tol = 1e-6, 1e-12
        self._posture_w = np.ascontiguousarray(posture_weights)
        self.has_limits = position_limits is not None
        if self.has_limits:
            lower, upper = (np.asarray(v, dtype=float) for v in position_limits)
            if lower.shape != self.joints.shape or upper.shape != self.joints.shape or np.any(lower > upper):
                raise ValueError(f"position_limits must be two arrays of shape {self.joints.shape} with lower <= upper")
            if not (limit_horizon_s > 0.0):
                raise ValueError(f"limit_horizon_s must be positive, got {limit_horizon_s}")
            self.q_lower, self.q_upper = lower, upper
            self.limited_joint_mask = np.isfinite(lower) | np.isfinite(upper)
            self.limit_horizon = float(limit_horizon_s)
        self._H_vv_const = acceleration_regularization * np.eye(self.nv)
        self._H_vv_const[self.joints, self.joints] += posture_weights
        self._H_vv, self._g_v = np.zeros((self.nv, self.nv)), np.zeros(self.nv)
        # The compiled call's outputs (a result gets copies).
        self._forces, self._vdot, self._tau, self._force_sum = (np.zeros(n) for n in (self.nf, self.nv, self.n_act, 3))
        self._configs = {}
        # The last solve's timings [s]: the compiled call (the assembly and, most ticks, the solve on
        # the last active set), and DAQP's (0 when it was not called).
        self.t_assembly = self.t_solve = 0.0

    def _configuration(self, contact) -> _Configuration:
        fast = isinstance(contact, np.ndarray) and contact.dtype == np.bool_
        if fast:  # the controller's case: a bool array, looked up by its bytes
            config = self._configs.get(contact.tobytes())
            if config is not None:
                return config
        key = tuple(map(bool, contact))
        config = self._configs.get(key)
        if config is None:
            config = self._configs[key] = _Configuration(self, key)
        if fast:
            self._configs[contact.tobytes()] = config
        return config

    def solve(
        self,
        M: np.ndarray,
        h: np.ndarray,
        Jc: np.ndarray,
        contact,
        foot_J: np.ndarray,
        foot_rhs: np.ndarray,
        task_J: np.ndarray,
        task_rhs: np.ndarray,
        task_w: np.ndarray,
        posture_rhs: np.ndarray,
        force_sum_des: np.ndarray,
        q_joints: np.ndarray | None = None,
        v_joints: np.ndarray | None = None,
    ) -> QpResult:
        """Assembles and solves one QP.

        Args:
            M (nv, nv), h (nv): mass matrix and ``C v - tau_g + D v``.
            Jc (3 n_c, nv): contact point translational Jacobians (world), grouped by foot.
            contact (n_feet,): truthy = foot in contact.
            foot_J (6 n_feet, nv), foot_rhs (6 n_feet,): per foot ``J_foot vdot = rhs`` (the
                no-slip condition; only used for stance feet).
            task_J (n_task, nv), task_rhs (n_task,), task_w (n_task,): acceleration tasks
                ``J vdot ~ rhs`` with weights (0 switches a row off).
            posture_rhs (nv - n_floating,): desired joint accelerations.
            force_sum_des (3,): desired sum of the contact forces [N].
            q_joints, v_joints (nv - n_floating,): joint positions and velocities, for the joint
                limits (required when the QP has ``position_limits``).
        """
        t0 = time.perf_counter()
        c = self._configuration(contact)
        inputs = (task_J, task_w, task_rhs, posture_rhs, M, h, Jc, foot_J, foot_rhs, force_sum_des,
                  *((q_joints, v_joints) if c.has_limits else (_NO_VALUE, _NO_VALUE)))
        table = c.table if c.table is not None and all(map(is_, inputs, c.table_inputs)) else self._table(c, inputs)
        # One compiled call (kernels.py, see there why): the cost in vdot (tasks, posture,
        # regularisation), vdot = T z + t from the equalities, the cost and torque rows in z, their
        # bounds; then, most ticks, the optimum: the last tick's active set is still optimal, and
        # the KKT system on it gives what DAQP, warm-started from that set, returns without an
        # iteration, for a fraction of DAQP's update (a refactorisation of every constraint row).
        outcome = reduced_qp_from_table(table.rows, c.b_tau.start, c.limit_horizon, c.limit_scale, not c.needs_setup,
                                        self.primal_tol, self.dual_tol)
        forces, vdot, tau, force_sum = self._forces, self._vdot, self._tau, self._force_sum
        t1 = time.perf_counter()
        self.t_assembly, self.t_solve = t1 - t0, 0.0
        if outcome == SINGULAR:
            return self._failed(-100)
        exitflag, iterations = 1, 0
        if outcome == NEEDS_SOLVER:
            z, exitflag, iterations = self._solve_with_daqp(c)
            self.t_solve = time.perf_counter() - t1
            if exitflag > 0 and recover_solution(z, c.T_ext, c.u, c.o, c.f_index, c.A_tau, c.tau_offset, forces,
                                                 vdot, tau, force_sum):
                outcome = SOLVED
        if outcome != SOLVED:
            # Start this configuration from scratch next time (its active set may be corrupt).
            c.needs_setup = True
            return self._failed(exitflag, iterations)
        return QpResult(True, exitflag, iterations, vdot.copy(), forces.reshape(self.nc, 3).copy(), tau.copy(),
                        force_sum.copy())

    def _table(self, c: _Configuration, inputs) -> ArrayTable:
        """The ArrayTable of the compiled call (``QP_TABLE_ARRAYS``) on configuration ``c`` and the
        caller's ``inputs`` (as in :meth:`solve`); kept in ``c`` while the caller passes the same
        arrays, if they are C-contiguous float64 arrays (else it views contiguous copies, made
        anew each call)."""
        if any(a is None for a in inputs):
            raise ValueError("q_joints and v_joints are required: the QP has position limits")
        reusable = all(isinstance(a, np.ndarray) and a.dtype == np.float64 and a.flags.c_contiguous for a in inputs)
        task_J, task_w, task_rhs, posture_rhs, M, h, Jc, foot_J, foot_rhs, force_sum_des, q, v = (
            np.ascontiguousarray(a, dtype=float) for a in inputs)
        arrays = dict(
            task_J=task_J, task_w=task_w, task_rhs=task_rhs, H_vv_const=self._H_vv_const, joints=self.joints,
            posture_w=self._posture_w, posture_rhs=posture_rhs, H_vv=self._H_vv, g_v=self._g_v, M=M, h=h, Jc=Jc,
            foot_J=foot_J, foot_rhs=foot_rhs, fb=self.fb, foot_rows=c.foot_rows, u=c.u, o=c.o, f_index=c.f_index,
            K=c.K, RHS=c.rhs, T_ext=c.T_ext, act_rows=self.act, H_const=c.H_const,
            force_gradient=c.force_sum_gradient, force_sum_des=force_sum_des, W=c.W, MT=c.MT, H=c.H, g=c.g,
            A_tau=c.A_tau, tau_offset=c.tau_offset, tau_limits=self.tau_limits, z_limited=c.z_limited,
            j_limited=c.j_limited, q_joints=q, v_joints=v, limit_upper=c.limit_upper, limit_lower=c.limit_lower,
            bu=c.bu, bl=c.bl, A=c.A, active=c.active, at_upper=c.at_upper, z=c.z, L=c.L, Y=c.Y, S=c.S, lam=c.lam,
            forces=self._forces, vdot=self._vdot, tau=self._tau, force_sum=self._force_sum)
        table = ArrayTable(arrays[name] for name in QP_TABLE_ARRAYS)
        c.table, c.table_inputs = (table, inputs) if reusable else (None, ())
        return table

    def _solve_with_daqp(self, c: _Configuration):
        """``(z, exitflag, iterations)`` of DAQP on configuration ``c``'s problem (warm-started from
        its workspace's last active set); ``(None, flag < 0, 0)`` if DAQP refused the data."""
        model = c.model
        if c.needs_setup:
            model.settings = {"iter_limit": self.max_iterations}
            flag, _ = model.setup(c.H, c.g, c.A, c.bu, c.bl)
            c.needs_setup = flag < 0
        else:
            flag = model.update(H=c.H, f=c.g, A=c.A, bupper=c.bu, blower=c.bl)
        if flag < 0:
            c.needs_setup = True
            return None, int(flag), 0
        z, _, exitflag, info = model.solve()
        if exitflag > 0:
            c.remember_active_set(info["lam"])
        return z, int(exitflag), int(info.get("iterations", 0))

    def _failed(self, exitflag: int, iterations: int = 0) -> QpResult:
        return QpResult(False, int(exitflag), int(iterations), np.full(self.nv, np.nan),
                        np.full((self.nc, 3), np.nan), np.full(self.n_act, np.nan), np.full(3, np.nan))


# ---------------------------------------------------------------------------------------------
# Task-space helpers (numpy).

def rpy_to_rotation(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), Drake's RollPitchYaw convention."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])
