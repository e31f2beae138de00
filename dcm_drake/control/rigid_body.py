"""The controller's rigid-body model: a tree of bodies on revolute, prismatic and weld joints under
one quaternion floating base, evaluated by compiled (numba) kernels. Pure numpy + numba, no Drake
(``dcm_drake.systems.model_tree`` reads a :class:`RigidBodyTree` off a MultibodyPlant).

One call of :func:`evaluate_tree` gives, for a state ``x = [q, v]``, every body's pose, spatial
velocity and bias acceleration, the mass matrix ``M`` (CRBA), the bias ``h = C(q, v) v - tau_g``
(RNEA at ``vdot = 0`` with gravity as an acceleration of the world), the CoM and its velocity:
what the whole-body controller and the estimator asked Drake for in ten queries a tick. Frames'
Jacobians and bias accelerations then cost a few columns each (:func:`point_jacobians`,
:func:`frame_jacobian_and_bias`). Why compiled: see :mod:`dcm_drake.control.kernels`.

Conventions (Drake's): spatial vectors are ``[angular; linear]``; the floating base's velocities
are its angular velocity and its origin's velocity, both in world; Jacobians are with respect to
``v``. Inside the kernels motion and force vectors are in world coordinates about the world origin
(Featherstone's "ground" coordinates): there a body's spatial inertia, a composite inertia and a
joint's motion axis need no transforms between bodies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numba.types import float64, int64, void

from dcm_drake._array_table import TABLE, ArrayTable, idx, mask, mat, ten, vec
from dcm_drake._numba import BOOL_IN, IDX, MASK, MAT, MAT_IN, TEN, TEN_IN, VEC, VEC_IN

#: Joint types of :attr:`RigidBodyTree.joint_type`.
WELD, REVOLUTE, PRISMATIC, FLOATING = 0, 1, 2, 3


@dataclass(frozen=True)
class RigidBodyTree:
    """The model's constant data, one row per body (world excluded) in topological order (a parent
    before its children). Poses are ``(R, p)`` pairs: ``X_PF`` the joint's frame F on the parent's
    body frame, ``X_MB`` the body frame in the joint's moving frame M."""

    parent: np.ndarray  # (n,) row of the parent body, -1 for the world
    joint_type: np.ndarray  # (n,) WELD, REVOLUTE, PRISMATIC or FLOATING
    q_start: np.ndarray  # (n,) first position of the body's joint in q
    v_start: np.ndarray  # (n,) first velocity of the body's joint in v
    R_PF: np.ndarray  # (n, 3, 3)
    p_PF: np.ndarray  # (n, 3)
    axis: np.ndarray  # (n, 3) unit axis of a revolute or prismatic joint, in F (= in M)
    R_MB: np.ndarray  # (n, 3, 3)
    p_MB: np.ndarray  # (n, 3)
    mass: np.ndarray  # (n,) [kg]
    com: np.ndarray  # (n, 3) CoM in the body frame [m]
    inertia: np.ndarray  # (n, 3, 3) rotational inertia about the CoM, in the body frame [kg m^2]
    reflected_inertia: np.ndarray  # (nv,) rotor inertia on M's diagonal [kg m^2]
    gravity: np.ndarray  # (3,) [m/s^2]
    dof_body: np.ndarray  # (nv,) the body a velocity moves
    supports: np.ndarray  # (n, nv) bool: velocity j moves body i (j is on i's path to the world)
    body_index: np.ndarray  # (n,) the plant's index of each body

    @property
    def n_bodies(self) -> int:
        return len(self.parent)

    @property
    def nv(self) -> int:
        return len(self.dof_body)


