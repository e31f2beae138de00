"""Compiled (numba) kernels of the whole-body controller's per-tick arithmetic: the QP's reduction
and its task rows. Pure numpy + numba, no Drake.

Why compiled: the reduction's elimination step is a dozen small gathers and one 18 x 18 solve with
32 right-hand sides. In numpy that is a dozen calls and a LAPACK ``gesv``, each of which costs
microseconds of call overhead on these tiny matrices -- and several times its micro-benchmark cost
inside a simulation, whose contact solver evicts numpy's and LAPACK's code from the caches between
ticks (``np.linalg.solve`` alone: 14 us in a loop, 60 us a tick in ``stand``). A few compiled
functions with a few kilobytes of code do it all (the QP's assembly: about 117 -> 45 us a tick).

The compiled code is cached (:mod:`dcm_drake._numba`): the first process to import this
module compiles it (some kernels twice, see :func:`dcm_drake._numba.both_layouts`; the package's
kernels take about half a minute in all), later ones load it (a fraction of a second).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.types import boolean, float64, int64, void

from dcm_drake._array_table import TABLE, flags, idx, mask, mat, ten, vec
from dcm_drake._numba import BOOL_IN, IDX, MASK, MAT, MAT_IN, TEN, TEN_IN, VEC, VEC_IN, both_layouts
from dcm_drake.control.rigid_body import _frame_jacobian_and_bias_into, _point_jacobians_into


@numba.njit(both_layouts(boolean(MAT, MAT)), cache=True)
def lu_solve_in_place(K, B) -> bool:
    """Solves ``K X = B`` by LU with partial pivoting, overwriting ``K`` (by its factors) and ``B``
    (by ``X``). Returns False, leaving both half-done, if ``K`` is singular (a zero pivot)."""
    n, m = K.shape[0], B.shape[1]
    for k in range(n):
        pivot, largest = k, abs(K[k, k])
        for i in range(k + 1, n):
            if abs(K[i, k]) > largest:
                pivot, largest = i, abs(K[i, k])
        if largest == 0.0 or not np.isfinite(largest):
            return False
        if pivot != k:
            for j in range(n):
                K[k, j], K[pivot, j] = K[pivot, j], K[k, j]
            for j in range(m):
                B[k, j], B[pivot, j] = B[pivot, j], B[k, j]
        inverse = 1.0 / K[k, k]
        for i in range(k + 1, n):
            factor = K[i, k] * inverse
            if factor != 0.0:
                for j in range(k + 1, n):
                    K[i, j] -= factor * K[k, j]
                for j in range(m):
                    B[i, j] -= factor * B[k, j]
    # Back substitution row by row: each entry's subtractions in the same order (i ascending) as
    # an entry-by-entry sum would take them, but along contiguous rows of B (vectorised).
    for k in range(n - 1, -1, -1):
        for i in range(k + 1, n):
            factor = K[k, i]
            for j in range(m):
                B[k, j] -= factor * B[i, j]
        inverse = 1.0 / K[k, k]
        for j in range(m):
            B[k, j] *= inverse
    return True


@numba.njit(both_layouts(boolean(MAT_IN, VEC_IN, MAT_IN, MAT_IN, VEC_IN, IDX, IDX, IDX, IDX, IDX, MAT, MAT, MAT)),
            cache=True)
def eliminate_constrained(M, h, Jc, foot_J, foot_rhs, fb, foot_rows, u, o, f_index, K, RHS, T_ext) -> bool:
    """The rows ``u`` of ``T_ext = [T t]`` (``vdot = T z + t``, ``z = [f_stance, vdot_o]``) from the
    equality constraints, solved exactly (see :mod:`dcm_drake.control.qp`)::

        floating-base dynamics  M_b vdot + h_b = Jc_b^T f
        stance-foot no-slip     J_foot vdot = rhs_foot

    i.e. ``K [T_u t_u] = RHS`` with ``K = [M_b; J_foot]`` restricted to the columns ``u`` and
    ``RHS = [[Jc_b^T, -M_bo, -h_b], [0, -J_foot,o, rhs_foot]]``. ``fb``: floating-base velocity
    indices; ``foot_rows``: rows of ``foot_J`` of the stance feet; ``f_index``: rows of ``Jc`` of the
    stance points. ``K`` (nu x nu) and ``RHS`` (nu x nz + 1) are scratch space; the rows ``o`` of
    ``T_ext`` are left as they are (a constant identity block). Returns False if ``K`` is singular.
    """
    n_fb, nfs, no = fb.shape[0], f_index.shape[0], o.shape[0]
    nz = nfs + no
    for r in range(u.shape[0]):
        row_is_base = r < n_fb
        source = M[fb[r]] if row_is_base else foot_J[foot_rows[r - n_fb]]
        for j in range(u.shape[0]):
            K[r, j] = source[u[j]]
        for j in range(no):
            RHS[r, nfs + j] = -source[o[j]]
        if row_is_base:
            for j in range(nfs):
                RHS[r, j] = Jc[f_index[j], fb[r]]
            RHS[r, nz] = -h[fb[r]]
        else:
            for j in range(nfs):
                RHS[r, j] = 0.0
            RHS[r, nz] = foot_rhs[foot_rows[r - n_fb]]
    if not lu_solve_in_place(K, RHS):
        return False
    for r in range(u.shape[0]):
        for j in range(nz + 1):
            T_ext[u[r], j] = RHS[r, j]
    return True


@numba.njit(void(MAT_IN, VEC_IN, VEC_IN, MAT_IN, IDX, VEC_IN, VEC_IN, MAT, VEC), cache=True)
def acceleration_cost(task_J, task_w, task_rhs, H_vv_const, joints, posture_w, posture_rhs, H_vv, g_v):
    """The cost in the accelerations, ``1/2 vdot^T H_vv vdot + g_v^T vdot``, into ``H_vv``, ``g_v``:
    ``H_vv = const + sum_k w_k J_k^T J_k``, ``g_v = -sum_k w_k r_k J_k - w_post r_post`` (posture rows
    on the ``joints``). Rows of weight 0 (tasks switched off) are skipped."""
    nv = H_vv.shape[0]
    for i in range(nv):
        g_v[i] = 0.0
        for j in range(nv):
            H_vv[i, j] = H_vv_const[i, j]
    for k in range(task_J.shape[0]):
        w = task_w[k]
        if w == 0.0:
            continue
        row = task_J[k]
        for i in range(nv):
            wi = w * row[i]
            if wi != 0.0:
                g_v[i] -= wi * task_rhs[k]
                for j in range(nv):
                    H_vv[i, j] += wi * row[j]
    for j in range(joints.shape[0]):
        g_v[joints[j]] -= posture_w[j] * posture_rhs[j]


@numba.njit(both_layouts(void(MAT_IN, IDX, MAT_IN, IDX, IDX, int64, MAT)), cache=True)
def _times_T(A, rows, T_ext, u, o, nfs, out):
    """``out = A[rows] @ T_ext`` for ``T_ext``'s structure: dense rows ``u``, and rows ``o`` the unit
    vectors of the columns ``nfs + j`` (``vdot_o = z[nfs:]``)."""
    for i in range(rows.shape[0]):
        a = A[rows[i]]
        for c in range(out.shape[1]):
            out[i, c] = 0.0
        for r in range(u.shape[0]):
            factor = a[u[r]]
            if factor != 0.0:
                Tr = T_ext[u[r]]
                for c in range(out.shape[1]):
                    out[i, c] += factor * Tr[c]
        for j in range(o.shape[0]):
            out[i, nfs + j] += a[o[j]]


@numba.njit(both_layouts(void(MAT_IN, VEC_IN, MAT_IN, VEC_IN, MAT_IN, MAT_IN, IDX, IDX, IDX, IDX, MAT_IN, MAT_IN, VEC_IN,
                              MAT, MAT, MAT, VEC, MAT, VEC)), cache=True)
def reduced_problem(H_vv, g_v, M, h, Jc, T_ext, u, o, f_index, act_rows, H_const, force_gradient,
                    force_sum_des, W, MT, H, g, A_tau, tau_offset):
    """The QP in ``z`` from the cost and dynamics in ``vdot = T z + t``::

        H = T^T H_vv T + H_const,  g = T^T (H_vv t + g_v) + force_gradient F_des (on the forces)
        tau = A_tau z + tau_offset:  A_tau = M_a T - [J_a^T, 0],  tau_offset = M_a t + h_a

    (``a``: the actuated rows ``act_rows``; ``J_a^T``: the stance points' Jacobian columns of
    ``f_index``). ``W`` (nv x nz + 1) and ``MT`` (n_act x nz + 1) are scratch space."""
    nfs, nz = f_index.shape[0], H.shape[0]
    all_rows = np.arange(H_vv.shape[0])
    _times_T(H_vv, all_rows, T_ext, u, o, nfs, W)  # W = H_vv [T t]
    # [H g] = T^T W + [H_const 0], upper triangle (H is symmetric): each entry the sum over the
    # rows u in their order, then the rows o (unit rows of T), then H_const -- accumulated row r
    # by row r, so the inner loops run along contiguous rows of H and W (vectorised). Over the
    # rows u the whole rows are accumulated, lower triangle too (overwritten by the upper one
    # below): loops of one length vectorise better than the triangle's (0.8 of its time).
    for a in range(nz):
        g[a] = 0.0
        for c in range(nz):
            H[a, c] = 0.0
    for r in range(u.shape[0]):
        ur = u[r]
        for a in range(nz):
            t = T_ext[ur, a]
            for c in range(nz):
                H[a, c] += t * W[ur, c]
            g[a] += t * W[ur, nz]
    for a in range(nfs, nz):
        oa = o[a - nfs]
        for c in range(a, nz):
            H[a, c] += W[oa, c]
        g[a] += W[oa, nz]
    for a in range(nz):
        for c in range(a, nz):
            H[a, c] += H_const[a, c]
            H[c, a] = H[a, c]
    for a in range(nz):  # + T^T g_v
        value = 0.0
        for r in range(u.shape[0]):
            value += T_ext[u[r], a] * g_v[u[r]]
        if a >= nfs:
            value += g_v[o[a - nfs]]
        g[a] += value
    for a in range(nfs):
        for k in range(3):
            g[a] += force_gradient[a, k] * force_sum_des[k]
    _times_T(M, act_rows, T_ext, u, o, nfs, MT)
    for i in range(act_rows.shape[0]):
        for a in range(nz):
            A_tau[i, a] = MT[i, a]
        for a in range(nfs):
            A_tau[i, a] -= Jc[f_index[a], act_rows[i]]
        tau_offset[i] = MT[i, nz] + h[act_rows[i]]


@numba.njit(void(VEC_IN, VEC_IN, int64, IDX, IDX, VEC_IN, VEC_IN, float64, float64, VEC_IN, VEC_IN, VEC, VEC), cache=True)
def torque_and_limit_bounds(tau_offset, tau_limits, tau_start, z_limited, j_limited, q_joints, v_joints,
                            horizon, scale, limit_upper, limit_lower, bu, bl):
    """Bounds of the torque rows, ``-lim - tau_offset <= A_tau z <= lim - tau_offset`` (from row
    ``tau_start``), and of the limited joints' accelerations ``z[z_limited]``: ``vdot <= 2 (q_max - q
    - h v) / h^2`` and likewise below (``scale = 2 / h^2``; the lower bound never above the upper)."""
    for i in range(tau_offset.shape[0]):
        bu[tau_start + i] = tau_limits[i] - tau_offset[i]
        bl[tau_start + i] = -tau_limits[i] - tau_offset[i]
    for k in range(z_limited.shape[0]):
        j = j_limited[k]
        drift = (q_joints[j] + horizon * v_joints[j]) * scale
        upper = limit_upper[k] - drift
        bu[z_limited[k]] = upper
        bl[z_limited[k]] = min(limit_lower[k] - drift, upper)


@numba.njit(boolean(VEC_IN, MAT_IN, IDX, IDX, IDX, MAT_IN, VEC_IN, VEC, VEC, VEC, VEC), cache=True)
def recover_solution(z, T_ext, u, o, f_index, A_tau, tau_offset, forces, vdot, tau, force_sum) -> bool:
    """From the QP's solution ``z``: the contact forces (zero for the swinging feet) and their sum,
    ``vdot = T z + t`` and the torques ``A_tau z + tau_offset``. False if ``z`` or the torques are not
    finite."""
    nfs, nz = f_index.shape[0], z.shape[0]
    for a in range(nz):
        if not np.isfinite(z[a]):
            return False
    forces[:] = 0.0
    for a in range(nfs):
        forces[f_index[a]] = z[a]
    force_sum[:] = forces[0:3]
    for point in range(1, forces.shape[0] // 3):
        for k in range(3):
            force_sum[k] += forces[3 * point + k]
    for r in range(u.shape[0]):
        value = T_ext[u[r], nz]
        for a in range(nz):
            value += T_ext[u[r], a] * z[a]
        vdot[u[r]] = value
    for j in range(o.shape[0]):
        vdot[o[j]] = z[nfs + j]
    for i in range(tau_offset.shape[0]):
        value = tau_offset[i]
        for a in range(nz):
            value += A_tau[i, a] * z[a]
        if not np.isfinite(value):
            return False
        tau[i] = value
    return True


@numba.njit(boolean(MAT, int64), cache=True)
def _cholesky_in_place(A, n) -> bool:
    """The lower Cholesky factor of the leading ``n x n`` block of ``A`` into its lower triangle;
    False if that block is not (numerically) positive definite."""
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        A[j, j] = d
        for i in range(j + 1, n):
            value = A[i, j]
            for k in range(j):
                value -= A[i, k] * A[j, k]
            A[i, j] = value / d
    return True


@numba.njit(void(MAT_IN, VEC, int64), cache=True)
def _forward_in_place(L, b, n):
    """``b = L^-1 b`` for the lower triangle of the leading ``n x n`` block of ``L``."""
    for i in range(n):
        value = b[i]
        for k in range(i):
            value -= L[i, k] * b[k]
        b[i] = value / L[i, i]


@numba.njit(void(MAT_IN, VEC, int64), cache=True)
def _backward_in_place(L, b, n):
    """``b = L^-T b`` for the lower triangle of the leading ``n x n`` block of ``L``."""
    for i in range(n - 1, -1, -1):
        value = b[i]
        for k in range(i + 1, n):
            value -= L[k, i] * b[k]
        b[i] = value / L[i, i]


@numba.njit(boolean(MAT_IN, VEC_IN, MAT_IN, VEC_IN, VEC_IN, IDX, BOOL_IN,
                    float64, float64, VEC, MAT, MAT, MAT, VEC), cache=True)
def solve_on_active_set(H, g, A, bu, bl, active, at_upper, primal_tol, dual_tol, z, L, Y, S, lam) -> bool:
    """The QP ``min 1/2 z^T H z + g^T z`` s.t. ``bl <= C z <= bu`` (``C = [I; A]``: simple bounds on
    the first ``len(bu) - len(A)`` variables, then the rows of ``A``) solved on a given active set,
    if that set is optimal: the constraints ``active`` held at ``bu`` (``at_upper``) or ``bl``.

    With ``H = L L^T`` the KKT system ``H z + g + C_W^T lam = 0``, ``C_W z = b_W`` is solved by the
    range-space method (``Y = L^-1 C_W^T``: ``Y^T Y lam = -(b_W + Y^T L^-1 g)``, then
    ``z = -L^-T (L^-1 g + Y lam)``). Returns True, with the solution in ``z``, if every other
    constraint holds to ``primal_tol`` and every multiplier has its sign (>= -dual_tol at an upper
    bound, <= dual_tol at a lower one): then ``z`` is the QP's optimum, the point an active-set
    solver started from this set (DAQP's warm start) stops at without an iteration. False
    otherwise (or on a singular system): then the caller solves the QP in full.
    ``L`` (nz x nz), ``Y`` (nz x m), ``S`` (m x m) and ``lam`` (m) are scratch space; H is SPD.
    """
    nz, m = H.shape[0], active.shape[0]
    n_simple = bu.shape[0] - A.shape[0]
    for i in range(nz):
        for j in range(i + 1):
            L[i, j] = H[i, j]
    if not _cholesky_in_place(L, nz):
        return False
    for i in range(nz):  # z holds u = L^-1 g for now
        z[i] = g[i]
    _forward_in_place(L, z, nz)
    for a in range(m):  # (each column of Y in place: no array allocated)
        k, column = active[a], Y[:, a]
        for i in range(nz):
            column[i] = (1.0 if i == k else 0.0) if k < n_simple else A[k - n_simple, i]
        _forward_in_place(L, column, nz)
    for a in range(m):  # S = Y^T Y; lam = -(b_W + Y^T u)
        for b in range(a + 1):
            value = 0.0
            for i in range(nz):
                value += Y[i, a] * Y[i, b]
            S[a, b] = value
        value = bu[active[a]] if at_upper[a] else bl[active[a]]
        for i in range(nz):
            value += Y[i, a] * z[i]
        lam[a] = -value
    if not _cholesky_in_place(S, m):
        return False
    _forward_in_place(S, lam, m)  # lam = S^-T (S^-1 rhs)
    _backward_in_place(S, lam, m)
    for a in range(m):
        if (at_upper[a] and lam[a] < -dual_tol) or (not at_upper[a] and lam[a] > dual_tol):
            return False
    for i in range(nz):  # z = -L^-T (u + Y lam)
        value = z[i]
        for a in range(m):
            value += Y[i, a] * lam[a]
        z[i] = value
    _backward_in_place(L, z, nz)
    for i in range(nz):
        z[i] = -z[i]
    for k in range(bu.shape[0]):  # every constraint holds (the active ones exactly, to rounding)
        value = z[k] if k < n_simple else 0.0
        if k >= n_simple:
            row = A[k - n_simple]
            for i in range(nz):
                value += row[i] * z[i]
        if value > bu[k] + primal_tol or value < bl[k] - primal_tol:
            return False
    return True


#: The outcomes of :func:`reduced_qp_on_active_set`.
SINGULAR, NEEDS_SOLVER, SOLVED, NOT_FINITE = -1, 0, 1, 2


@numba.njit(int64(
    MAT_IN, VEC_IN, VEC_IN, MAT_IN, IDX, VEC_IN, VEC_IN, MAT, VEC,  # acceleration_cost
    MAT_IN, VEC_IN, MAT_IN, MAT_IN, VEC_IN, IDX, IDX, IDX, IDX, IDX, MAT, MAT, MAT,  # eliminate_constrained
    IDX, MAT_IN, MAT_IN, VEC_IN, MAT, MAT, MAT, VEC, MAT, VEC,  # reduced_problem
    VEC_IN, int64, IDX, IDX, VEC_IN, VEC_IN, float64, float64, VEC_IN, VEC_IN, VEC, VEC,  # torque_and_limit_bounds
    boolean, MAT_IN, IDX, BOOL_IN, float64, float64, VEC, MAT, MAT, MAT, VEC,  # solve_on_active_set
    VEC, VEC, VEC, VEC), cache=True)  # recover_solution
def reduced_qp_on_active_set(task_J, task_w, task_rhs, H_vv_const, joints, posture_w, posture_rhs, H_vv, g_v,
                             M, h, Jc, foot_J, foot_rhs, fb, foot_rows, u, o, f_index, K, RHS, T_ext,
                             act_rows, H_const, force_gradient, force_sum_des, W, MT, H, g, A_tau, tau_offset,
                             tau_limits, tau_start, z_limited, j_limited, q_joints, v_joints, horizon, scale,
                             limit_upper, limit_lower, bu, bl,
                             try_active_set, A, active, at_upper, primal_tol, dual_tol, z, L, Y, S, lam,
                             forces, vdot, tau, force_sum) -> int:
    """A tick's QP in one call (the Python between the steps, and their dispatch, cost more than some
    of them in a 1 kHz loop): :func:`acceleration_cost`, :func:`eliminate_constrained`,
    :func:`reduced_problem` and :func:`torque_and_limit_bounds` assemble it (arguments in that
    order); then, if ``try_active_set``, :func:`solve_on_active_set` on the last ``active`` set
    (``Y``, ``S``, ``lam`` of at least its size) and :func:`recover_solution`. Returns ``SINGULAR``
    (the elimination's ``K`` is), ``NEEDS_SOLVER`` (assembled; the last active set is not optimal
    now, or was not tried), ``SOLVED`` (``forces``, ``vdot``, ``tau``, ``force_sum`` hold the
    solution) or ``NOT_FINITE`` (solved, but not finite)."""
    acceleration_cost(task_J, task_w, task_rhs, H_vv_const, joints, posture_w, posture_rhs, H_vv, g_v)
    if not eliminate_constrained(M, h, Jc, foot_J, foot_rhs, fb, foot_rows, u, o, f_index, K, RHS, T_ext):
        return SINGULAR
    reduced_problem(H_vv, g_v, M, h, Jc, T_ext, u, o, f_index, act_rows, H_const, force_gradient, force_sum_des,
                    W, MT, H, g, A_tau, tau_offset)
    torque_and_limit_bounds(tau_offset, tau_limits, tau_start, z_limited, j_limited, q_joints, v_joints, horizon,
                            scale, limit_upper, limit_lower, bu, bl)
    m = active.shape[0]
    if not try_active_set or m > z.shape[0]:
        return NEEDS_SOLVER
    if not solve_on_active_set(H, g, A, bu, bl, active, at_upper, primal_tol, dual_tol, z, L, Y[:, :m], S[:m, :m],
                               lam[:m]):
        return NEEDS_SOLVER
    if not recover_solution(z, T_ext, u, o, f_index, A_tau, tau_offset, forces, vdot, tau, force_sum):
        return NOT_FINITE
    return SOLVED


#: The arrays of :func:`reduced_qp_from_table`'s table, in :func:`reduced_qp_on_active_set`'s order
#: (its scalar arguments left out).
QP_TABLE_ARRAYS = (
    "task_J", "task_w", "task_rhs", "H_vv_const", "joints", "posture_w", "posture_rhs", "H_vv", "g_v",
    "M", "h", "Jc", "foot_J", "foot_rhs", "fb", "foot_rows", "u", "o", "f_index", "K", "RHS", "T_ext",
    "act_rows", "H_const", "force_gradient", "force_sum_des", "W", "MT", "H", "g", "A_tau", "tau_offset",
    "tau_limits", "z_limited", "j_limited", "q_joints", "v_joints", "limit_upper", "limit_lower", "bu", "bl",
    "A", "active", "at_upper", "z", "L", "Y", "S", "lam",
    "forces", "vdot", "tau", "force_sum",
)


@numba.njit(int64(TABLE, int64, float64, float64, boolean, float64, float64), cache=True)
def reduced_qp_from_table(t, tau_start, horizon, scale, try_active_set, primal_tol, dual_tol) -> int:
    """:func:`reduced_qp_on_active_set` on the arrays of an :class:`~dcm_drake._array_table.ArrayTable`
    ``t`` (rows ``QP_TABLE_ARRAYS``) and these scalars: one array argument in place of 53 (why:
    :mod:`dcm_drake._array_table`)."""
    return reduced_qp_on_active_set(
        mat(t, 0), vec(t, 1), vec(t, 2), mat(t, 3), idx(t, 4), vec(t, 5), vec(t, 6), mat(t, 7), vec(t, 8),
        mat(t, 9), vec(t, 10), mat(t, 11), mat(t, 12), vec(t, 13), idx(t, 14), idx(t, 15), idx(t, 16), idx(t, 17),
        idx(t, 18), mat(t, 19), mat(t, 20), mat(t, 21),
        idx(t, 22), mat(t, 23), mat(t, 24), vec(t, 25), mat(t, 26), mat(t, 27), mat(t, 28), vec(t, 29), mat(t, 30),
        vec(t, 31),
        vec(t, 32), tau_start, idx(t, 33), idx(t, 34), vec(t, 35), vec(t, 36), horizon, scale, vec(t, 37),
        vec(t, 38), vec(t, 39), vec(t, 40),
        try_active_set, mat(t, 41), idx(t, 42), flags(t, 43), primal_tol, dual_tol, vec(t, 44), mat(t, 45),
        mat(t, 46), mat(t, 47), vec(t, 48),
        vec(t, 49), vec(t, 50), vec(t, 51), vec(t, 52))


@numba.njit(cache=True)
def all_finite(*arrays) -> bool:
    """True if no element of any of the (1-D) arrays is NaN or infinite."""
    for array in arrays:
        for value in array:
            if not np.isfinite(value):
                return False
    return True


# ---------------------------------------------------------------------------------------------
# Task-space helpers (compiled for the same reason: each runs several times a tick on 3 x 3s).

# (The tick's kernels write into scratch arrays their callers pass: a numba array allocated per call
# costs about 0.1-0.2 us, a tenth of some of these kernels; the functions returning new arrays are
# for other callers.)

@numba.njit(void(MAT_IN, MAT_IN, MAT), cache=True)
def _mat3_into(A, B, C):
    """C = A B of 3 x 3 matrices (numba's @ on matrices needs SciPy's BLAS)."""
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@numba.njit(MAT(MAT_IN, MAT_IN), cache=True)
def _mat3(A, B):
    """A B of 3 x 3 matrices, a new array."""
    C = np.empty((3, 3))
    _mat3_into(A, B, C)
    return C


@numba.njit(void(MAT_IN, VEC), cache=True)
def _rotation_log_into(R, out):
    """:func:`rotation_log` into ``out``."""
    vx, vy, vz = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    angle = math.acos(min(max(0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0), -1.0), 1.0))
    if angle < 1e-6:
        out[0], out[1], out[2] = 0.5 * vx, 0.5 * vy, 0.5 * vz
        return
    if math.pi - angle < 1e-4:
        # Near pi: the axis from the symmetric part (the skew part vanishes there).
        k = 0
        for i in range(1, 3):
            if R[i, i] > R[k, k]:
                k = i
        scale = 1.0 / math.sqrt(max(0.5 * (R[k, k] + 1.0), 1e-300))
        for i in range(3):
            out[i] = 0.5 * (R[k, i] + (1.0 if i == k else 0.0)) * scale
        if vx * out[0] + vy * out[1] + vz * out[2] < 0:
            for i in range(3):
                out[i] = -out[i]
        norm = math.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2)
        for i in range(3):
            out[i] = angle * out[i] / norm
        return
    scale = angle / (2.0 * math.sin(angle))
    out[0], out[1], out[2] = scale * vx, scale * vy, scale * vz


@numba.njit(VEC(MAT_IN), cache=True)
def rotation_log(R) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of the rotation matrix R."""
    out = np.empty(3)
    _rotation_log_into(R, out)
    return out


