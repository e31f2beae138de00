"""Standing -> walking -> standing continuity: design choices D1-D3, eqs. (25)-(26). Pure numpy.

When standing, VRP and DCM coincide and the DCM is at rest. For walking to start and stop
without a jump in the commanded VRP of the tracking law (24), the waypoints obey:

- D1: ``v_wp,1 = v_stand,ini``;
- D2: ``xi_ref,0,1 = row3(A_xi0, 1) v_wp = v_stand,ini`` (the DCM starts at rest; this fixes
  waypoint 2);
- D3: ``v_wp,n_wp = v_stand,end`` (with the terminal constraint (17) the DCM ends at rest there).

Stacked, ``B_wp v_wp = b_wp`` (25) with ``b_wp = [v_ini; v_ini; v_wp,uc; v_end]``, solved by (26).
"""

from __future__ import annotations

import numpy as np

from dcm_drake.method import kernels
from dcm_drake.method.interpolation import phase_polynomials
from dcm_drake.method.preview import (
    boundary_dcm_maps,
    check_waypoints_and_durations,
    phase_weight_rows,
)

_I3 = np.eye(3)


def _scalar_boundary_matrix(durations, b, order) -> np.ndarray:
    durations = np.asarray(durations, dtype=float)
    n_wp = durations.size + 1
    if n_wp < 3:
        raise ValueError(f"D1-D3 need at least 3 waypoints (2 phases), got {n_wp} waypoints")
    B = np.eye(n_wp)
    B[1] = boundary_dcm_maps(durations, b, order)[0][0]  # row3(A_xi0, 1): D2
    return B


def waypoint_boundary_matrix(durations, b, order=5) -> np.ndarray:
    """``B_wp`` of (25), shape (3 n_wp, 3 n_wp); invertible for all positive durations."""
    return np.kron(_scalar_boundary_matrix(durations, b, order), _I3)


def solve_boundary_waypoints(v_stand_ini, free_waypoints, v_stand_end, durations, b, order=5, poly=None):
    """VRP waypoints (n_wp, 3) obeying D1-D3 for given free waypoints ``v_wp,uc``, eq. (26).

    Args:
        v_stand_ini: initial standing VRP (3,) [m].
        free_waypoints: (n_uc, 3) waypoints 3 .. n_wp - 1 [m] (may be empty: n_uc = 0).
        v_stand_end: final standing VRP (3,) [m].
        durations: (n_uc + 2,) phase durations [s].
        b: DCM time constant [s]; order: Table I order.
        poly: the timing's :func:`phase_polynomials`, if already computed.

    Returns:
        ``v_wp`` with ``v_wp[0] = v_stand_ini``, ``v_wp[1]`` solved so the DCM starts at rest on
        ``v_stand_ini``, ``v_wp[2:-1] = free_waypoints``, ``v_wp[-1] = v_stand_end``.
    """
    free = np.asarray(free_waypoints, dtype=float).reshape(-1, 3)
    v_wp, durations = check_waypoints_and_durations(np.vstack([v_stand_ini, v_stand_ini, free, v_stand_end]), durations)
    if durations.size < 2:
        raise ValueError(f"D1-D3 need at least 3 waypoints (2 phases), got {durations.size + 1} waypoints")
    return solve_d2_waypoint(v_wp, poly or phase_polynomials(order, durations, b))[0]


def solve_d2_waypoint(v_wp: np.ndarray, poly, kinds=None) -> tuple[np.ndarray, np.ndarray]:
    """Sets ``v_wp[1]`` in place so that D2 holds: the DCM starts at rest on ``v_wp[0]``.

    ``v_wp`` (n_wp >= 3, 3) must be valid; ``poly`` its timing's polynomials, phase phi in row
    ``kinds[phi]`` (default: row phi). Returns ``v_wp`` and the phase start DCMs (n_phi, 3) of the
    backward iteration, which the solve runs anyway.
    """
    return v_wp, solve_d2_rows(v_wp, phase_weight_rows(poly, kinds)[: v_wp.shape[0] - 1])


def solve_d2_flat(flat: list, weights) -> tuple[list, list]:
    """:func:`solve_d2_waypoint` on the waypoints as a flat list ``[x, y, z, x, ...]`` of Python
    floats, set in place, with the weights of their phases
    (:func:`~dcm_drake.method.preview.phase_weight_triples` or ``phase_weight_rows``); returns the
    list and the phase start DCMs, flat too."""
    v_wp = np.reshape(np.asarray(flat, dtype=float), (-1, 3))
    starts = solve_d2_rows(v_wp, np.asarray(weights, dtype=float).reshape(-1, 3))
    flat[3:6] = v_wp[1].tolist()
    return flat, starts.ravel().tolist()


def solve_d2_rows(v_wp: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Sets ``v_wp[1]`` (a float array (n_wp >= 3, 3)) in place so that D2 holds; returns the phase
    start DCMs (n_phi, 3). ``weights``: the (n_phi, 3) weights ``(alpha0, beta0, gamma0)`` of (15) of
    each phase (see :func:`~dcm_drake.method.kernels.solve_d2`, which solves it)."""
    n_wp = v_wp.shape[0]
    # (The kernel reads and writes without bounds checks.)
    if v_wp.ndim != 2 or n_wp < 3 or v_wp.shape[1] != 3 or weights.shape != (n_wp - 1, 3):
        raise ValueError(f"D2 needs n_wp >= 3 waypoints and (n_wp - 1, 3) weights, got {v_wp.shape}, {weights.shape}")
    starts = np.empty((n_wp - 1, 3))
    kernels.solve_d2(v_wp, weights, starts)
    return starts
