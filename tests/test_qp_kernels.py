"""The whole-body QP's compiled kernels (dcm_drake.control.kernels) against numpy's own algebra."""

import daqp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix

from dcm_drake.control import kernels
from dcm_drake.control.rigid_body import quaternion_rotation


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 20), m=st.integers(1, 8), seed=st.integers(0, 2**31 - 1))
def test_lu_solve_matches_numpy(n, m, seed):
    rng = np.random.default_rng(seed)
    K, B = rng.standard_normal((n, n)) + 0.5 * n * np.eye(n), rng.standard_normal((n, m))
    expected = np.linalg.solve(K, B)
    X = B.copy()
    assert kernels.lu_solve_in_place(K.copy(), X)
    np.testing.assert_allclose(X, expected, rtol=1e-10, atol=1e-10)


def test_lu_solve_needs_pivoting_and_reports_singular():
    K = np.array([[0.0, 1.0], [1.0, 0.0]])  # a zero first pivot: only row exchanges solve it
    B = np.array([[2.0], [3.0]])
    assert kernels.lu_solve_in_place(K.copy(), B)
    np.testing.assert_allclose(B.ravel(), [3.0, 2.0])
    assert not kernels.lu_solve_in_place(np.ones((2, 2)), np.ones((2, 1)))
    assert not kernels.lu_solve_in_place(np.array([[np.nan, 0.0], [0.0, 1.0]]), np.ones((2, 1)))


def _problem(seed, nv=12, n_fb=3, n_stance_rows=3, n_points=2):
    """A random reduction: ``u`` the constrained velocities, ``o`` the free ones."""
    rng = np.random.default_rng(seed)
    u = np.sort(rng.choice(nv, n_fb + n_stance_rows, replace=False))
    o = np.setdiff1d(np.arange(nv), u)
    A = rng.standard_normal((nv, nv))
    return dict(
        rng=rng, nv=nv, u=u, o=o, fb=u[:n_fb].copy(),
        M=A @ A.T + nv * np.eye(nv), h=rng.standard_normal(nv),
        Jc=rng.standard_normal((3 * n_points, nv)), foot_J=rng.standard_normal((n_stance_rows + 2, nv)),
        foot_rhs=rng.standard_normal(n_stance_rows + 2), foot_rows=np.arange(1, n_stance_rows + 1),
        f_index=np.arange(3 * n_points),
    )


@pytest.mark.parametrize("seed", range(5))
def test_elimination_satisfies_the_equalities(seed):
    """vdot = T z + t meets the floating-base dynamics and the foot rows for any z."""
    p = _problem(seed)
    u, o, nfs = p["u"], p["o"], len(p["f_index"])
    nz = nfs + len(o)
    T_ext = np.zeros((p["nv"], nz + 1))
    T_ext[o, nfs:nz] = np.eye(len(o))
    K, rhs = np.zeros((len(u), len(u))), np.zeros((len(u), nz + 1))
    assert kernels.eliminate_constrained(p["M"], p["h"], p["Jc"], p["foot_J"], p["foot_rhs"], p["fb"],
                                         p["foot_rows"], u, o, p["f_index"], K, rhs, T_ext)
    z = p["rng"].standard_normal(nz)
    vdot, f = T_ext[:, :nz] @ z + T_ext[:, nz], z[:nfs]
    fb, rows = p["fb"], p["foot_rows"]
    np.testing.assert_allclose(p["M"][fb] @ vdot + p["h"][fb], p["Jc"][:, fb].T @ f, atol=1e-9)
    np.testing.assert_allclose(p["foot_J"][rows] @ vdot, p["foot_rhs"][rows], atol=1e-9)
    np.testing.assert_array_equal(vdot[o], z[nfs:])