@numba.njit(void(MAT_IN, VEC_IN, MAT_IN, float64, float64, MAT, VEC), cache=True)
def _orientation_pd_into(R, w, R_des, kp, kd, error, out):
    """:func:`orientation_pd` into ``out`` (``error``: 3 x 3 scratch, left holding ``R_des R^T``)."""
    _mat3_into(R_des, R.T, error)
    _rotation_log_into(error, out)
    for r in range(3):
        out[r] = kp * out[r] - kd * w[r]


@numba.njit(VEC(MAT_IN, VEC_IN, MAT_IN, float64, float64), cache=True)
def orientation_pd(R, w, R_des, kp, kd) -> np.ndarray:
    """Desired angular acceleration (world) [rad/s^2]: ``kp log(R_des R^T) - kd w``."""
    out = np.empty(3)
    _orientation_pd_into(R, w, R_des, kp, kd, np.empty((3, 3)), out)
    return out


# ---------------------------------------------------------------------------------------------
# The controller's task rows (dcm_drake.systems.whole_body_controller), from the model's
# Jacobians (dcm_drake.control.rigid_body).

@numba.njit(void(MAT_IN, VEC_IN, VEC), cache=True)
def _spatial_velocity_into(J, v, V):
    for r in range(6):
        V[r] = 0.0
        for j in range(v.shape[0]):
            V[r] += J[r, j] * v[j]


