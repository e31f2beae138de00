"""Simulate a scenario: the walking diagram, loggers, fall detection, a Meshcat recording."""

from __future__ import annotations

import dataclasses
import functools
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from dcm_drake.diagram import CONTROL_PERIOD, build_walking_diagram
from dcm_drake.robot import RobotInfo
from dcm_drake.scenarios import Scenario, resolve_for_robot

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
#: Logged too when the diagram has them (step adjuster, disturbance observer).
OPTIONAL_PORTS = ("perturbation_force", "dv_adj", "dcm_adj", "vrp_adj", "footstep_offsets", "phase_durations")

@dataclasses.dataclass
class SimulationResult:
    """What a simulation logged (at 1 kHz) and how it ended.

    ``logs[name]`` is a (n_samples, size) array for each of ``LOGGED_PORTS`` (and of the
    ``OPTIONAL_PORTS`` the diagram has), sampled at ``times``.
    ``fell`` / ``fall_time_s`` come from the plant's own state: the floating base lower than the
    robot description's ``fall_base_height_m`` or tilted more than its ``fall_tilt_rad``.
    """

    scenario: Scenario
    times: np.ndarray
    logs: dict
    fell: bool
    fall_time_s: float | None
    wall_time_s: float
    plant: object = dataclasses.field(repr=False, default=None)
    plan: object = dataclasses.field(repr=False, default=None)  # the WalkingPlan followed (as retimed)
    robot: RobotInfo | None = dataclasses.field(repr=False, default=None)
    interrupted: bool = False  # stopped by Ctrl-C before its end

    @property
    def simulated_s(self) -> float:
        return float(self.times[-1]) if self.times.size else 0.0

    @property
    def realtime_factor(self) -> float:
        return self.simulated_s / self.wall_time_s

    def body_positions(self, body_name: str) -> np.ndarray:
        """(n_samples, 3) world position of a body's origin, from the logged plant states."""
        return self.frame_positions(self.plant.GetBodyByName(body_name).body_frame())

    def sole_positions(self, side: str, samples=slice(None)) -> np.ndarray:
        """(n, 3) world position of the ``side`` ('left' or 'right') sole centre at the chosen samples."""
        return self.frame_positions(self.plant.GetFrameByName(self.robot.feet[side].sole_frame), samples)

    def frame_positions(self, frame, samples=slice(None)) -> np.ndarray:
        """(n, 3) world position of a frame's origin at the chosen samples of the logged states."""
        plant, context = self.plant, self.plant.CreateDefaultContext()
        positions = []
        for x in self.logs["plant_state"][samples]:
            plant.SetPositionsAndVelocities(context, x)
            positions.append(frame.CalcPoseInWorld(context).translation())
        return np.array(positions).reshape(-1, 3)

    @functools.cached_property
    def true_centroidal(self) -> tuple[np.ndarray, np.ndarray]:
        """``(com, com_velocity)``, (n_samples, 3) each, of the simulated robot itself: computed
        from the logged plant states with the simulated plant (its model error included), not
        what the controller estimated from its measurements and its model (``logs['com']``)."""
        plant, context = self.plant, self.plant.CreateDefaultContext()
        com, velocity = np.empty((len(self.times), 3)), np.empty((len(self.times), 3))
        for k, x in enumerate(self.logs["plant_state"]):
            plant.SetPositionsAndVelocities(context, x)
            com[k] = plant.CalcCenterOfMassPositionInWorld(context)
            velocity[k] = plant.CalcCenterOfMassTranslationalVelocityInWorld(context)
        return com, velocity

    @property
    def true_dcm(self) -> np.ndarray:
        """(n_samples, 3) DCM ``x + b xdot`` (1) of the simulated robot itself (see :attr:`true_centroidal`)."""
        com, velocity = self.true_centroidal
        return com + self.scenario.controller.b * velocity

    def dcm_error(self, reference: str = "dcm_ref", measured: bool = False) -> tuple[float, float]:
        """Horizontal DCM tracking error ``|xi - xi_ref|``: (RMS, max) [m] over the run, against the
        logged ``reference`` (the planned ``dcm_ref``, or ``dcm_adj``, the reference adapted to the
        step adjustments, which (41) tracks). ``xi`` is the robot's own (:attr:`true_dcm`), or with
        ``measured`` what the controller estimated (the logged ``dcm``; the same without model
        error and noise)."""
        dcm = self.logs["dcm"] if measured else self.true_dcm
        error = np.linalg.norm(dcm[:, :2] - self.logs[reference][:, :2], axis=1)
        return float(np.sqrt(np.mean(error**2))), float(error.max())

    def landing_errors(self, settle_s: float = 0.05) -> np.ndarray:
        """Horizontal distance [m] of each landed sole from its footstep, ``settle_s`` after
        touchdown (only footsteps whose touchdown the run reached). The footstep is the planned one,
        moved by the step adjuster's offset if it adjusted it."""
        start = self.scenario.walking.start_s
        index = {id(step): k for k, step in enumerate(self.plan.footsteps)}
        offsets = self.logs.get("footstep_offsets")
        errors = []
        for phase in self.plan.contact_schedule:
            if phase.swing_target is None:
                continue
            t = start + phase.end_s + settle_s
            if t > self.simulated_s:
                break
            sample = int(np.searchsorted(self.times, t))
            landed = self.sole_positions(phase.swing_side, slice(sample, sample + 1))[0]
            target = phase.swing_target.position.copy()
            if offsets is not None:
                k = index[id(phase.swing_target)]
                target += offsets[sample, 3 * k : 3 * k + 3]
            errors.append(np.linalg.norm(landed[:2] - target[:2]))
        return np.array(errors)

    def stance_slip(self, settle_s: float = 0.05) -> float:
        """Largest horizontal motion [m] of a sole while it stands: from ``settle_s`` after each
        touchdown (or the start) to its next lift-off (or the end of the run)."""
        start, worst = self.scenario.walking.start_s, 0.0
        for side in ("left", "right"):
            positions = self.sole_positions(side)
            stand_from = 0.0
            swings = [p for p in self.plan.contact_schedule if p.swing_side == side]
            for lift_off, touch_down in [(start + p.start_s, start + p.end_s + settle_s) for p in swings] + [(self.simulated_s, None)]:
                window = (self.times >= stand_from) & (self.times <= min(lift_off, self.simulated_s))
                if window.any():
                    drift = np.linalg.norm(positions[window, :2] - positions[window][0, :2], axis=1).max()
                    worst = max(worst, float(drift))
                if touch_down is None or touch_down > self.simulated_s:
                    break
                stand_from = touch_down
        return worst

    def summary(self) -> str:
        """A few lines: fell or not, distance walked, DCM tracking, landing accuracy, speed (all
        of the simulated robot's own state)."""
        com = self.true_centroidal[0]
        rms, worst = self.dcm_error()
        landing = self.landing_errors()
        lines = [
            f"scenario {self.scenario.name} on {self.scenario.robot}: "
            + (f"FELL at t = {self.fall_time_s:.2f} s" if self.fell else "did not fall")
            + (" (interrupted)" if self.interrupted else "")
            + f" ({self.simulated_s:.2f} s simulated)",
            f"distance walked (CoM, horizontal): {np.linalg.norm(com[-1, :2] - com[0, :2]):.3f} m",
            f"DCM tracking error: RMS {rms * 100:.2f} cm, max {worst * 100:.2f} cm",
            *(
                ["  against the reference adapted to the step adjustments: RMS {:.2f} cm, max {:.2f} cm".format(
                    *(100 * e for e in self.dcm_error("dcm_adj")))]
                if "dcm_adj" in self.logs
                else []
            ),
            (
                f"footstep landing error: mean {landing.mean() * 100:.2f} cm, max {landing.max() * 100:.2f} cm"
                f" over {landing.size} footsteps"
                if landing.size
                else "footstep landing error: no footsteps"
            ),
            f"stance foot slip: max {self.stance_slip() * 1000:.2f} mm",
            f"QP failures: {int(self.logs['qp_failures'][-1, 0])}",
            f"real-time factor: {self.realtime_factor:.2f}x ({self.wall_time_s:.1f} s wall)",
        ]
        return "\n".join(lines)