@pytest.mark.parametrize("seed", range(5))
def test_reduced_problem_is_the_substituted_cost(seed):
    p = _problem(seed)
    rng, nv, u, o, nfs = p["rng"], p["nv"], p["u"], p["o"], len(p["f_index"])
    nz, n_task = nfs + len(o), 7
    task_J, task_w, task_rhs = rng.standard_normal((n_task, nv)), rng.uniform(0, 2, n_task), rng.standard_normal(n_task)
    task_w[2] = 0.0  # a switched-off row
    joints = np.arange(2, nv)
    posture_w, posture_rhs = rng.uniform(0, 1, len(joints)), rng.standard_normal(len(joints))
    H_vv_const = 1e-3 * np.eye(nv)
    H_vv, g_v = np.zeros((nv, nv)), np.zeros(nv)
    kernels.acceleration_cost(task_J, task_w, task_rhs, H_vv_const, joints, posture_w, posture_rhs, H_vv, g_v)
    W = np.diag(task_w)
    expected_g_v = -task_J.T @ W @ task_rhs
    expected_g_v[joints] -= posture_w * posture_rhs
    np.testing.assert_allclose(H_vv, H_vv_const + task_J.T @ W @ task_J, atol=1e-12)
    np.testing.assert_allclose(g_v, expected_g_v, atol=1e-12)

    T_ext = np.zeros((nv, nz + 1))
    T_ext[u] = rng.standard_normal((len(u), nz + 1))
    T_ext[o, nfs:nz] = np.eye(len(o))
    act = np.array([5, 3, 8, 9])
    H_const, gradient, F_des = rng.standard_normal((nz, nz)), rng.standard_normal((nfs, 3)), rng.standard_normal(3)
    H_const = H_const + H_const.T
    H, g = np.zeros((nz, nz)), np.zeros(nz)
    A_tau, tau_offset = np.zeros((len(act), nz)), np.zeros(len(act))
    kernels.reduced_problem(H_vv, g_v, p["M"], p["h"], p["Jc"], T_ext, u, o, p["f_index"], act, H_const,
                            gradient, F_des, np.zeros((nv, nz + 1)), np.zeros((len(act), nz + 1)), H, g,
                            A_tau, tau_offset)
    T, t = T_ext[:, :nz], T_ext[:, nz]
    np.testing.assert_allclose(H, T.T @ H_vv @ T + H_const, atol=1e-9)
    expected_g = T.T @ (H_vv @ t + g_v)
    expected_g[:nfs] += gradient @ F_des
    np.testing.assert_allclose(g, expected_g, atol=1e-9)
    expected_A = p["M"][act] @ T
    expected_A[:, :nfs] -= p["Jc"][p["f_index"]][:, act].T
    np.testing.assert_allclose(A_tau, expected_A, atol=1e-9)
    np.testing.assert_allclose(tau_offset, p["M"][act] @ t + p["h"][act], atol=1e-9)

    z = rng.standard_normal(nz)
    forces, vdot, tau, force_sum = np.zeros(3 * nfs), np.zeros(nv), np.zeros(len(act)), np.zeros(3)
    assert kernels.recover_solution(z, T_ext, u, o, p["f_index"], A_tau, tau_offset, forces, vdot, tau, force_sum)
    np.testing.assert_allclose(vdot, T @ z + t, atol=1e-12)
    np.testing.assert_allclose(tau, A_tau @ z + tau_offset, atol=1e-12)
    np.testing.assert_array_equal(forces[p["f_index"]], z[:nfs])
    np.testing.assert_array_equal(force_sum, forces.reshape(-1, 3).sum(axis=0))
    z[0] = np.nan
    assert not kernels.recover_solution(z, T_ext, u, o, p["f_index"], A_tau, tau_offset, forces, vdot, tau,
                                        force_sum)


def test_torque_and_limit_bounds():
    bu, bl = np.full(6, np.inf), np.full(6, -np.inf)
    kernels.torque_and_limit_bounds(np.array([1.0, -2.0]), np.array([10.0, 5.0]), 4, np.array([1]), np.array([0]),
                                    np.array([0.3]), np.array([2.0]), 0.05, 800.0, np.array([400.0]),
                                    np.array([-400.0]), bu, bl)
    np.testing.assert_allclose(bu[4:], [9.0, 7.0])
    np.testing.assert_allclose(bl[4:], [-11.0, -3.0])
    drift = (0.3 + 0.05 * 2.0) * 800.0
    assert bu[1] == pytest.approx(400.0 - drift) and bl[1] == pytest.approx(min(-400.0 - drift, 400.0 - drift))


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1))
def test_quaternion_rotation_is_drakes(q):
    q = np.asarray(q)
    expected = RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix()
    np.testing.assert_allclose(quaternion_rotation(q), expected, atol=1e-12)


def test_all_finite():
    assert kernels.all_finite(np.zeros(3), np.ones(5))
    assert not kernels.all_finite(np.zeros(3), np.array([1.0, np.inf]))
    assert not kernels.all_finite(np.array([np.nan]), np.ones(2))