@numba.njit(void(MAT_IN, BOOL_IN, MAT_IN, VEC_IN, VEC_IN, MAT_IN, MAT_IN, float64, float64, MAT, VEC, TEN),
            cache=True)
def _orientation_rows_into(S, support, R_WB, V, A_bias, R_BF, R_des, kp, kd, J_rows, rhs_rows, mats):
    """:func:`orientation_rows` with ``mats`` (2, 3, 3) scratch."""
    for j in range(S.shape[0]):
        for r in range(3):
            J_rows[r, j] = S[j, r] if support[j] else 0.0
    _mat3_into(R_WB, R_BF, mats[0])
    _orientation_pd_into(mats[0], V[0:3], R_des, kp, kd, mats[1], rhs_rows)
    for r in range(3):
        rhs_rows[r] -= A_bias[r]


@numba.njit(void(MAT_IN, BOOL_IN, MAT_IN, VEC_IN, VEC_IN, MAT_IN, MAT_IN, float64,
                 float64, MAT, VEC), cache=True)
def orientation_rows(S, support, R_WB, V, A_bias, R_BF, R_des, kp, kd, J_rows, rhs_rows):
    """A frame's orientation task rows ``J_w vdot = alpha_des - Jdot_w v``: its angular Jacobian (the
    angular parts ``S[j, :3]`` of the motion axes of the velocities ``support`` on its body's path)
    into ``J_rows``, and the PD :func:`orientation_pd` of its rotation ``R_WB R_BF`` towards ``R_des``
    less its bias ``A_bias[:3]`` into ``rhs_rows``; ``V``: its body's spatial velocity (the angular
    velocity first). See :mod:`dcm_drake.control.rigid_body`."""
    _orientation_rows_into(S, support, R_WB, V, A_bias, R_BF, R_des, kp, kd, J_rows, rhs_rows, np.empty((2, 3, 3)))


