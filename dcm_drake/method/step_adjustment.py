"""Analytical step adjustment and smooth DCM reference adaptation: paper III, eqs. (27)-(41). Pure numpy.

A footstep moved by ``dv_adj`` moves the VRP waypoints where it stands (29): ``dv_wp = S_adj dv_adj``,
and with them, linearly, every DCM start point (28). Assuming the measured DCM error
``xi_err = xi - xi_ref`` persists until the instant of adjustment (the touchdown that starts phase
``phi_ta``, (31)), the adjustment that cancels it there is (32)::

    dv_adj = A_adj xi_err,      A_adj = (row3(A_xi0, phi_ta) S_adj)^-1

and the reference adapted for it, ``xi_adj = xi_ref + d_phi(t) xi_err`` with
``d_phi(t) = A_xi,phi(t) S_adj A_adj`` (33)-(35), which grows from ~0 to ``I`` at touchdown, so the
controller (40)/(41) ``v = v_adj + (I + K_xi b)(xi - xi_adj)`` relies on force modulation long
before the touchdown and on the step near it.

Every block of the preview matrices is a multiple of the identity, so here ``S_adj`` is a weight
per waypoint, ``A_adj = I / s`` with the scalar ``s = row(A_xi0, phi_ta) . weights`` and
``d_phi(t) = delta(t) I``. On flat ground only the horizontal components move the footstep: the
vertical DCM tracking stays nominal.

Beyond the paper: an adjusted footstep is kept inside the region the stance leg can reach
(:class:`~dcm_drake.method.walking_plan.FootstepLimits`); what the clamped step cannot cancel is
left to force modulation now and to the following steps (N-step recovery), since the next
footstep becomes modifiable at touchdown and sees the remaining error.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from dcm_drake.method.walking_plan import Footstep, FootstepLimits, WalkingPlan

HORIZONTAL = np.array([1.0, 1.0, 0.0])


@dataclasses.dataclass(frozen=True)
class ModifiableFootstep:
    """What step adjustment needs of one footstep of a plan.

    Attributes:
        index: the footstep's index in ``plan.footsteps``.
        weights: (n_wp,) the waypoints it moves: 1 where it is the stance foot, 1/2 on the final
            standing VRP if it is one of the final feet (``S_adj`` of (29), per waypoint).
        phi_ta: the phase its touchdown starts, the first one whose VRP it moves.
        s: ``row(A_xi0, phi_ta) . weights``, so ``A_adj = I / s`` (32).
        lift_off_s, touchdown_s: its swing, in plan time.
    """

    index: int
    weights: np.ndarray
    phi_ta: int
    s: float
    lift_off_s: float
    touchdown_s: float


def modifiable_footsteps(plan: WalkingPlan, shift_following: bool = False) -> list[ModifiableFootstep]:
    """One :class:`ModifiableFootstep` per footstep of ``plan`` (built by ``plan_from_footsteps``).

    Waypoints of a plan: ``[v_ini, w2, F_1, F_1', ..., F_n, F_n', v_end]``, where single support
    ``j`` (1-based, phase ``2 j``) stands on footstep ``j - 1`` (footstep 0: the initial foot).

    With ``shift_following`` (beyond the paper), moving a footstep moves every later footstep with
    it: the walk continues on a shifted path instead of returning to the planned one, so the DCM
    need not be brought back across the feet after a large push.
    """
    trajectory, n = plan.trajectory, len(plan.footsteps)
    start_map = trajectory.boundary_maps[0]
    swings = [phase for phase in plan.contact_schedule if phase.swing_side is not None]
    result = []
    for k, swing in enumerate(swings):
        weights = np.zeros(trajectory.n_waypoints)
        if shift_following:
            weights[2 * k + 4 :] = 1.0  # its own waypoints and all later ones, the final VRP included
        else:
            if k <= n - 2:
                weights[2 * k + 4 : 2 * k + 6] = 1.0  # F_k+2, F_k+2': the stance of single support k+2
            if k >= n - 2:
                weights[-1] = 0.5  # one of the two final feet: the final standing VRP is between them
        phi_ta = 2 * k + 3  # the double support (or final transfer) its touchdown starts
        s = float(start_map[phi_ta] @ weights)
        result.append(ModifiableFootstep(k, weights, phi_ta, s, swing.start_s, swing.end_s))
    return result


def waypoint_offsets(footsteps: list[ModifiableFootstep], adjustments: np.ndarray) -> np.ndarray:
    """(n_wp, 3) waypoint changes ``dv_wp = sum_k S_adj,k dv_k`` (29) for (n_steps, 3) adjustments."""
    weights = np.array([footstep.weights for footstep in footsteps])  # (n_steps, n_wp)
    return weights.T @ np.asarray(adjustments, dtype=float)


def footstep_positions_offsets(adjustments: np.ndarray, shift_following: bool) -> np.ndarray:
    """(n_steps, 3) how far each footstep moved, for (n_steps, 3) adjustments made at each one:
    its own, plus, with ``shift_following``, those of every earlier footstep."""
    adjustments = np.asarray(adjustments, dtype=float)
    return np.cumsum(adjustments, axis=0) if shift_following else adjustments


def references(trajectory, t: float, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(vrp, dcm, dcm_dot)`` of the plan with its waypoints moved by ``offsets`` (n_wp, 3).

    Exact by linearity: (5) and (22) are linear in the waypoints (27)."""
    vrp = trajectory.vrp(t) + trajectory.vrp_weights(t) @ offsets
    dcm = trajectory.dcm(t) + trajectory.dcm_weights(t) @ offsets
    held = t < 0.0 or t > trajectory.duration
    return vrp, dcm, np.zeros(3) if held else (dcm - vrp) / trajectory.b


def adjustment(footstep: ModifiableFootstep, xi_err) -> np.ndarray:
    """``dv_adj = A_adj xi_err`` (32), horizontal (flat ground)."""
    return HORIZONTAL * np.asarray(xi_err, dtype=float) / footstep.s


def adaptation(trajectory, footstep: ModifiableFootstep, t: float) -> float:
    """``delta(t)`` with ``d_phi(t) = delta(t) I`` (34)-(35): ~0 after lift-off, 1 at touchdown."""
    return float(trajectory.dcm_weights(t) @ footstep.weights) / footstep.s


def clamp_to_reach(position, stance: Footstep, side: str, limits: FootstepLimits) -> np.ndarray:
    """The horizontal ``position`` of a ``side`` footstep moved into ``limits`` around ``stance``."""
    c, s = np.cos(stance.yaw), np.sin(stance.yaw)
    rel = np.asarray(position, dtype=float) - stance.position
    forward, lateral = c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]
    sign = 1.0 if side == "left" else -1.0
    forward = np.clip(forward, -limits.max_backward_m, limits.max_forward_m)
    lateral = sign * np.clip(sign * lateral, limits.min_width_m, limits.max_width_m)
    clamped = np.array(position, dtype=float)
    clamped[0] = stance.position[0] + c * forward - s * lateral
    clamped[1] = stance.position[1] + s * forward + c * lateral
    return clamped
