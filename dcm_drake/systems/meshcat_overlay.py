"""``MeshcatOverlay``: draws the footsteps (as adjusted, and the nominal plan as ghosts), the DCM,
VRP and CoM on the ground with short trails, and force arrows in Meshcat; ``add_legend`` writes what
the colours mean into a recording's HTML page."""

from __future__ import annotations

import collections
import html

import numpy as np
from pydrake.geometry import Cylinder, MeshcatCone, Rgba
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

#: Each point input, drawn as a disc on the ground: (colour, radius [m], legend text).
POINTS = {
    "dcm": (Rgba(0.9, 0.1, 0.1, 1.0), 0.03, "DCM, measured"),
    "dcm_ref": (Rgba(1.0, 0.55, 0.55, 0.7), 0.045, "DCM reference"),
    "vrp_cmd": (Rgba(0.1, 0.65, 0.1, 1.0), 0.03, "VRP, commanded (CoP target)"),
    "vrp_ref": (Rgba(0.55, 0.95, 0.55, 0.7), 0.045, "VRP reference"),
    "com": (Rgba(0.1, 0.2, 0.9, 1.0), 0.03, "CoM, measured"),
}
#: Points with a trail of fading dots behind them.
TRAILED = ("dcm", "vrp_cmd", "com")
FOOTSTEP_COLOURS = {"left": Rgba(0.2, 0.4, 1.0, 0.55), "right": Rgba(1.0, 0.6, 0.1, 0.55)}
GHOST_ALPHA = 0.15  # the nominal plan's footsteps
PUSH_COLOUR = Rgba(1.0, 0.45, 0.0, 1.0)
ESTIMATE_COLOUR = Rgba(0.6, 0.1, 0.8, 1.0)
ARROW_N_PER_M = 300.0  # force arrows: 300 N per metre of arrow
ARROW_HEAD_M = 0.08  # the arrow head's length [m] (its radius is half that)
#: The observer's estimate is drawn this far above the CoM, beside the pushes at the pelvis.
ESTIMATE_OFFSET = np.array([0.0, 0.0, 0.25])


def _rgb(colour: Rgba, alpha: float | None = None) -> str:
    a = colour.a() if alpha is None else alpha
    return f"rgba({255 * colour.r():.0f}, {255 * colour.g():.0f}, {255 * colour.b():.0f}, {a:.2f})"