class TreeState:
    """:func:`evaluate_tree`'s results for one state, in buffers reused from state to state (so a
    result is valid until the next :meth:`evaluate`); the attributes are read-only views.

    Attributes: ``R``, ``p`` (n, 3, 3), (n, 3): body poses in world; ``V``, ``A_bias`` (n, 6): body
    spatial velocities and bias accelerations (``vdot = 0``, no gravity) in ground coordinates;
    ``S`` (nv, 6): each velocity's motion axis in ground coordinates; ``M`` (nv, nv), ``h`` (nv,);
    ``com``, ``com_velocity`` (3,).
    """

    _OUTPUTS = ("R", "p", "S", "V", "A_bias", "M", "h", "com", "com_velocity")

    def __init__(self, tree: RigidBodyTree):
        n, nv = tree.n_bodies, tree.nv
        shapes = {"R": (n, 3, 3), "p": (n, 3), "S": (nv, 6), "V": (n, 6), "A_bias": (n, 6), "M": (nv, nv),
                  "h": (nv,), "com": (3,), "com_velocity": (3,),
                  "inertia_O": (n, 3, 3),  # composite rotational inertias about the world origin
                  "moments": (n, 4),  # composite [m, m c] (c: the CoM in world)
                  "force": (n, 6),  # composite body forces of the Newton-Euler pass
                  "frames": (2, 3, 3), "vectors": (6, 6)}  # scratch
        self._buffers = [np.zeros(shape) for shape in shapes.values()]
        self._table, self._table_tree = None, None  # (evaluate)
        for name, buffer in zip(shapes, self._buffers):
            if name in self._OUTPUTS:
                view = buffer.view()
                view.setflags(write=False)
                setattr(self, name, view)

    def evaluate(self, tree: RigidBodyTree, x) -> None:
        """Evaluates the tree at ``x`` (nq + nv) into the buffers."""
        if tree is not self._table_tree:  # (the tree's arrays and the buffers: one argument, see _array_table)
            self._table = ArrayTable([getattr(tree, name) for name in _TREE_ARRAYS] + self._buffers)
            self._table_tree = tree
        evaluate_tree_from_table(self._table.rows, x)


# ---------------------------------------------------------------------------------------------
# Small 3-vector helpers.

@numba.njit(void(VEC_IN, VEC_IN, VEC), cache=True)
def _cross_into(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@numba.njit(void(VEC_IN, VEC_IN, VEC), cache=True)
def _motion_cross(V, S, out):
    """``out = V x S`` for motion vectors ``[w; v]``: ``[w x w_S; w x v_S + v x w_S]``."""
    w, v, ws, vs = V[0:3], V[3:6], S[0:3], S[3:6]
    out[0] = w[1] * ws[2] - w[2] * ws[1]
    out[1] = w[2] * ws[0] - w[0] * ws[2]
    out[2] = w[0] * ws[1] - w[1] * ws[0]
    out[3] = w[1] * vs[2] - w[2] * vs[1] + v[1] * ws[2] - v[2] * ws[1]
    out[4] = w[2] * vs[0] - w[0] * vs[2] + v[2] * ws[0] - v[0] * ws[2]
    out[5] = w[0] * vs[1] - w[1] * vs[0] + v[0] * ws[1] - v[1] * ws[0]


@numba.njit(void(MAT_IN, VEC_IN, VEC_IN, VEC), cache=True)
def _inertia_times(I_O, moments, V, out):
    """``out = I V``, the momentum of a motion ``V = [w; v]`` through a (composite) spatial inertia in
    ground coordinates: rotational inertia ``I_O`` about the world origin, mass ``m`` and first
    moment ``m c`` (``moments = [m, m c]``): ``[I_O w + m c x v; m v - m c x w]``."""
    m, hx, hy, hz = moments[0], moments[1], moments[2], moments[3]
    w, v = V[0:3], V[3:6]
    for i in range(3):
        out[i] = I_O[i, 0] * w[0] + I_O[i, 1] * w[1] + I_O[i, 2] * w[2]
    out[0] += hy * v[2] - hz * v[1]
    out[1] += hz * v[0] - hx * v[2]
    out[2] += hx * v[1] - hy * v[0]
    out[3] = m * v[0] - (hy * w[2] - hz * w[1])
    out[4] = m * v[1] - (hz * w[0] - hx * w[2])
    out[5] = m * v[2] - (hx * w[1] - hy * w[0])


@numba.njit(void(VEC_IN, MAT), cache=True)
def _quaternion_rotation_into(q, R):
    """:func:`quaternion_rotation` into ``R`` (no array allocated: the tick's evaluation allocates none)."""
    n = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    R[0, 0], R[0, 1], R[0, 2] = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)


