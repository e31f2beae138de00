"""``MeshcatOverlay``: draws the planned footsteps, DCM, VRP, CoM and external forces in Meshcat."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Cylinder, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem


#: What each point input shows: (colour, radius [m]).
POINTS = {
    "dcm": (Rgba(0.9, 0.1, 0.1, 1.0), 0.025),  # measured DCM: red
    "dcm_ref": (Rgba(1.0, 0.6, 0.6, 0.8), 0.02),  # DCM reference: light red
    "vrp_cmd": (Rgba(0.1, 0.7, 0.1, 1.0), 0.025),  # commanded VRP: green
    "vrp_ref": (Rgba(0.6, 1.0, 0.6, 0.8), 0.02),  # VRP reference: light green
    "com": (Rgba(0.1, 0.2, 0.9, 1.0), 0.03),  # measured CoM: blue
}
ARROW_N_PER_M = 300.0  # external force arrows: 300 N per metre of arrow


class MeshcatOverlay(LeafSystem):
    """Periodically publishes the controller's signals to Meshcat, into the recording if one runs.

    Args:
        meshcat: the Meshcat instance.
        plan: the WalkingPlan whose footsteps are drawn (once, at construction).
        n_pushes: how many pushes feed ``push_arrows``.
        robot: the :class:`~dcm_drake.robot.RobotInfo` whose sole outlines are drawn.
        period: publish period [s].

    Input ports: ``dcm``, ``dcm_ref``, ``vrp_cmd``, ``vrp_ref``, ``com`` (3 each) and
    ``push_arrows`` (6 per push: application point and force, world frame).
    """

    def __init__(self, meshcat, plan, n_pushes: int, robot, period: float = 1.0 / 32.0, prefix: str = "dcm_drake"):
        super().__init__()
        self._meshcat, self._prefix = meshcat, prefix
        self._points = {name: self.DeclareVectorInputPort(name, 3) for name in POINTS}
        self._arrows = self.DeclareVectorInputPort("push_arrows", 6 * max(n_pushes, 1))
        self._n_pushes = n_pushes
        for name, (colour, radius) in POINTS.items():
            meshcat.SetObject(f"{prefix}/{name}", Sphere(radius), colour)
        for i in range(n_pushes):
            meshcat.SetObject(f"{prefix}/push_{i}/arrow", Cylinder(0.012, 1.0), Rgba(1.0, 0.5, 0.0, 1.0))
        self._draw_footsteps(plan, robot)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)

    def _draw_footsteps(self, plan, robot):
        """Each footstep as its foot's sole: the box around that foot's contact points."""
        soles = {}
        for side, foot in robot.feet.items():
            low, high = foot.outline.min(axis=0), foot.outline.max(axis=0)
            soles[side] = (Box(*(high - low), 0.004), np.r_[0.5 * (low + high), 0.002])
        steps = [*plan.initial_feet.values(), *plan.footsteps]
        for i, step in enumerate(steps):
            path = f"{self._prefix}/footsteps/{i}"
            colour = Rgba(0.2, 0.4, 1.0, 0.5) if step.side == "left" else Rgba(1.0, 0.7, 0.2, 0.5)
            box, centre = soles[step.side]
            self._meshcat.SetObject(path, box, colour)
            self._meshcat.SetTransform(path, RigidTransform(RotationMatrix.MakeZRotation(step.yaw), step.to_world(centre)))

    def _publish(self, context):
        t = context.get_time()
        for name, port in self._points.items():
            self._meshcat.SetTransform(f"{self._prefix}/{name}", RigidTransform(port.Eval(context)), t)
        arrows = self._arrows.Eval(context)
        for i in range(self._n_pushes):
            origin, force = arrows[6 * i : 6 * i + 3], arrows[6 * i + 3 : 6 * i + 6]
            self._draw_arrow(f"{self._prefix}/push_{i}", origin, force, t)

    def _draw_arrow(self, path, origin, force, t):
        """A cylinder ending at ``origin`` and pointing along ``force`` (the push comes from its tail)."""
        length = np.linalg.norm(force) / ARROW_N_PER_M
        visible = length > 1e-4
        self._meshcat.SetProperty(path, "visible", visible, t)
        if not visible:
            return
        direction = force / np.linalg.norm(force)
        # Drake's Cylinder is along its z axis, centred: place its centre half a length before the tip.
        rotation = RotationMatrix.MakeFromOneVector(direction, 2)
        self._meshcat.SetTransform(path, RigidTransform(rotation, origin - 0.5 * length * direction), t)
        self._meshcat.SetProperty(f"{path}/arrow", "scale", [1.0, 1.0, length], t)