def convex_outline(points) -> np.ndarray:
    """The (k, 3) points ordered counter-clockwise about their centroid, seen from above."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    centre = points.mean(axis=0)
    return points[np.argsort(np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0]))]


class MeshcatOverlay(LeafSystem):
    """Periodically publishes the controller's signals to Meshcat, into the recording if one runs.

    Args:
        meshcat: the Meshcat instance.
        plan: the nominal WalkingPlan; its footsteps are drawn as faint ghosts once, and as
            footsteps that move with ``footstep_offsets``.
        n_arrows: how many force arrows feed ``push_arrows``.
        sole_outlines: per side ('left', 'right') the (k, 3) corner points of that foot's sole in
            the footstep (sole) frame; each footstep is drawn as that polygon.
        vrp_height: the VRP's height above the ground [m] (``dz_vrp``): the points are drawn on
            the ground below the VRP reference.
        footstep_offsets: with True, an input port ``footstep_offsets`` (3 per plan footstep, the
            step adjuster's) moves the footsteps.
        estimate: with True, an input port ``perturbation_force`` (3) is drawn as an arrow beside
            the CoM (the disturbance observer's estimate).
        period: publish period [s]; trail_s: how long the trails are [s]; linger_s: how long a
            force arrow stays after its force has gone [s].

    Input ports: ``dcm``, ``dcm_ref``, ``vrp_cmd``, ``vrp_ref``, ``com`` (3 each) and
    ``push_arrows`` (6 per arrow: application point and force, world frame), and the optional ones
    above.
    """

    def __init__(self, meshcat, plan, n_arrows: int, sole_outlines: dict, vrp_height: float,
                 footstep_offsets: bool = False, estimate: bool = False, period: float = 1.0 / 32.0,
                 trail_s: float = 0.5, linger_s: float = 0.5, prefix: str = "dcm_drake"):
        super().__init__()
        self._meshcat, self._prefix, self._vrp_height = meshcat, prefix, float(vrp_height)
        self._points = {name: self.DeclareVectorInputPort(name, 3) for name in POINTS}
        self._arrows = self.DeclareVectorInputPort("push_arrows", 6 * max(n_arrows, 1))
        self._n_arrows, self._linger_s = n_arrows, float(linger_s)
        self._steps = [*plan.initial_feet.values(), *plan.footsteps]
        self._n_fixed = len(plan.initial_feet)  # the initial feet never move
        self._offsets = (self.DeclareVectorInputPort("footstep_offsets", 3 * max(len(plan.footsteps), 1))
                         if footstep_offsets else None)
        self._estimate = self.DeclareVectorInputPort("perturbation_force", 3) if estimate else None
        self._trail_every = 2  # a trail dot every other publish
        self._n_dots = max(1, int(round(trail_s / (period * self._trail_every))))
        self._draw_objects({side: convex_outline(points) for side, points in sole_outlines.items()})
        self.DeclareInitializationPublishEvent(self._restart)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)
        self._reset()

    # -- objects, set once ------------------------------------------------------------------
    def _draw_objects(self, outlines):
        for name, (colour, radius, _) in POINTS.items():
            self._meshcat.SetObject(f"{self._prefix}/{name}", Cylinder(radius, 0.004), colour)
        for name in TRAILED:
            colour, radius, _ = POINTS[name]
            for j in range(self._n_dots):
                fade = 1.0 - (j + 1) / (self._n_dots + 1)
                self._meshcat.SetObject(f"{self._prefix}/trails/{name}/{j}", Cylinder(0.35 * radius, 0.002),
                                        Rgba(colour.r(), colour.g(), colour.b(), 0.8 * fade))
        for i, step in enumerate(self._steps):
            colour = FOOTSTEP_COLOURS[step.side]
            ghost = Rgba(colour.r(), colour.g(), colour.b(), GHOST_ALPHA)
            self._sole(f"{self._prefix}/plan/{i}", outlines[step.side], ghost)
            self._meshcat.SetTransform(f"{self._prefix}/plan/{i}", self._footstep_pose(step, np.zeros(3), 0.001))
            self._sole(f"{self._prefix}/footsteps/{i}", outlines[step.side], colour)
        arrows = [(f"{self._prefix}/push_{i}", PUSH_COLOUR) for i in range(self._n_arrows)]
        if self._estimate is not None:
            arrows.append((f"{self._prefix}/estimate", ESTIMATE_COLOUR))
        for path, colour in arrows:
            self._meshcat.SetObject(f"{path}/shaft", Cylinder(0.012, 1.0), colour)
            self._meshcat.SetObject(f"{path}/head", MeshcatCone(ARROW_HEAD_M, ARROW_HEAD_M / 2, ARROW_HEAD_M / 2), colour)
            # The cone's point is at its origin and it opens along +z: turn it to open along -z,
            # so the arrow (along +z of its frame) ends in its point at the frame origin.
            self._meshcat.SetTransform(f"{path}/head", RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0, 0, 0]))
            self._show(path, False, None)

    def _sole(self, path, outline, colour):
        """A filled polygon (a fan of triangles) and its edge."""
        vertices = np.vstack([outline.mean(axis=0), outline]).T
        k = outline.shape[0]
        faces = np.array([[0, 1 + j, 1 + (j + 1) % k] for j in range(k)], dtype=np.int32).T
        self._meshcat.SetTriangleMesh(f"{path}/fill", vertices, faces, colour)
        edge = Rgba(colour.r() * 0.6, colour.g() * 0.6, colour.b() * 0.6, min(1.0, 2 * colour.a()))
        self._meshcat.SetLine(f"{path}/edge", np.hstack([outline.T, outline[:1].T]), 2.0, edge)

    @staticmethod
    def _footstep_pose(step, offset, lift):
        return RigidTransform(RotationMatrix.MakeZRotation(step.yaw), step.position + offset + [0.0, 0.0, lift])

    # -- per publish -------------------------------------------------------------------------
    def _reset(self):
        self._drawn_offsets = None  # the footstep offsets last drawn
        self._history = {name: collections.deque(maxlen=self._n_dots * self._trail_every + 1) for name in TRAILED}
        self._ticks = 0
        self._last_force = {}  # arrow path -> (origin, force, time) of its last non-zero force

    def _restart(self, context):
        """At initialization (also a live session's restart): forget the last run's trails."""
        self._reset()
        self._publish(context)

    def _publish(self, context):
        t = context.get_time()
        ground = self._points["vrp_ref"].Eval(context)[2] - self._vrp_height
        for layer, (name, port) in enumerate(self._points.items()):
            point = np.array(port.Eval(context), dtype=float)
            point[2] = ground + 0.004 + 0.002 * layer  # stacked a little, so none hides another
            self._meshcat.SetTransform(f"{self._prefix}/{name}", RigidTransform(point), t)
            if name in self._history:
                self._history[name].appendleft(point - [0.0, 0.0, 0.003])
        if self._ticks % self._trail_every == 0:
            self._draw_trails(t)
        self._ticks += 1
        self._draw_footsteps(context, t)
        arrows = self._arrows.Eval(context)
        for i in range(self._n_arrows):
            self._draw_arrow(f"{self._prefix}/push_{i}", arrows[6 * i : 6 * i + 3], arrows[6 * i + 3 : 6 * i + 6], t)
        if self._estimate is not None:
            com = self._points["com"].Eval(context)
            self._draw_arrow(f"{self._prefix}/estimate", com + ESTIMATE_OFFSET, self._estimate.Eval(context), t)

    def _draw_trails(self, t):
        for name, history in self._history.items():
            for j in range(self._n_dots):
                index = min((j + 1) * self._trail_every, len(history) - 1)
                self._meshcat.SetTransform(f"{self._prefix}/trails/{name}/{j}", RigidTransform(history[index]), t)

    def _draw_footsteps(self, context, t):
        """Each footstep where the step adjuster has moved it (only those that moved are re-sent)."""
        n_moving = len(self._steps) - self._n_fixed
        offsets = np.zeros((len(self._steps), 3))
        if self._offsets is not None and n_moving:
            offsets[self._n_fixed :] = np.asarray(self._offsets.Eval(context)).reshape(-1, 3)[:n_moving]
        for i, step in enumerate(self._steps):
            if self._drawn_offsets is None or np.linalg.norm(offsets[i] - self._drawn_offsets[i]) > 1e-3:
                self._meshcat.SetTransform(f"{self._prefix}/footsteps/{i}", self._footstep_pose(step, offsets[i], 0.002), t)
                if self._drawn_offsets is not None:
                    self._drawn_offsets[i] = offsets[i]
        if self._drawn_offsets is None:
            self._drawn_offsets = offsets

    def _show(self, path, visible, t):
        # On the parts, which hold the objects: a live page ignored "visible" on their parent group.
        for part in ("shaft", "head"):
            self._meshcat.SetProperty(f"{path}/{part}", "visible", visible, t)

    def _draw_arrow(self, path, origin, force, t):
        """An arrow ending in its point at ``origin`` along ``force`` (the push comes from its tail),
        ``|force| / ARROW_N_PER_M`` long; it stays ``linger_s`` after the force has gone."""
        origin, force = np.asarray(origin, dtype=float), np.asarray(force, dtype=float)
        if np.linalg.norm(force) > 1e-6:
            self._last_force[path] = (origin, force, t)
        elif path in self._last_force and t - self._last_force[path][2] <= self._linger_s:
            force = self._last_force[path][1]  # the push is over: show it a moment longer
        else:
            self._last_force.pop(path, None)
            self._show(path, False, t)
            return
        length = max(np.linalg.norm(force) / ARROW_N_PER_M, ARROW_HEAD_M)
        direction = force / np.linalg.norm(force)
        self._show(path, True, t)
        self._meshcat.SetTransform(path, RigidTransform(RotationMatrix.MakeFromOneVector(direction, 2), origin), t)
        shaft = length - ARROW_HEAD_M
        self._meshcat.SetTransform(f"{path}/shaft", RigidTransform([0.0, 0.0, -ARROW_HEAD_M - 0.5 * shaft]), t)
        self._meshcat.SetProperty(f"{path}/shaft", "scale", [1.0, 1.0, max(shaft, 1e-3)], t)


def legend_entries(estimate: bool = True) -> list[tuple[str, str]]:
    """(CSS colour, text) for each thing the overlay draws."""
    entries = [
        (_rgb(FOOTSTEP_COLOURS["left"], 0.8), "left footsteps, as adjusted"),
        (_rgb(FOOTSTEP_COLOURS["right"], 0.8), "right footsteps, as adjusted"),
        (_rgb(FOOTSTEP_COLOURS["left"], 0.3), "faint: the nominal plan"),
        *((_rgb(colour, 1.0), text) for colour, _, text in POINTS.values()),
        ("rgba(120, 120, 120, 0.6)", "dots: the last 0.5 s (DCM, VRP, CoM)"),
        (_rgb(PUSH_COLOUR), "arrow: external force (300 N per m), pointing at the body"),
    ]
    if estimate:
        entries.append((_rgb(ESTIMATE_COLOUR), "arrow: the observer's force estimate (above the CoM)"))
    return entries


def legend_html(title: str = "", estimate: bool = True) -> str:
    """A small fixed-position HTML box listing the overlay's colours."""
    rows = "".join(
        f'<div><span style="display:inline-block;width:12px;height:12px;margin-right:6px;'
        f'background:{colour};border:1px solid #555"></span>{html.escape(text)}</div>'
        for colour, text in legend_entries(estimate)
    )
    heading = f"<b>{html.escape(title)}</b><br>" if title else ""
    return (
        '<div id="dcm-drake-legend" style="position:fixed;left:10px;bottom:10px;z-index:1000;'
        'background:rgba(255,255,255,0.85);padding:6px 9px;border-radius:4px;'
        f'font:12px sans-serif;color:#222;pointer-events:none">{heading}{rows}</div>'
    )


def add_legend(page: str, title: str = "", estimate: bool = True) -> str:
    """``page`` (a Meshcat recording's self-contained HTML) with the legend added to its body."""
    legend = legend_html(title, estimate)
    at = page.rfind("</body>")
    return page + legend if at < 0 else page[:at] + legend + page[at:]