def _fall_monitor(plant, diagram, robot: RobotInfo, fall):
    base = plant.GetBodyByName(robot.base_body)
    start = base.floating_positions_start()  # [qw, qx, qy, qz, x, y, z] of the floating base
    min_height, max_tilt = robot.description.fall_base_height_m, robot.description.fall_tilt_rad

    def monitor(root_context):
        q = plant.GetPositions(plant.GetMyContextFromRoot(root_context))
        qw, qx, qy, qz = q[start : start + 4] / np.linalg.norm(q[start : start + 4])
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)  # z component of the base's z axis
        if q[start + 6] < min_height or cos_tilt < np.cos(max_tilt):
            fall.append(root_context.get_time())
            return EventStatus.ReachedTermination(diagram, "the robot fell")
        return EventStatus.Succeeded()

    return monitor


@dataclasses.dataclass
class SimulationSetup:
    """A simulation ready to run: the walking diagram inside ``diagram`` (with loggers), its
    ``simulator`` (monitored for falls: ``fall`` gets the fall time) and the ``loggers`` by port."""

    scenario: Scenario
    diagram: object
    walking: object
    simulator: Simulator
    loggers: dict
    fall: list
    robot: RobotInfo

    @property
    def plant(self):
        return self.walking.GetSubsystemByName("plant")

    def result(self, wall_time_s: float, interrupted: bool = False) -> SimulationResult:
        """What the loggers hold now, as a :class:`SimulationResult`."""
        context = self.simulator.get_context()
        logs = {name: logger.FindLog(context).data().T.copy() for name, logger in self.loggers.items()}
        times = self.loggers["com"].FindLog(context).sample_times().copy()
        plan = self.walking.GetSubsystemByName("planner").plan
        if self.walking.HasSubsystemNamed("step_adjuster"):  # the plan as retimed by step-timing adaptation
            adjuster = self.walking.GetSubsystemByName("step_adjuster")
            plan = adjuster.plan_in(adjuster.GetMyContextFromRoot(context))
        fell = bool(self.fall)
        return SimulationResult(self.scenario, times, logs, fell, self.fall[0] if fell else None, wall_time_s,
                                self.plant, plan, self.robot, interrupted)


