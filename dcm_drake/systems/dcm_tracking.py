"""``DcmTrackingController``: the DCM tracking law (24) as a Drake system."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from dcm_drake.method.observer import reference_shift_factor
from dcm_drake.method.tracking import check_gain, commanded_vrp_into, tracking_gain


class DcmTrackingController(LeafSystem):
    """``vrp_cmd = vrp_ref + (I + K_xi b)(dcm - dcm_ref)`` (24), direct feedthrough.

    Stateless, so it adds no delay: the whole-body controller samples it at its own 1 kHz update.

    Args:
        b: DCM time constant [s].
        k_xi: DCM error decay rate [1/s], scalar or per axis.
        mass: robot mass [kg], for the reference shift of the disturbance observer.
        shift_axes: which axes (x, y, z) of ``F_hat`` shift the references (default all, as in
            (47)-(49)); the diagram leaves z out unless asked (see ``ControllerConfig``).

    Input ports ``dcm_ref``, ``vrp_ref``, ``dcm`` (measured) and, optional, ``perturbation_force``
    (the observer's estimate ``F_hat``: both references are then shifted by ``-(b^2/m) F_hat``,
    (47)-(49), so the robot leans against the force); output port ``vrp_cmd`` (3 each).
    """

    def __init__(self, b: float, k_xi, mass: float | None = None, shift_axes=(True, True, True)):
        super().__init__()
        if not (math.isfinite(b) and b > 0.0):
            raise ValueError(f"the DCM time constant b must be finite and positive, got {b}")
        if mass is not None and not (math.isfinite(mass) and mass > 0.0):
            raise ValueError(f"mass must be finite and positive, got {mass}")
        self._b, self._k, self._mass = float(b), check_gain(k_xi), mass
        if len(shift_axes) != 3:
            raise ValueError(f"shift_axes must be 3 flags (x, y, z), got {shift_axes}")
        self._shift_mask = np.array([float(bool(a)) for a in shift_axes])
        # (24)'s gain and (47)-(49)'s factor, computed once (the port's calculation runs every tick).
        self._gain = tracking_gain(self._k, self._b)
        self._shift_factor = None if mass is None else reference_shift_factor(mass, self._b)
        self._ports = [self.DeclareVectorInputPort(name, 3) for name in ("dcm_ref", "vrp_ref", "dcm")]
        self._force = self.DeclareVectorInputPort("perturbation_force", 3)
        self._no_force, self._vrp_cmd = np.zeros(3), np.zeros(3)  # (scratch: SetFromVector copies it)
        self.DeclareVectorOutputPort("vrp_cmd", 3, self._calc)

    def _calc(self, context, output):
        dcm_ref_port, vrp_ref_port, dcm_port = self._ports
        dcm_ref, vrp_ref, dcm = dcm_ref_port.Eval(context), vrp_ref_port.Eval(context), dcm_port.Eval(context)
        shifted = self._force.HasValue(context)
        if shifted and self._mass is None:
            raise ValueError("perturbation_force is connected: construct with the robot's mass")
        force = self._force.Eval(context) if shifted else self._no_force
        # (24) on the references shifted by (47)-(49), into the scratch array (one compiled call).
        commanded_vrp_into(vrp_ref, dcm_ref, dcm, self._gain, shifted, self._shift_factor or 0.0, self._shift_mask,
                           force, self._vrp_cmd)
        output.SetFromVector(self._vrp_cmd)