@numba.njit(void(MAT_IN, VEC_IN, VEC_IN, float64, MAT, VEC), cache=True)
def stance_foot_rows(J, bias, v, kd, foot_J_rows, foot_rhs_rows):
    """A stance sole's no-slip rows ``J vdot = -kd J v - Jdot v``: ``J`` (its spatial Jacobian,
    [angular; linear]) into ``foot_J_rows``, the right-hand side into ``foot_rhs_rows``."""
    _spatial_velocity_into(J, v, foot_rhs_rows)  # (its velocity J v first)
    foot_J_rows[:, :] = J
    for r in range(6):
        foot_rhs_rows[r] = -kd * foot_rhs_rows[r] - bias[r]


@numba.njit(void(MAT_IN, VEC_IN, VEC_IN, VEC_IN, MAT_IN, VEC_IN, MAT_IN, float64, float64, float64, float64, MAT, MAT,
                 VEC, VEC, MAT), cache=True)
def _swing_foot_rows_into(J, bias, v, p_W, R_W, ref, R_level, kp, kd, rot_kp, rot_kd, foot_J_rows, task_J_rows,
                          task_rhs_rows, V, error):
    """:func:`swing_foot_rows` with scratch ``V`` (6) and ``error`` (3 x 3)."""
    _spatial_velocity_into(J, v, V)
    foot_J_rows[:, :] = J
    task_J_rows[:, :] = J
    _orientation_pd_into(R_W, V[:3], R_level, rot_kp, rot_kd, error, task_rhs_rows[0:3])
    for r in range(3):
        task_rhs_rows[r] -= bias[r]
        a_lin = ref[6 + r] + kp * (ref[r] - p_W[r]) + kd * (ref[3 + r] - V[3 + r])
        task_rhs_rows[3 + r] = a_lin - bias[3 + r]