@numba.njit(MAT(VEC_IN), cache=True)
def quaternion_rotation(q) -> np.ndarray:
    """The rotation matrix of the unit quaternion ``q = [w, x, y, z]`` (normalised first, as Drake's
    floating joint does)."""
    R = np.empty((3, 3))
    _quaternion_rotation_into(q, R)
    return R


@numba.njit(void(MAT_IN, VEC_IN, float64, MAT), cache=True)
def _axis_rotation_into(R_WF, k, angle, R_WM):
    """``R_WM = R_WF R_FM``, ``R_FM`` the rotation by ``angle`` about the unit axis ``k`` (Rodrigues)."""
    kx, ky, kz = k[0], k[1], k[2]
    s, c = math.sin(angle), math.cos(angle)
    t = 1.0 - c
    # (R_FM's entries as scalars: no array allocated per joint and state.)
    r00, r01, r02 = c + kx * kx * t, kx * ky * t - kz * s, kx * kz * t + ky * s
    r10, r11, r12 = ky * kx * t + kz * s, c + ky * ky * t, ky * kz * t - kx * s
    r20, r21, r22 = kz * kx * t - ky * s, kz * ky * t + kx * s, c + kz * kz * t
    for i in range(3):
        a0, a1, a2 = R_WF[i, 0], R_WF[i, 1], R_WF[i, 2]
        R_WM[i, 0] = a0 * r00 + a1 * r10 + a2 * r20
        R_WM[i, 1] = a0 * r01 + a1 * r11 + a2 * r21
        R_WM[i, 2] = a0 * r02 + a1 * r12 + a2 * r22


@numba.njit(void(MAT_IN, VEC_IN, VEC_IN, VEC), cache=True)
def _in_world(R_WB, p_WB, p_B, out):
    """``out = p_WB + R_WB p_B``: a point given in a body's frame, in world."""
    for r in range(3):
        out[r] = p_WB[r] + R_WB[r, 0] * p_B[0] + R_WB[r, 1] * p_B[1] + R_WB[r, 2] * p_B[2]


@numba.njit(void(MAT_IN, BOOL_IN, VEC_IN, MAT, int64), cache=True)
def _translational_rows(S, support, p, J, row):
    """Rows ``row .. row + 2`` of ``J``: the translational velocity Jacobian (world) of the world
    point ``p`` on a body whose path to the world has the velocities ``support``: columns
    ``S_lin + S_ang x p``, zero for the other velocities."""
    for j in range(S.shape[0]):
        if not support[j]:
            J[row, j] = J[row + 1, j] = J[row + 2, j] = 0.0
            continue
        s = S[j]
        J[row, j] = s[3] + s[1] * p[2] - s[2] * p[1]
        J[row + 1, j] = s[4] + s[2] * p[0] - s[0] * p[2]
        J[row + 2, j] = s[5] + s[0] * p[1] - s[1] * p[0]


# ---------------------------------------------------------------------------------------------
# The tree at one state.

@numba.njit(void(IDX, IDX, IDX, IDX, TEN_IN, MAT_IN, MAT_IN, TEN_IN, MAT_IN, VEC_IN, MAT_IN, TEN_IN, VEC_IN,
                 VEC_IN, IDX, MASK, VEC_IN, TEN, MAT, MAT, MAT, MAT, MAT, VEC, VEC, VEC, TEN, MAT, MAT, TEN, MAT),
            cache=True)
