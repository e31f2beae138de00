"""dcm_drake: DCM walking and push recovery (Englsberger, Mesesan, Ott, IROS 2017) on Drake.

World frame: x forward, y left, z up. SI units throughout (m, s, rad, kg, N).

The pure method (numpy only) lives in :mod:`dcm_drake.method`; the Drake systems in
:mod:`dcm_drake.systems` are imported lazily, so the method can be used without loading Drake.
"""

from dcm_drake._version import __version__
from dcm_drake.method.preview import DcmTrajectory
from dcm_drake.method.walking_plan import (
    ContactPhase,
    Footstep,
    FootstepLimits,
    GaitTiming,
    WalkingPlan,
    plan_from_footsteps,
    plan_walk,
)

_LAZY = {
    "DcmPlanner": "dcm_drake.systems.planner",
    "WholeBodyController": "dcm_drake.systems.whole_body_controller",
    "WholeBodyControllerParams": "dcm_drake.systems.whole_body_controller",
    "CentroidalStateEstimator": "dcm_drake.systems.centroidal",
    "DcmTrackingController": "dcm_drake.systems.dcm_tracking",
    "DisturbanceObserver": "dcm_drake.systems.disturbance_observer",
    "ExternalPushes": "dcm_drake.systems.pushes",
    "build_walking_diagram": "dcm_drake.diagram",
    "Scenario": "dcm_drake.scenarios",
    "Push": "dcm_drake.scenarios",
    "load_scenario": "dcm_drake.scenarios",
    "simulate": "dcm_drake.simulation",
}

__all__ = [
    "ContactPhase",
    "DcmTrajectory",
    "Footstep",
    "FootstepLimits",
    "GaitTiming",
    "WalkingPlan",
    "plan_from_footsteps",
    "plan_walk",
    *_LAZY,
]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dcm_drake' has no attribute {name!r}")