@numba.njit(void(MAT_IN, VEC_IN, VEC_IN, VEC_IN, MAT_IN, VEC_IN, MAT_IN, float64, float64, float64, float64, MAT, MAT, VEC), cache=True)
def swing_foot_rows(J, bias, v, p_W, R_W, ref, R_level, kp, kd, rot_kp, rot_kd, foot_J_rows, task_J_rows,
                    task_rhs_rows):
    """A swinging sole's task rows ``J vdot = a_des - Jdot v``: the PD + feed-forward of its reference
    ``ref = [p, v, a, yaw]`` (position) and of ``R_level`` (orientation) at its pose ``(p_W, R_W)``."""
    _swing_foot_rows_into(J, bias, v, p_W, R_W, ref, R_level, kp, kd, rot_kp, rot_kd, foot_J_rows, task_J_rows,
                          task_rhs_rows, np.empty(6), np.empty((3, 3)))


@numba.njit(void(MAT_IN, TEN_IN, MAT_IN, MAT_IN, MAT_IN, MASK, IDX, TEN_IN, MAT_IN, MAT_IN, IDX, MAT_IN, IDX, IDX,
                 TEN_IN, MAT_IN, BOOL_IN, VEC_IN, TEN_IN, VEC_IN, VEC_IN, int64, MAT, MAT, VEC, MAT, VEC, VEC,
                 MAT, MAT, TEN),
            cache=True)