def evaluate_tree(parent, joint_type, q_start, v_start, R_PF, p_PF, axis, R_MB, p_MB, mass, com_B, inertia_B,
                  reflected, gravity, dof_body, supports, x, R, p, S, V, A_bias, M, h, com, com_velocity,
                  I_O, moments, force, frames, vectors):
    """Poses, motion axes, velocities and bias accelerations (forward pass), then ``M`` by the
    composite-rigid-body algorithm and ``h = C v - tau_g`` by the recursive Newton-Euler algorithm
    at ``vdot = 0`` (backward pass), and the CoM and its velocity. See :class:`TreeState`.
    ``frames`` (2, 3, 3) and ``vectors`` (6, 6) are scratch space (no array is allocated per call)."""
    n, nv = parent.shape[0], dof_body.shape[0]
    nq = x.shape[0] - nv
    R_WF, R_WM, column, tmp = frames[0], frames[1], vectors[4], vectors[5]
    p_WF, p_WM, a_W, c_W = vectors[0, 0:3], vectors[1, 0:3], vectors[2, 0:3], vectors[3, 0:3]
    mass_total, com[:], com_velocity[:] = 0.0, 0.0, 0.0
    for i in range(n):
        P = parent[i]
        # The joint's frame F in world, and the parent's velocity and bias acceleration.
        for r in range(3):
            for c in range(3):
                R_WF[r, c] = R_PF[i, r, c] if P < 0 else (
                    R[P, r, 0] * R_PF[i, 0, c] + R[P, r, 1] * R_PF[i, 1, c] + R[P, r, 2] * R_PF[i, 2, c])
            p_WF[r] = p_PF[i, r] if P < 0 else p[P, r] + R[P, r, 0] * p_PF[i, 0] + R[P, r, 1] * p_PF[i, 1] + R[P, r, 2] * p_PF[i, 2]
        for r in range(6):
            V[i, r] = 0.0 if P < 0 else V[P, r]
            A_bias[i, r] = 0.0 if P < 0 else A_bias[P, r]
        kind, qi, vi = joint_type[i], q_start[i], v_start[i]
        if kind == FLOATING:  # quaternion [w, x, y, z] and position; velocities [w_WB; v_WB] in world
            _quaternion_rotation_into(x[qi:qi + 4], R_WM)
            for r in range(3):
                p_WM[r] = x[qi + 4 + r]
            w_B, v_B = x[nq + vi:nq + vi + 3], x[nq + vi + 3:nq + vi + 6]
            for k in range(3):  # angular: [e_k; p x e_k] (about the world origin); linear: [0; e_k]
                for r in range(6):
                    S[vi + k, r] = 0.0
                    S[vi + 3 + k, r] = 0.0
                S[vi + k, k] = 1.0
                S[vi + 3 + k, 3 + k] = 1.0
            S[vi + 0, 4], S[vi + 0, 5] = p_WM[2], -p_WM[1]
            S[vi + 1, 3], S[vi + 1, 5] = -p_WM[2], p_WM[0]
            S[vi + 2, 3], S[vi + 2, 4] = p_WM[1], -p_WM[0]
            for r in range(6):
                V[i, r] = 0.0
                for k in range(6):
                    V[i, r] += S[vi + k, r] * x[nq + vi + k]
            # d/dt (v_B + p x w) at vdot = 0: v_B x w.
            A_bias[i, 0], A_bias[i, 1], A_bias[i, 2] = 0.0, 0.0, 0.0
            _cross_into(v_B, w_B, A_bias[i, 3:6])
        elif kind == WELD:
            R_WM[:, :], p_WM[:] = R_WF, p_WF
        else:
            for r in range(3):
                a_W[r] = R_WF[r, 0] * axis[i, 0] + R_WF[r, 1] * axis[i, 1] + R_WF[r, 2] * axis[i, 2]
            if kind == REVOLUTE:
                _axis_rotation_into(R_WF, axis[i], x[qi], R_WM)
                p_WM[:] = p_WF
                column[0:3] = a_W
                _cross_into(p_WF, a_W, column[3:6])  # the axis through p_WF, about the world origin
            else:  # PRISMATIC
                R_WM[:, :] = R_WF
                for r in range(3):
                    p_WM[r] = p_WF[r] + a_W[r] * x[qi]
                column[0:3] = 0.0
                column[3:6] = a_W
            S[vi] = column
            qd = x[nq + vi]
            for r in range(6):
                V[i, r] += column[r] * qd
            _motion_cross(V[i], column, tmp)  # (S fixed in the body: its rate is V x S)
            for r in range(6):
                A_bias[i, r] += tmp[r] * qd
        for r in range(3):  # the body frame: X_WB = X_WM X_MB
            for c in range(3):
                R[i, r, c] = R_WM[r, 0] * R_MB[i, 0, c] + R_WM[r, 1] * R_MB[i, 1, c] + R_WM[r, 2] * R_MB[i, 2, c]
        _in_world(R_WM, p_WM, p_MB[i], p[i])
        # The body's spatial inertia in ground coordinates: I_O = R I_cm R^T + m (|c|^2 1 - c c^T).
        m = mass[i]
        _in_world(R[i], p[i], com_B[i], c_W)
        c2 = c_W[0] ** 2 + c_W[1] ** 2 + c_W[2] ** 2
        for r in range(3):
            for c in range(3):
                value = 0.0
                for k in range(3):
                    value += R[i, r, k] * (inertia_B[i, k, 0] * R[i, c, 0] + inertia_B[i, k, 1] * R[i, c, 1]
                                           + inertia_B[i, k, 2] * R[i, c, 2])
                I_O[i, r, c] = value + m * ((c2 if r == c else 0.0) - c_W[r] * c_W[c])
        moments[i, 0] = m
        for r in range(3):
            moments[i, 1 + r] = m * c_W[r]
        # CoM: sum m c, and sum m (v_O + w x c).
        mass_total += m
        _cross_into(V[i, 0:3], c_W, a_W)
        for r in range(3):
            com[r] += m * c_W[r]
            com_velocity[r] += m * (V[i, 3 + r] + a_W[r])
        # RNEA's body force at vdot = 0: I (A_bias - [0; g]) + V x* (I V).
        for r in range(6):
            tmp[r] = A_bias[i, r] - (gravity[r - 3] if r >= 3 else 0.0)
        _inertia_times(I_O[i], moments[i], tmp, force[i])
        _inertia_times(I_O[i], moments[i], V[i], column)  # the body's momentum
        wx, wy, wz, vx, vy, vz = V[i, 0], V[i, 1], V[i, 2], V[i, 3], V[i, 4], V[i, 5]
        force[i, 0] += wy * column[2] - wz * column[1] + vy * column[5] - vz * column[4]
        force[i, 1] += wz * column[0] - wx * column[2] + vz * column[3] - vx * column[5]
        force[i, 2] += wx * column[1] - wy * column[0] + vx * column[4] - vy * column[3]
        force[i, 3] += wy * column[5] - wz * column[4]
        force[i, 4] += wz * column[3] - wx * column[5]
        force[i, 5] += wx * column[4] - wy * column[3]
    for r in range(3):
        com[r] /= mass_total
        com_velocity[r] /= mass_total
    # Backward pass: composite inertias and forces into the parents.
    for i in range(n - 1, -1, -1):
        P = parent[i]
        if P >= 0:
            for r in range(3):
                for c in range(3):
                    I_O[P, r, c] += I_O[i, r, c]
            for r in range(4):
                moments[P, r] += moments[i, r]
            for r in range(6):
                force[P, r] += force[i, r]
    # h_k = S_k . f(body k); M_jk = S_j . (I^c(body k) S_k) for j on body k's path.
    for k in range(nv):
        body = dof_body[k]
        h[k] = 0.0
        for r in range(6):
            h[k] += S[k, r] * force[body, r]
        _inertia_times(I_O[body], moments[body], S[k], column)
        for j in range(nv):
            if supports[body, j]:
                value = 0.0
                for r in range(6):
                    value += S[j, r] * column[r]
                M[j, k] = value
                M[k, j] = value
        M[k, k] += reflected[k]


