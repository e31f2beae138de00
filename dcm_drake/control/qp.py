"""Whole-body inverse-dynamics QP: pure numpy assembly plus the DAQP solve (no Drake import).

Decision variables ``x = [f, vdot]``: the 3-D contact forces ``f`` (world frame, ``n_c`` points,
stacked ``[f_0x, f_0y, f_0z, f_1x, ...]``) FIRST, so that their bounds are DAQP "simple bounds",
then the generalised accelerations ``vdot`` (``nv``).

Constraints (all rows always present, so the workspace keeps one shape and warm-starts):

* floating-base rows of the dynamics ``M_u vdot + h_u = J_u^T f`` (equalities);
* per foot, 6 rows ``J_foot vdot = rhs`` (the no-slip spatial acceleration of a stance foot):
  equalities for a foot in contact, unbounded (inactive) rows for a swinging foot;
* the linearised friction pyramid, 4 rows per point: ``|f_x|, |f_y| <= mu f_z``;
* torque limits of the actuated rows: ``-lim <= M_a vdot + h_a - J_a^T f <= lim``;
* simple bounds: ``f_z >= f_min`` at points of a stance foot, ``f = 0`` at points of a swinging
  foot.

Cost ``0.5 x^T H x + g^T x``, the sum of weighted squared errors:

* ``w_F |sum_i f_i - F_des|^2``: the contact-force sum the DCM law asks for (main task);
* ``sum_k w_k (J_k vdot - r_k)^2``: stacked acceleration-level task rows (the caller puts the
  PD + feed-forward target minus the bias acceleration ``Jdot v`` in ``r_k``);
* ``w_q |vdot_joints - r_q|^2``: joint posture (per joint weights);
* ``w_fr |f|^2 + w_vr |vdot|^2``: regularisation (makes H positive definite; the force term also
  spreads the load over the points).

Here ``h = C(q, v) v - tau_g(q) + D v`` (bias, gravity and the joints' viscous damping ``D``), so the
torques ``tau = M_a vdot + h_a - J_a^T f`` cancel the damping the simulator applies.
"""

from __future__ import annotations

from dataclasses import dataclass

import time

import daqp
import numpy as np

#: DAQP's infinity: bounds at +-INF are never activated.
INF = 1e30
_EQUALITY = 5  # DAQP sense flag


@dataclass
class QpResult:
    """One solve's outcome. On failure ``vdot``, ``forces`` and ``tau`` hold NaN."""

    success: bool
    exitflag: int
    iterations: int
    vdot: np.ndarray  # (nv,)
    forces: np.ndarray  # (n_c, 3) world frame
    tau: np.ndarray  # (n_u,) in the order of ``actuated_velocity_indices``

    @property
    def force_sum(self) -> np.ndarray:
        return self.forces.sum(axis=0)