def task_rows(S, R, p, V, A_bias, supports, orientation_rows_of, R_BF, orientation_gains, R_des, foot_rows,
              corners, corner_start, sole_rows, sole_R_BF, sole_p_BF, contact, foot_refs, R_level, gains, v,
              feet_row0, Jc, foot_J, foot_rhs, task_J, task_rhs, task_w, frame_J, vectors, mats):
    """Every task row of a tick from the evaluated rigid-body tree (``S``, ``R``, ``p``, ``V``,
    ``A_bias``, ``supports``: :class:`~dcm_drake.control.rigid_body.TreeState` and its tree):

    * the orientation rows (:func:`orientation_rows`) of the frames on the tree rows
      ``orientation_rows_of`` (rotations ``R_BF`` in their bodies, ``orientation_gains`` (kp, kd)
      each) towards ``R_des``, three task rows each from row 0;
    * per foot ``i``: the contact points' Jacobians (``corners[:, corner_start[i]:corner_start[i+1]]``
      on tree row ``foot_rows[i]``) into ``Jc``; its sole's (tree row ``sole_rows[i]``, pose
      ``sole_R_BF[i]``, ``sole_p_BF[i]`` in that body) no-slip rows when in ``contact`` (task weight
      0), else its swing rows towards ``foot_refs[10 i:10 i + 10]`` and the level sole
      ``R_level[i]`` (task rows from ``feet_row0 + 6 i``, weight ``gains[5]``);
      ``gains = [stance_kd, swing_kp, swing_kd, swing_rot_kp, swing_rot_kd, swing_weight]``.

    Scratch: ``frame_J`` (6, nv), ``vectors`` (4, 6), ``mats`` (3, 3, 3).
    """
    for k in range(orientation_rows_of.shape[0]):
        row = orientation_rows_of[k]
        _orientation_rows_into(S, supports[row], R[row], V[row], A_bias[row], R_BF[k], R_des, orientation_gains[k, 0],
                               orientation_gains[k, 1], task_J[3 * k:3 * k + 3], task_rhs[3 * k:3 * k + 3], mats[0:2])
    J, bias, p_sole, V_sole, point = frame_J, vectors[0], vectors[1, 0:3], vectors[2], vectors[3, 0:3]
    for i in range(foot_rows.shape[0]):
        a, b, row = corner_start[i], corner_start[i + 1], foot_rows[i]
        _point_jacobians_into(S, supports[row], R[row], p[row], corners[:, a:b], Jc[3 * a:3 * b], point)
        sole = sole_rows[i]
        _frame_jacobian_and_bias_into(S, supports[sole], R[sole], p[sole], V[sole], A_bias[sole], sole_p_BF[i], J,
                                      bias, p_sole, point)
        r0, t0 = 6 * i, feet_row0 + 6 * i
        if contact[i]:
            stance_foot_rows(J, bias, v, gains[0], foot_J[r0:r0 + 6], foot_rhs[r0:r0 + 6])
            task_w[t0:t0 + 6] = 0.0
        else:
            _mat3_into(R[sole], sole_R_BF[i], mats[2])
            _swing_foot_rows_into(J, bias, v, p_sole, mats[2], foot_refs[10 * i:10 * i + 10], R_level[i], gains[1],
                                  gains[2], gains[3], gains[4], foot_J[r0:r0 + 6], task_J[t0:t0 + 6],
                                  task_rhs[t0:t0 + 6], V_sole, mats[0])
            task_w[t0:t0 + 6] = gains[5]