def test_foot_and_posture_rows_are_the_pd_laws():
    rng = np.random.default_rng(7)
    nv = 9
    J, bias, v = rng.standard_normal((6, nv)), rng.standard_normal(6), rng.standard_normal(nv)
    foot_J, foot_rhs = np.zeros((6, nv)), np.zeros(6)
    kernels.stance_foot_rows(J, bias, v, 10.0, foot_J, foot_rhs)
    np.testing.assert_array_equal(foot_J, J)
    np.testing.assert_allclose(foot_rhs, -10.0 * J @ v - bias, atol=1e-12)

    p_W, ref = rng.standard_normal(3), rng.standard_normal(10)
    R_W, R_level = RotationMatrix.MakeZRotation(0.3).matrix(), RotationMatrix.MakeZRotation(0.5).matrix()
    task_J, task_rhs = np.zeros((6, nv)), np.zeros(6)
    kernels.swing_foot_rows(J, bias, v, p_W, R_W, ref, R_level, 400.0, 40.0, 300.0, 30.0, foot_J, task_J, task_rhs)
    V = J @ v
    np.testing.assert_array_equal(task_J, J)
    np.testing.assert_allclose(task_rhs[:3], 300.0 * np.array([0, 0, 0.2]) - 30.0 * V[:3] - bias[:3], atol=1e-12)
    np.testing.assert_allclose(task_rhs[3:], ref[6:9] + 400.0 * (ref[:3] - p_W) + 40.0 * (ref[3:6] - V[3:]) - bias[3:],
                               atol=1e-12)

    x = rng.standard_normal(20)
    q_index, v_index, q_nominal = np.array([3, 5, 7]), np.array([12, 14, 16]), rng.standard_normal(3)
    q, qd, rhs = np.zeros(3), np.zeros(3), np.zeros(3)
    kernels.posture_rows(x, q_index, v_index, q_nominal, 50.0, 14.0, q, qd, rhs)
    np.testing.assert_array_equal(q, x[q_index])
    np.testing.assert_array_equal(qd, x[v_index])
    np.testing.assert_allclose(rhs, 50.0 * (q_nominal - x[q_index]) - 14.0 * x[v_index], atol=1e-12)


def _random_qp(rng, nz=12, n_simple=6, n_rows=10):
    """A strictly convex QP with simple bounds on the first variables and general rows, whose
    unconstrained optimum lies outside the bounds (so some constraints are active)."""
    B = rng.standard_normal((nz, nz))
    H = B @ B.T + 0.5 * np.eye(nz)
    g = 5.0 * rng.standard_normal(nz)
    A = rng.standard_normal((n_rows, nz))
    bu = np.r_[rng.uniform(0.1, 1.0, n_simple), rng.uniform(0.1, 2.0, n_rows)]
    bl = np.r_[-rng.uniform(0.1, 1.0, n_simple), np.full(n_rows, -1e30)]
    return H, g, A, bu, bl


def _on_active_set(H, g, A, bu, bl, active, at_upper):
    nz, m = len(g), len(active)
    z, L, Y, S, lam = np.zeros(nz), np.zeros((nz, nz)), np.zeros((nz, m)), np.zeros((m, m)), np.zeros(m)
    ok = kernels.solve_on_active_set(H, g, A, bu, bl, np.asarray(active, dtype=np.int64),
                                     np.asarray(at_upper, dtype=bool), 1e-6, 1e-12, z, L, Y, S, lam)
    return ok, z


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_solve_on_active_set_is_daqps_optimum(seed):
    """On DAQP's own active set the KKT solve accepts and returns DAQP's optimum; one active
    constraint dropped, it refuses (the dropped constraint is violated) or, if it accepts, its
    point is the same optimum (a constraint active with a zero multiplier)."""
    H, g, A, bu, bl = _random_qp(np.random.default_rng(seed))
    z_daqp, _, flag, info = daqp.solve(H, g, A, bu, bl, np.zeros(len(bu), dtype=np.int32))
    assert flag == 1
    active = np.flatnonzero(info["lam"])
    ok, z = _on_active_set(H, g, A, bu, bl, active, info["lam"][active] > 0)
    assert ok
    np.testing.assert_allclose(z, z_daqp, atol=1e-7)
    if len(active):
        ok, z = _on_active_set(H, g, A, bu, bl, active[1:], info["lam"][active[1:]] > 0)
        assert not ok or np.allclose(z, z_daqp, atol=1e-6)


def test_solve_on_active_set_refuses_wrong_signs_and_singular_sets():
    rng = np.random.default_rng(4)
    H, g, A, bu, bl = _random_qp(rng)
    _, _, flag, info = daqp.solve(H, g, A, bu, bl, np.zeros(len(bu), dtype=np.int32))
    active = np.flatnonzero(info["lam"])
    assert len(active) > 0
    at_upper = info["lam"][active] > 0
    assert not _on_active_set(H, g, A, bu, bl, active, ~at_upper)[0]  # the other bounds: infeasible or wrong sign
    twice = np.r_[active, active[:1]]  # a constraint twice: a singular KKT system
    assert not _on_active_set(H, g, A, bu, bl, twice, np.r_[at_upper, at_upper[:1]])[0]
