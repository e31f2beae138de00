"""Whole-body control math in numpy and numba-compiled kernels (no Drake import): the
inverse-dynamics QP of :class:`dcm_drake.systems.whole_body_controller.WholeBodyController`."""

from dcm_drake.control.qp import (
    QpResult,
    WholeBodyQp,
    orientation_pd,
    rotation_log,
    rpy_to_rotation,
)

__all__ = ["QpResult", "WholeBodyQp", "orientation_pd", "rotation_log", "rpy_to_rotation"]