@numba.njit(void(VEC_IN, IDX, IDX, VEC_IN, float64, float64, VEC, VEC, VEC), cache=True)
def posture_rows(x, q_index, v_index, q_nominal, kp, kd, q_joints, v_joints, rhs):
    """The joints' positions and velocities from the state ``x`` (into ``q_joints``, ``v_joints``) and
    their posture targets ``kp (q_nominal - q) - kd v`` (into ``rhs``)."""
    for j in range(q_index.shape[0]):
        q, qd = x[q_index[j]], x[v_index[j]]
        q_joints[j], v_joints[j] = q, qd
        rhs[j] = kp * (q_nominal[j] - q) - kd * qd


@numba.njit(void(VEC_IN, VEC_IN, VEC_IN, float64, VEC_IN, VEC), cache=True)
def desired_force_sum(com, vrp_cmd, perturbation, force_gain, weight_force, force):
    """The desired contact-force sum ``F_des = (m / b^2)(x - vrp_cmd) - m g_vec - F_hat`` into
    ``force`` (``force_gain`` is m / b^2, ``weight_force`` -m g_vec): what
    :func:`~dcm_drake.method.observer.compensated_contact_force` gives, operation for operation."""
    for k in range(3):
        force[k] = force_gain * (com[k] - vrp_cmd[k]) + weight_force[k] - perturbation[k]


