"""``DcmTrackingController``: the DCM tracking law (24) as a Drake system."""

from __future__ import annotations

import math

from pydrake.systems.framework import LeafSystem

from dcm_drake.method.tracking import check_gain, dcm_tracking_law


class DcmTrackingController(LeafSystem):
    """``vrp_cmd = vrp_ref + (I + K_xi b)(dcm - dcm_ref)`` (24), direct feedthrough.

    Stateless, so it adds no delay: the whole-body controller samples it at its own 1 kHz update.

    Args:
        b: DCM time constant [s].
        k_xi: DCM error decay rate [1/s], scalar or per axis.

    Input ports ``dcm_ref``, ``vrp_ref``, ``dcm`` (measured); output port ``vrp_cmd`` (3 each).
    """

    def __init__(self, b: float, k_xi):
        super().__init__()
        if not (math.isfinite(b) and b > 0.0):
            raise ValueError(f"the DCM time constant b must be finite and positive, got {b}")
        self._b, self._k = float(b), check_gain(k_xi)
        self._ports = [self.DeclareVectorInputPort(name, 3) for name in ("dcm_ref", "vrp_ref", "dcm")]
        self.DeclareVectorOutputPort("vrp_cmd", 3, self._calc)

    def _calc(self, context, output):
        dcm_ref, vrp_ref, dcm = (port.Eval(context) for port in self._ports)
        output.SetFromVector(dcm_tracking_law(vrp_ref, dcm_ref, dcm, self._k, self._b))