def build_simulation(scenario: Scenario, meshcat=None, extend=None) -> SimulationSetup:
    """The scenario's walking diagram with a logger on each of ``LOGGED_PORTS`` (and the
    ``OPTIONAL_PORTS`` it has) at 1 kHz, in a Simulator that stops at a fall.

    ``extend(builder, walking)``, if given, adds and connects more systems before the build (e.g. a
    source for the walking diagram's ``applied_force`` input). The scenario is resolved for its
    robot first (:func:`~dcm_drake.scenarios.resolve_for_robot`)."""
    scenario = resolve_for_robot(scenario)  # the setup and result hold the values it runs with
    builder = DiagramBuilder()
    walking = builder.AddNamedSystem("walking", build_walking_diagram(scenario, meshcat))
    names = [*LOGGED_PORTS, *(name for name in OPTIONAL_PORTS if walking.HasOutputPort(name))]
    loggers = {name: LogVectorOutput(walking.GetOutputPort(name), builder, CONTROL_PERIOD) for name in names}
    if extend is not None:
        extend(builder, walking)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    fall = []
    robot = walking.GetSubsystemByName("whole_body_controller").robot
    simulator.set_monitor(_fall_monitor(walking.GetSubsystemByName("plant"), diagram, robot, fall))
    return SimulationSetup(scenario, diagram, walking, simulator, loggers, fall, robot)


def simulate(
    scenario: Scenario, duration_s: float | None = None, meshcat=None, progress=None, record: bool = False
) -> SimulationResult:
    """Runs ``scenario`` for ``duration_s`` (default ``scenario.duration_s``), stopping at a fall.

    Args:
        meshcat: visualise in this Meshcat.
        progress: optional callable ``progress(sim_time, duration)``, called every simulated 0.5 s.
        record: with ``meshcat``, record the run as a Meshcat animation (``meshcat.StaticHtml()``
            then gives a self-contained HTML file of it).

    Ctrl-C (KeyboardInterrupt) stops the run early: the result holds what was simulated, with
    ``interrupted`` set.
    """
    duration = scenario.duration_s if duration_s is None else float(duration_s)
    if not (np.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration_s must be positive and finite, got {duration_s}")
    setup = build_simulation(scenario, meshcat)
    simulator = setup.simulator
    visualizer = None
    if meshcat is not None and record:
        visualizer = setup.walking.GetSubsystemByName("meshcat_visualizer")
        visualizer.StartRecording()
    simulator.Initialize()
    start = time.perf_counter()
    t, interrupted = 0.0, False
    try:
        while t < duration and not setup.fall:
            t = min(t + 0.5, duration)
            simulator.AdvanceTo(t)
            if progress is not None:
                progress(simulator.get_context().get_time(), duration)
    except KeyboardInterrupt:  # keep what was simulated
        interrupted = True
    wall = time.perf_counter() - start
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    return setup.result(wall, interrupted)