@numba.njit(void(MAT_IN, BOOL_IN, MAT_IN, VEC_IN, MAT_IN, MAT, VEC), cache=True)
def _point_jacobians_into(S, support, R_WB, p_WB, points_B, J, p):
    """:func:`point_jacobians` with scratch ``p`` (3)."""
    for a in range(points_B.shape[1]):
        _in_world(R_WB, p_WB, points_B[:, a], p)
        _translational_rows(S, support, p, J, 3 * a)


@numba.njit(void(MAT_IN, BOOL_IN, MAT_IN, VEC_IN, MAT_IN, MAT), cache=True)
def point_jacobians(S, support, R_WB, p_WB, points_B, J):
    """``J`` (3 k, nv): the translational velocity Jacobians (world) of the ``k`` points
    ``points_B`` (3, k, in the body frame) of a body at ``(R_WB, p_WB)`` whose path to the world
    has the velocities ``support``: columns ``S_lin + S_ang x p``."""
    _point_jacobians_into(S, support, R_WB, p_WB, points_B, J, np.empty(3))


@numba.njit(void(MAT_IN, BOOL_IN, MAT_IN, VEC_IN, VEC_IN, VEC_IN, VEC_IN, MAT, VEC, VEC, VEC), cache=True)
def _frame_jacobian_and_bias_into(S, support, R_WB, p_WB, V, A_bias, p_BF, J, bias, p, v_P):
    """:func:`frame_jacobian_and_bias` with scratch ``v_P`` (3)."""
    w = V[0:3]
    _in_world(R_WB, p_WB, p_BF, p)
    for j in range(S.shape[0]):
        for r in range(3):
            J[r, j] = S[j, r] if support[j] else 0.0
    _translational_rows(S, support, p, J, 3)
    # The point's velocity and classical acceleration from the ground-coordinate fields:
    # v_P = v_O + w x p, a_P = a_O + alpha x p + w x v_P.
    _cross_into(w, p, v_P)
    for r in range(3):
        v_P[r] += V[3 + r]
    alpha = A_bias[0:3]
    bias[0], bias[1], bias[2] = alpha[0], alpha[1], alpha[2]
    bias[3] = A_bias[3] + alpha[1] * p[2] - alpha[2] * p[1] + w[1] * v_P[2] - w[2] * v_P[1]
    bias[4] = A_bias[4] + alpha[2] * p[0] - alpha[0] * p[2] + w[2] * v_P[0] - w[0] * v_P[2]
    bias[5] = A_bias[5] + alpha[0] * p[1] - alpha[1] * p[0] + w[0] * v_P[1] - w[1] * v_P[0]


