"""Step adjustment and DCM reference adaptation (27)-(41) on the linear model (no Drake)."""

import numpy as np
import pytest

from dcm_drake import Footstep, FootstepLimits, plan_walk
from dcm_drake.method.step_adjustment import (
    HORIZONTAL,
    adaptation,
    adjustment,
    clamp_to_reach,
    modifiable_footsteps,
    references,
    waypoint_offsets,
)
from dcm_drake.method.tracking import dcm_tracking_law

K_XI = 3.0


@pytest.fixture(scope="module")
def plan():
    return plan_walk(6, step_length=0.2)


def test_a_adj_matches_the_full_matrix_definition(plan):
    """(32) with the stacked (3 n_wp x 3) S_adj and the 3-row block of A_xi0, against our scalar form."""
    traj = plan.trajectory
    for footstep in modifiable_footsteps(plan):
        S_adj = np.kron(footstep.weights[:, None], np.eye(3))
        row3 = traj.A_xi0[3 * footstep.phi_ta : 3 * footstep.phi_ta + 3]
        A_adj = np.linalg.inv(row3 @ S_adj)
        np.testing.assert_allclose(A_adj, np.eye(3) / footstep.s, atol=1e-12)
        # the touchdown that starts phi_ta ends the footstep's swing
        assert traj.phase_start_times[footstep.phi_ta] == pytest.approx(footstep.touchdown_s)
        # d_phi = A_xi(t) S_adj A_adj: ~0 just after lift-off, I at touchdown (34)-(35)
        for t, expected in ((footstep.touchdown_s, 1.0),):
            d_phi = traj.A_xi(t) @ S_adj @ A_adj
            np.testing.assert_allclose(d_phi, expected * np.eye(3), atol=1e-9)
        assert adaptation(traj, footstep, footstep.lift_off_s) < 0.35
        assert adaptation(traj, footstep, footstep.touchdown_s) == pytest.approx(1.0)


def test_moving_a_footstep_moves_its_waypoints_and_the_dcm_linearly(plan):
    traj = plan.trajectory
    footsteps = modifiable_footsteps(plan)
    offsets = np.zeros((len(footsteps), 3))
    offsets[2] = [0.03, -0.04, 0.0]
    moved = waypoint_offsets(footsteps, offsets)
    replanned = type(traj)(traj.vrp_waypoints + moved, traj.durations, traj.b, traj.order)
    for t in np.linspace(0.0, traj.duration, 41):
        vrp, dcm, dcm_dot = references(traj, t, moved)
        np.testing.assert_allclose(vrp, replanned.vrp(t), atol=1e-12)
        np.testing.assert_allclose(dcm, replanned.dcm(t), atol=1e-12)
        np.testing.assert_allclose(dcm_dot, replanned.dcm_dot(t), atol=1e-9)


def lip_walk(plan, push_time, push_dxi, adjust=True, limits=None):
    """The DCM dynamics (3) at 1 kHz under the controller (41) with step adjustment.

    Returns times, DCM, adjusted DCM reference, committed footstep offsets, the nominal (unadjusted)
    DCM reference."""
    traj, b, dt = plan.trajectory, plan.b, 1e-3
    footsteps = modifiable_footsteps(plan)
    committed = np.zeros((len(footsteps), 3))
    xi = traj.dcm(0.0)
    log = []
    current, dv = 0, np.zeros(3)
    for t in np.arange(0.0, traj.duration + 1.0, dt):
        if current < len(footsteps) and t >= footsteps[current].touchdown_s:
            committed[current] += dv  # the footstep has landed: frozen
            current, dv = current + 1, np.zeros(3)
        nominal = waypoint_offsets(footsteps, committed)
        vrp_nom, xi_nom, _ = references(traj, t, nominal)
        if adjust and current < len(footsteps):
            dv = adjustment(footsteps[current], xi - xi_nom)
            if limits is not None:
                k = footsteps[current].index
                stance = plan.footsteps[k - 1] if k > 0 else plan.initial_feet["left" if plan.footsteps[0].side == "right" else "right"]
                stance = Footstep(stance.side, stance.position + (committed[k - 1] if k > 0 else 0.0), stance.yaw)
                step = plan.footsteps[k]
                target = clamp_to_reach(step.position + committed[k] + dv, stance, step.side, limits)
                dv = target - step.position - committed[k]
        trial = committed.copy()
        if current < len(footsteps):
            trial[current] += dv
        vrp_adj, xi_adj, _ = references(traj, t, waypoint_offsets(footsteps, trial))
        v = dcm_tracking_law(vrp_adj, xi_adj, xi, K_XI, b)  # (41)
        log.append((t, xi.copy(), xi_adj, xi_nom))
        xi = xi + dt * (xi - v) / b  # (3), explicit Euler at the control rate
        if abs(t - push_time) < dt / 2:
            xi = xi + push_dxi
    times = np.array([row[0] for row in log])
    return times, np.array([r[1] for r in log]), np.array([r[2] for r in log]), committed, np.array([r[3] for r in log])


