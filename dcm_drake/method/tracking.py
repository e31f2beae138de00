"""The DCM tracking law (24). Pure numpy.

    v = v_ref(t) + (I + K_xi b) (xi - xi_ref(t))                                   (24)

With it, the DCM error ``xi - xi_ref`` obeys ``d/dt (xi - xi_ref) = -K_xi (xi - xi_ref)`` (from (3)):
it decays at rate ``K_xi`` [1/s]. ``K_xi`` is a scalar or a per-axis 3-vector (a diagonal gain).

Pure numpy, and one numba kernel for the 1 kHz loop (:func:`commanded_vrp_into`).
"""

from __future__ import annotations

import numba
import numpy as np
from numba.types import boolean, float64, void

from dcm_drake._numba import VEC, VEC_IN


def check_gain(k_xi) -> np.ndarray:
    """The DCM gain as a (3,) array; raises ValueError unless finite and positive (stable)."""
    k = np.asarray(k_xi, dtype=float)
    if k.shape not in ((), (3,)):
        raise ValueError(f"the DCM gain k_xi must be a scalar or a 3-vector, got shape {k.shape}")
    k = np.broadcast_to(k, (3,)).copy()
    if not (np.all(np.isfinite(k)) and np.all(k > 0.0)):
        raise ValueError(f"the DCM gain k_xi must be finite and positive per axis, got {k_xi!r}")
    return k


def tracking_gain(k_xi, b: float) -> np.ndarray:
    """``I + K_xi b`` of (24), per axis (a diagonal matrix as its diagonal)."""
    return 1.0 + np.asarray(k_xi) * b


def commanded_vrp(vrp_ref, dcm_ref, dcm, gain) -> np.ndarray:
    """Commanded VRP of (24) [m] for the measured DCM ``dcm``, the references and the
    :func:`tracking_gain` ``gain`` (a 1 kHz loop computes the gain once)."""
    return np.asarray(vrp_ref) + gain * (np.asarray(dcm) - np.asarray(dcm_ref))


@numba.njit(void(VEC_IN, VEC_IN, VEC_IN, VEC_IN, boolean, float64, VEC_IN, VEC_IN, VEC), cache=True)
def commanded_vrp_into(vrp_ref, dcm_ref, dcm, gain, shifted, shift_factor, shift_mask, force, out):
    """:func:`commanded_vrp` into ``out`` by one compiled call (a few numpy calls on 3-vectors cost
    several times more in a 1 kHz loop), with, if ``shifted``, both references first shifted by
    ``shift_factor * shift_mask * force`` (47)-(49) (the factor ``-b^2/m``: see
    :func:`~dcm_drake.method.observer.reference_shift_factor`). The numpy forms' arithmetic,
    operation for operation."""
    for k in range(3):
        v, xi_ref = vrp_ref[k], dcm_ref[k]
        if shifted:
            shift = shift_factor * (shift_mask[k] * force[k])
            v, xi_ref = v + shift, xi_ref + shift
        out[k] = v + gain[k] * (dcm[k] - xi_ref)


def dcm_tracking_law(vrp_ref, dcm_ref, dcm, k_xi, b: float) -> np.ndarray:
    """Commanded VRP of (24) [m] for the measured DCM ``dcm`` and the references."""
    return commanded_vrp(vrp_ref, dcm_ref, dcm, tracking_gain(k_xi, b))
