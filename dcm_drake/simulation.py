"""Simulate a scenario: the walking diagram, loggers, fall detection, a Meshcat recording."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from dcm_drake.diagram import CONTROL_PERIOD, build_walking_diagram
from dcm_drake.scenarios import Scenario

LOGGED_PORTS = (
    "plant_state",
    "com",
    "com_velocity",
    "dcm",
    "dcm_ref",
    "vrp_ref",
    "vrp_cmd",
    "com_ref",
    "contact_state",
    "foot_refs",
    "joint_torques",
    "contact_force_cmd",
    "qp_failures",
    "push_force",
)
#: The robot has fallen when its pelvis is this low [m] (it stands at ~0.99 m) ...
FALL_PELVIS_HEIGHT = 0.6
#: ... or its pelvis z axis tilts this far from vertical [rad].
FALL_TILT = 1.0


@dataclasses.dataclass
class SimulationResult:
    """What a simulation logged (at 1 kHz) and how it ended.

    ``logs[name]`` is a (n_samples, size) array for each of ``LOGGED_PORTS``, sampled at ``times``.
    ``fell`` / ``fall_time_s`` come from the plant's own state (pelvis height and tilt).
    """

    scenario: Scenario
    times: np.ndarray
    logs: dict
    fell: bool
    fall_time_s: float | None
    wall_time_s: float
    plant: object = dataclasses.field(repr=False, default=None)
    plan: object = dataclasses.field(repr=False, default=None)  # the WalkingPlan the planner served

    @property
    def simulated_s(self) -> float:
        return float(self.times[-1]) if self.times.size else 0.0

    @property
    def realtime_factor(self) -> float:
        return self.simulated_s / self.wall_time_s

    def body_positions(self, body_name: str) -> np.ndarray:
        """(n_samples, 3) world position of a body's origin, from the logged plant states."""
        plant, context = self.plant, self.plant.CreateDefaultContext()
        body = plant.GetBodyByName(body_name)
        positions = []
        for x in self.logs["plant_state"]:
            plant.SetPositionsAndVelocities(context, x)
            positions.append(plant.EvalBodyPoseInWorld(context, body).translation())
        return np.array(positions)


def _pelvis_monitor(plant, diagram, fall):
    pelvis = plant.GetBodyByName("pelvis")
    start = pelvis.floating_positions_start()  # [qw, qx, qy, qz, x, y, z] of the floating base

    def monitor(root_context):
        q = plant.GetPositions(plant.GetMyContextFromRoot(root_context))
        qw, qx, qy, qz = q[start : start + 4] / np.linalg.norm(q[start : start + 4])
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)  # z component of the pelvis z axis
        if q[start + 6] < FALL_PELVIS_HEIGHT or cos_tilt < np.cos(FALL_TILT):
            fall.append(root_context.get_time())
            return EventStatus.ReachedTermination(diagram, "the robot fell")
        return EventStatus.Succeeded()

    return monitor


def simulate(scenario: Scenario, duration_s: float | None = None, meshcat=None, progress=None) -> SimulationResult:
    """Runs ``scenario`` for ``duration_s`` (default ``scenario.duration_s``), stopping at a fall.

    Args:
        meshcat: visualise (and record, if the caller started a recording) in this Meshcat.
        progress: optional callable ``progress(sim_time, duration)``, called every simulated 0.5 s.
    """
    duration = scenario.duration_s if duration_s is None else float(duration_s)
    builder = DiagramBuilder()
    walking = builder.AddNamedSystem("walking", build_walking_diagram(scenario, meshcat))
    loggers = {name: LogVectorOutput(walking.GetOutputPort(name), builder, CONTROL_PERIOD) for name in LOGGED_PORTS}
    diagram = builder.Build()
    plant = walking.GetSubsystemByName("plant")
    simulator = Simulator(diagram)
    fall = []
    simulator.set_monitor(_pelvis_monitor(plant, diagram, fall))
    simulator.Initialize()
    start = time.perf_counter()
    t = 0.0
    while t < duration and not fall:
        t = min(t + 0.5, duration)
        simulator.AdvanceTo(t)
        if progress is not None:
            progress(simulator.get_context().get_time(), duration)
    wall = time.perf_counter() - start
    context = simulator.get_context()
    logs = {name: logger.FindLog(context).data().T.copy() for name, logger in loggers.items()}
    times = loggers["com"].FindLog(context).sample_times().copy()
    plan = walking.GetSubsystemByName("planner").plan
    return SimulationResult(scenario, times, logs, bool(fall), fall[0] if fall else None, wall, plant, plan)