def test_an_error_injected_mid_step_is_cancelled_at_the_adjustment(plan):
    footsteps = modifiable_footsteps(plan)
    swing = footsteps[2]
    push_time = 0.5 * (swing.lift_off_s + swing.touchdown_s)
    times, xi, xi_adj, committed, _ = lip_walk(plan, push_time, np.array([0.0, 0.06, 0.0]))
    # the footstep that was swinging moved sideways, in the push direction; the others barely
    assert committed[2, 1] > 0.05 and abs(committed[2, 0]) < 0.01
    # at the instant of adjustment the DCM is on its (adapted) reference ...
    at_touchdown = np.searchsorted(times, swing.touchdown_s) - 1
    assert np.linalg.norm(xi[at_touchdown, :2] - xi_adj[at_touchdown, :2]) < 2e-3
    # ... and tracks it afterwards (the error is gone, not just decaying by force modulation)
    after = times > swing.touchdown_s + 0.05
    assert np.abs(xi[after, :2] - xi_adj[after, :2]).max() < 2e-3
    # the adapted reference rejoins the nominal one once the moved footstep is behind (up to the
    # sub-millimetre residuals that the 1 kHz Euler discretisation leaves for the later steps)
    later = times > footsteps[4].lift_off_s
    nominal = plan.trajectory.dcm(times[later])
    np.testing.assert_allclose(xi_adj[later, :2], nominal[:, :2], atol=1e-3)
    during = (times > swing.lift_off_s) & (times < footsteps[3].touchdown_s)
    assert np.abs(xi_adj[during, 1] - plan.trajectory.dcm(times[during])[:, 1]).max() > 0.03


def test_without_adjustment_the_same_error_persists_longer(plan):
    """The alternative, force modulation only: the error decays at K_xi, so it is still there at touchdown."""
    swing = modifiable_footsteps(plan)[2]
    push_time = 0.5 * (swing.lift_off_s + swing.touchdown_s)
    times, xi, xi_adj, committed, xi_nom = lip_walk(plan, push_time, np.array([0.0, 0.06, 0.0]), adjust=False)
    assert np.all(committed == 0.0)
    at_touchdown = np.searchsorted(times, swing.touchdown_s) - 1
    expected = 0.06 * np.exp(-K_XI * (swing.touchdown_s - push_time))
    assert np.linalg.norm(xi[at_touchdown, :2] - xi_nom[at_touchdown, :2]) == pytest.approx(expected, rel=0.05)


def test_clamped_steps_leave_the_rest_to_the_next_steps(plan):
    """N-step recovery: a large error with a tight reach limit moves this step to the boundary, and
    the next footsteps continue the recovery."""
    limits = FootstepLimits(max_width_m=0.26)
    swing = modifiable_footsteps(plan)[1]  # a left step (pushed to the left: widens)
    assert plan.footsteps[1].side == "left"
    push_time = 0.5 * (swing.lift_off_s + swing.touchdown_s)
    times, xi, xi_adj, committed, _ = lip_walk(plan, push_time, np.array([0.0, 0.08, 0.0]), limits=limits)
    width = (plan.footsteps[1].position[1] + committed[1, 1]) - (plan.footsteps[0].position[1] + committed[0, 1])
    assert width == pytest.approx(0.26, abs=1e-9)  # stepped to the boundary
    # the clamped step could not cancel the error at its touchdown ...
    at_touchdown = np.searchsorted(times, swing.touchdown_s) - 1
    assert np.linalg.norm(xi[at_touchdown, :2] - xi_adj[at_touchdown, :2]) > 5e-3
    # ... so the next footstep moved the same way to take up the rest
    assert committed[2, 1] > 5e-3
    # and the walk ends with the DCM on its reference
    assert np.linalg.norm(xi[-1, :2] - xi_adj[-1, :2]) < 5e-3


def test_controller_forms_40_and_41_agree(plan):
    traj, b = plan.trajectory, plan.b
    footsteps = modifiable_footsteps(plan)
    footstep = footsteps[3]
    for t in np.linspace(footstep.lift_off_s, footstep.touchdown_s, 7):
        xi = traj.dcm(t) + np.array([0.02, -0.03, 0.0])
        xi_err = xi - traj.dcm(t)
        dv = adjustment(footstep, xi_err)
        offsets = np.zeros((len(footsteps), 3))
        offsets[3] = dv
        vrp_adj, xi_adj, _ = references(traj, t, waypoint_offsets(footsteps, offsets))
        v41 = dcm_tracking_law(vrp_adj, xi_adj, xi, K_XI, b)
        d = adaptation(traj, footstep, t) * np.diag(HORIZONTAL)
        v40 = traj.vrp(t) + (np.eye(3) - d) @ ((1 + K_XI * b) * xi_err)
        np.testing.assert_allclose(v40, v41, atol=1e-12)


def test_clamp_to_reach():
    stance = Footstep("right", [0.0, -0.1, 0.0], 0.0)
    limits = FootstepLimits()
    np.testing.assert_allclose(clamp_to_reach([0.9, 0.6, 0.0], stance, "left", limits)[:2], [0.45, -0.1 + 0.5])
    np.testing.assert_allclose(clamp_to_reach([0.1, -0.15, 0.0], stance, "left", limits)[:2], [0.1, -0.1 + 0.12])
    np.testing.assert_allclose(clamp_to_reach([0.1, 0.15, 0.0], stance, "left", limits)[:2], [0.1, 0.15])