@numba.njit(void(MAT_IN, BOOL_IN, MAT_IN, VEC_IN, VEC_IN, VEC_IN, VEC_IN, MAT, VEC, VEC), cache=True)
def frame_jacobian_and_bias(S, support, R_WB, p_WB, V, A_bias, p_BF, J, bias, p):
    """A frame's spatial velocity Jacobian ``J`` (6, nv: ``[angular; linear]`` of its origin, world),
    bias acceleration ``bias`` (6, ``Jdot v``: angular, and the origin's classical acceleration at
    ``vdot = 0``) and origin ``p`` (world), for a frame at ``p_BF`` on a body at ``(R_WB, p_WB)``
    with ground-coordinate velocity ``V`` and bias ``A_bias``."""
    _frame_jacobian_and_bias_into(S, support, R_WB, p_WB, V, A_bias, p_BF, J, bias, p, np.empty(3))


#: The tree's arrays in :func:`evaluate_tree`'s order; :func:`evaluate_tree_from_table`'s table has
#: them and then :class:`TreeState`'s buffers.
_TREE_ARRAYS = ("parent", "joint_type", "q_start", "v_start", "R_PF", "p_PF", "axis", "R_MB", "p_MB", "mass", "com",
                "inertia", "reflected_inertia", "gravity", "dof_body", "supports")


@numba.njit(void(TABLE, VEC_IN), cache=True)
def evaluate_tree_from_table(t, x):
    """:func:`evaluate_tree` at ``x`` on the arrays of an :class:`~dcm_drake._array_table.ArrayTable`
    ``t`` (the tree's ``_TREE_ARRAYS``, then the buffers of a :class:`TreeState`): one array argument
    in place of 30."""
    evaluate_tree(idx(t, 0), idx(t, 1), idx(t, 2), idx(t, 3), ten(t, 4), mat(t, 5), mat(t, 6), ten(t, 7), mat(t, 8),
                  vec(t, 9), mat(t, 10), ten(t, 11), vec(t, 12), vec(t, 13), idx(t, 14), mask(t, 15), x, ten(t, 16),
                  mat(t, 17), mat(t, 18), mat(t, 19), mat(t, 20), mat(t, 21), vec(t, 22), vec(t, 23), vec(t, 24),
                  ten(t, 25), mat(t, 26), mat(t, 27), ten(t, 28), mat(t, 29))