class WholeBodyQp:
    """Preallocated QP of fixed shape; :meth:`solve` fills it in place and calls DAQP.

    Args:
        nv: number of generalised velocities.
        floating_velocity_indices: indices of the unactuated (floating-base) velocity rows.
        actuated_velocity_indices: velocity index of each actuator, in actuator order.
        points_per_foot: number of contact points of each foot (the force variables are grouped
            foot by foot in this order).
        torque_limits: symmetric bound per actuator [N m] (already scaled by any margin).
        friction_coefficient: mu of the linearised pyramid.
        min_normal_force: lower bound of f_z at each point of a stance foot [N].
        n_task_rows: number of stacked acceleration task rows passed to :meth:`solve`.
        force_sum_weight, force_regularization, acceleration_regularization: cost weights.
        posture_weights: weight per joint velocity (length ``nv - len(floating)``), ordered as the
            velocity vector without the floating rows.
        max_iterations: DAQP iteration limit.
    """

    def __init__(
        self,
        nv: int,
        floating_velocity_indices,
        actuated_velocity_indices,
        points_per_foot,
        torque_limits,
        friction_coefficient: float,
        min_normal_force: float,
        n_task_rows: int,
        force_sum_weight: float,
        force_regularization: float,
        acceleration_regularization: float,
        posture_weights,
        max_iterations: int = 1000,
    ):
        self.nv = int(nv)
        self.fb = np.asarray(floating_velocity_indices, dtype=int)
        self.act = np.asarray(actuated_velocity_indices, dtype=int)
        self.joints = np.setdiff1d(np.arange(self.nv), self.fb)
        self.points_per_foot = tuple(int(n) for n in points_per_foot)
        self.n_feet = len(self.points_per_foot)
        self.nc = sum(self.points_per_foot)
        self.nf = 3 * self.nc
        self.n = self.nf + self.nv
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
        if not (friction_coefficient > 0.0):
            raise ValueError(f"friction_coefficient must be positive, got {friction_coefficient}")
        if not (min_normal_force >= 0.0):
            raise ValueError(f"min_normal_force must be >= 0, got {min_normal_force}")
        if not (force_regularization > 0.0 and acceleration_regularization > 0.0):
            raise ValueError("force_regularization and acceleration_regularization must be > 0 "
                             "(they make the QP Hessian positive definite)")
        self.tau_limits = torque_limits
        self.mu = float(friction_coefficient)
        self.f_min = float(min_normal_force)
        self.w_force_sum = float(force_sum_weight)
        self.max_iterations = int(max_iterations)

        nf, nv, n = self.nf, self.nv, self.n
        n_fb, n_act = len(self.fb), len(self.act)
        # Row blocks of the general constraints.
        self.r_fb = slice(0, n_fb)
        self.r_foot = slice(n_fb, n_fb + 6 * self.n_feet)
        self.r_fric = slice(self.r_foot.stop, self.r_foot.stop + 4 * self.nc)
        self.r_tau = slice(self.r_fric.stop, self.r_fric.stop + n_act)
        self.m_general = self.r_tau.stop
        self.m = nf + self.m_general  # simple bounds first, as DAQP expects

        # Constant Hessian part: force sum (w_F S^T S), regularisation, posture.
        self._H_const = np.zeros((n, n))
        S = np.tile(np.eye(3), (1, self.nc))
        self._H_const[:nf, :nf] = self.w_force_sum * S.T @ S + force_regularization * np.eye(nf)
        self._H_const[nf:, nf:] = acceleration_regularization * np.eye(nv)
        self._posture_w = posture_weights
        self._H_const[nf + self.joints, nf + self.joints] += posture_weights
        self.H = self._H_const.copy()
        self.g = np.zeros(n)

        self.A = np.zeros((self.m_general, n))
        # Friction pyramid rows (constant): +-f_x - mu f_z <= 0, +-f_y - mu f_z <= 0.
        for i in range(self.nc):
            r = self.r_fric.start + 4 * i
            for k, (axis, sign) in enumerate(((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))):
                self.A[r + k, 3 * i + axis] = sign
                self.A[r + k, 3 * i + 2] = -self.mu
        self.bu = np.full(self.m, INF)
        self.bl = np.full(self.m, -INF)
        self.bu[nf + self.r_fric.start:nf + self.r_fric.stop] = 0.0
        self.sense = np.zeros(self.m, dtype=np.int32)
        self.sense[nf + self.r_fb.start:nf + self.r_fb.stop] = _EQUALITY

        self._point_foot = np.repeat(np.arange(self.n_feet), self.points_per_foot)
        self._contact = None  # contact mask the bounds/sense were last set for
        self._model = daqp.Model()
        self._needs_setup = True
        self._Wtask_J = np.zeros((self.n_task, nv))
        self.last_lam = None
        self.t_assembly = self.t_solve = 0.0  # last solve's timings [s]

    # ----------------------------------------------------------------------------------------
    def _set_contact(self, contact: np.ndarray) -> None:
        """Bounds and senses that depend only on which feet are in contact."""
        nf = self.nf
        for foot in range(self.n_feet):
            stance = bool(contact[foot])
            idx = np.flatnonzero(self._point_foot == foot)
            cols = (3 * idx[:, None] + np.arange(3)).ravel()
            if stance:
                self.bl[cols] = -INF
                self.bu[cols] = INF
                self.bl[3 * idx + 2] = self.f_min
                self.sense[cols] = 0
            else:
                self.bl[cols] = 0.0
                self.bu[cols] = 0.0
                self.sense[cols] = _EQUALITY
            rows = nf + self.r_foot.start + 6 * foot + np.arange(6)
            self.sense[rows] = _EQUALITY if stance else 0
            if not stance:
                self.bl[rows] = -INF
                self.bu[rows] = INF
        self._contact = contact.copy()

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
    ) -> QpResult:
        """Assembles and solves one QP.

        Args:
            M (nv, nv), h (nv): mass matrix and ``C v - tau_g + D v``.
            Jc (3 n_c, nv): contact point translational Jacobians (world), grouped by foot.
            contact (n_feet,): truthy = foot in contact.
            foot_J (6 n_feet, nv), foot_rhs (6 n_feet,): per foot ``J_foot vdot = rhs`` (the
                no-slip condition; only enforced for stance feet).
            task_J (n_task, nv), task_rhs (n_task,), task_w (n_task,): acceleration tasks
                ``J vdot ~ rhs`` with weights (0 switches a row off).
            posture_rhs (nv - n_floating,): desired joint accelerations.
            force_sum_des (3,): desired sum of the contact forces [N].
        """
        t0 = time.perf_counter()
        nf = self.nf
        contact = np.asarray(contact, dtype=bool)
        sense_changed = self._contact is None or np.any(contact != self._contact)
        if sense_changed:
            self._set_contact(contact)

        # Cost.
        H, g = self.H, self.g
        np.multiply(task_w[:, None], task_J, out=self._Wtask_J)
        H[:] = self._H_const
        H[nf:, nf:] += task_J.T @ self._Wtask_J
        g[:nf] = np.tile(-self.w_force_sum * np.asarray(force_sum_des, dtype=float), self.nc)
        g[nf:] = -(task_rhs @ self._Wtask_J)
        g[nf + self.joints] -= self._posture_w * posture_rhs

        # Constraints.
        A, bu, bl = self.A, self.bu, self.bl
        A[self.r_fb, :nf] = -Jc[:, self.fb].T
        A[self.r_fb, nf:] = M[self.fb]
        bu[nf + self.r_fb.start:nf + self.r_fb.stop] = -h[self.fb]
        bl[nf + self.r_fb.start:nf + self.r_fb.stop] = -h[self.fb]
        A[self.r_foot, nf:] = foot_J
        for foot in range(self.n_feet):
            if contact[foot]:
                rows = slice(nf + self.r_foot.start + 6 * foot, nf + self.r_foot.start + 6 * foot + 6)
                bu[rows] = foot_rhs[6 * foot:6 * foot + 6]
                bl[rows] = foot_rhs[6 * foot:6 * foot + 6]
        A[self.r_tau, :nf] = -Jc[:, self.act].T
        A[self.r_tau, nf:] = M[self.act]
        h_a = h[self.act]
        bu[nf + self.r_tau.start:nf + self.r_tau.stop] = self.tau_limits - h_a
        bl[nf + self.r_tau.start:nf + self.r_tau.stop] = -self.tau_limits - h_a

        t1 = time.perf_counter()
        self.t_assembly = t1 - t0
        model = self._model
        if self._needs_setup:
            model.settings = {"iter_limit": self.max_iterations}
            flag, _ = model.setup(H, g, A, bu, bl, self.sense)
            self._needs_setup = flag < 0
        elif sense_changed:
            flag = model.update(H=H, f=g, A=A, bupper=bu, blower=bl, sense=self.sense)
        else:
            flag = model.update(H=H, f=g, A=A, bupper=bu, blower=bl)
        if flag < 0:
            self._needs_setup = True
            self.t_solve = time.perf_counter() - t1
            return self._failed(flag)
        x, _, exitflag, info = model.solve()
        self.t_solve = time.perf_counter() - t1
        if exitflag <= 0 or not np.all(np.isfinite(x)):
            # Start the next solve from scratch (the workspace's active set may be corrupt).
            self._needs_setup = True
            return self._failed(exitflag, info.get("iterations", 0))
        self.last_lam = info["lam"]
        f = x[:nf]
        vdot = x[nf:]
        tau = M[self.act] @ vdot + h_a - Jc[:, self.act].T @ f
        return QpResult(True, int(exitflag), int(info["iterations"]), vdot.copy(),
                        f.reshape(self.nc, 3).copy(), tau)

    def _failed(self, exitflag: int, iterations: int = 0) -> QpResult:
        nan = np.full
        return QpResult(False, int(exitflag), int(iterations), nan(self.nv, np.nan),
                        nan((self.nc, 3), np.nan), nan(len(self.act), np.nan))


# ---------------------------------------------------------------------------------------------
# Task-space helpers (numpy).

def rpy_to_rotation(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), Drake's RollPitchYaw convention."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of the rotation matrix R."""
    vee = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    cos_angle = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    angle = np.arccos(cos_angle)
    if angle < 1e-6:
        return 0.5 * vee
    if np.pi - angle < 1e-4:
        # Near pi: axis from the symmetric part (vee ~ 0 there).
        B = 0.5 * (R + np.eye(3))
        axis = np.sqrt(np.maximum(np.diag(B), 0.0))
        k = int(np.argmax(axis))
        axis = B[k] / np.sqrt(B[k, k])
        if vee @ axis < 0:
            axis = -axis
        return angle * axis / np.linalg.norm(axis)
    return angle / (2.0 * np.sin(angle)) * vee


def orientation_pd(R: np.ndarray, w: np.ndarray, R_des: np.ndarray, kp: float, kd: float,
                   w_des=None) -> np.ndarray:
    """Desired angular acceleration (world): kp log(R_des R^T) + kd (w_des - w)."""
    w_des = np.zeros(3) if w_des is None else w_des
    return kp * rotation_log(R_des @ R.T) + kd * (w_des - w)