@numba.njit(void(VEC_IN, VEC_IN, VEC_IN, int64, VEC_IN, VEC_IN, VEC_IN, float64, VEC_IN, VEC, VEC), cache=True)
def bias_and_force_sum(damping, v, model_h, base_row, perturbation, com, vrp_cmd, force_gain, weight_force, h, force):
    """The dynamics' ``h = C v - tau_g + D v`` less the perturbation ``F_hat`` on the floating base's
    linear rows from ``base_row`` on (into ``h``), and :func:`desired_force_sum` (into ``force``)."""
    for i in range(h.shape[0]):
        h[i] = damping[i] * v[i] + model_h[i]
    for k in range(3):
        h[base_row + k] -= perturbation[k]
    desired_force_sum(com, vrp_cmd, perturbation, force_gain, weight_force, force)


#: The arrays of :func:`controller_rows_from_table`'s table: those of :func:`bias_and_force_sum`,
#: :func:`task_rows` and :func:`posture_rows` in their order (the state's, the ports' and the
#: scalars left out).
CONTROLLER_ROWS_TABLE_ARRAYS = (
    "damping", "model_h", "com", "weight_force", "h", "force",
    "S", "R", "p", "V", "A_bias", "supports", "orientation_rows_of", "R_BF", "orientation_gains", "R_des",
    "foot_rows", "corners", "corner_start", "sole_rows", "sole_R_BF", "sole_p_BF", "R_level", "gains", "Jc",
    "foot_J", "foot_rhs", "task_J", "task_rhs", "task_w", "frame_J", "vectors", "mats",
    "q_index", "v_index", "q_nominal", "q_joints", "v_joints", "posture_rhs",
)


@numba.njit(void(TABLE, VEC_IN, BOOL_IN, VEC_IN, VEC_IN, VEC_IN, int64, int64, int64, float64, float64, float64),
            cache=True)
def controller_rows_from_table(t, x, contact, foot_refs, perturbation, vrp_cmd, nq, base_row, feet_row0, force_gain,
                               posture_kp, posture_kd):
    """A tick's :func:`bias_and_force_sum`, :func:`task_rows` and :func:`posture_rows` at the state
    ``x`` (velocities from ``nq`` on), on the arrays of an :class:`~dcm_drake._array_table.ArrayTable`
    ``t`` (rows ``CONTROLLER_ROWS_TABLE_ARRAYS``): one call with one table in place of three calls
    with 45 arrays (why: :mod:`dcm_drake._array_table`)."""
    v = x[nq:]
    bias_and_force_sum(vec(t, 0), v, vec(t, 1), base_row, perturbation, vec(t, 2), vrp_cmd, force_gain, vec(t, 3),
                       vec(t, 4), vec(t, 5))
    task_rows(mat(t, 6), ten(t, 7), mat(t, 8), mat(t, 9), mat(t, 10), mask(t, 11), idx(t, 12), ten(t, 13), mat(t, 14),
              mat(t, 15), idx(t, 16), mat(t, 17), idx(t, 18), idx(t, 19), ten(t, 20), mat(t, 21), contact, foot_refs,
              ten(t, 22), vec(t, 23), v, feet_row0, mat(t, 24), mat(t, 25), vec(t, 26), mat(t, 27), vec(t, 28),
              vec(t, 29), mat(t, 30), mat(t, 31), ten(t, 32))
    posture_rows(x, idx(t, 33), idx(t, 34), vec(t, 35), posture_kp, posture_kd, vec(t, 36), vec(t, 37), vec(t, 38))
