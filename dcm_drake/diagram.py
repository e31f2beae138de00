"""``build_walking_diagram``: the humanoid, its planner and controllers, wired into one Drake Diagram.

The ``MakeHardwareStation`` idiom: a function from a :class:`~dcm_drake.scenarios.Scenario` to a
``Diagram`` with named subsystems and exported ports, which the caller adds to its own builder
(with loggers, visualisers, ...) or simulates directly::

    plant --plant_state--> sensor --measured_state--> estimator --dcm--> dcm_tracking --vrp_cmd--> whole_body_controller
      ^                                           ^  dcm_ref, vrp_ref          |  joint_torques
      |                                       planner --contact_state, foot_refs, torso_rpy_ref-->
      +------------------------------------------------------------------------+
    pushes --spatial_forces--> plant

The simulated ``plant`` is the scenario's robot with its ``model_error``; the estimator, the
whole-body controller and the observer use a model of their own (the robot description's,
:func:`~dcm_drake.robot.build_controller_plant`, outside the diagram), and read the state the
``sensor`` passes on (the scenario's ``sensing``: noise, latency). With exact sensing (the default)
there is no ``sensor``: they read the plant state itself, and ``measured_state`` is ``plant_state``.

Subsystems: ``plant``, ``scene_graph``, ``sensor`` (unless the sensing is exact), ``planner``, ``estimator``, ``dcm_tracking``,
``whole_body_controller``, ``pushes``. Exported outputs: ``plant_state``, ``measured_state``, ``com``,
``com_velocity``, ``dcm``, ``dcm_ref``, ``vrp_ref``, ``vrp_cmd``, ``com_ref``, ``contact_state``,
``foot_refs``, ``joint_torques``, ``contact_force_cmd``, ``qp_failures``, ``push_force``,
``contact_results``. Exported input (optional: zero when not connected): ``applied_force`` (3, a
world force [N] on the pelvis, e.g. a live session's pushes).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource

from dcm_drake.method.preview import DcmTrajectory
from dcm_drake.method.swing import SwingParams
from dcm_drake.method.walking_plan import (
    ContactPhase,
    Footstep,
    GaitTiming,
    WalkingPlan,
    plan_from_footsteps,
    plan_walk,
)
from dcm_drake.robot import RobotInfo, build_controller_plant, build_robot_plant
from dcm_drake.scenarios import GRAVITY, Scenario, resolve_for_robot
from dcm_drake.systems.disturbance_observer import DisturbanceObserver
from dcm_drake.systems.centroidal import CentroidalStateEstimator, MeasuredKinematics
from dcm_drake.systems.dcm_tracking import DcmTrackingController
from dcm_drake.systems.meshcat_overlay import POINTS, MeshcatOverlay
from dcm_drake.systems.planner import DcmPlanner
from dcm_drake.systems.pushes import ExternalPushes
from dcm_drake.systems.sensor import StateSensor
from dcm_drake.systems.step_adjuster import StepAdjuster
from dcm_drake.systems.whole_body_controller import WholeBodyController

CONTROL_PERIOD = 1e-3  # s: the planner and whole-body controller update at 1 kHz


def initial_feet(plant, q0, robot: RobotInfo) -> dict:
    """``{'left': Footstep, 'right': Footstep}`` of the sole frames at the plant positions ``q0``."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    feet = {}
    for side in ("left", "right"):
        pose = plant.GetFrameByName(robot.feet[side].sole_frame).CalcPoseInWorld(context)
        rotation = pose.rotation().matrix()
        feet[side] = Footstep(side, pose.translation(), float(np.arctan2(rotation[1, 0], rotation[0, 0])))
    return feet


def standing_plan(feet: dict, dz_vrp: float, duration_s: float = 1.0) -> WalkingPlan:
    """A plan that stands still: VRP and DCM at rest ``dz_vrp`` above the middle of the feet."""
    vrp = 0.5 * (feet["left"].position + feet["right"].position) + [0.0, 0.0, dz_vrp]
    trajectory = DcmTrajectory([vrp, vrp], [duration_s], np.sqrt(dz_vrp / GRAVITY), order=5)
    schedule = (ContactPhase(0.0, duration_s, "double"),)
    return WalkingPlan(trajectory, (), dict(feet), dict(feet), schedule, GaitTiming(), dz_vrp)


def make_walking_plan(scenario: Scenario, feet: dict, robot: RobotInfo) -> WalkingPlan:
    """The scenario's :class:`WalkingPlan`, starting from where the feet stand.

    ``scenario`` is resolved for ``robot`` (:func:`~dcm_drake.scenarios.resolve_for_robot`, as
    :func:`build_walking_diagram` does first). The footsteps follow :func:`plan_walk` from the
    middle of the feet with the scenario's step length and width, checked against the robot's
    reach; the plan itself starts from the feet where they really stand."""
    walking, dz_vrp, limits = scenario.walking, scenario.controller.dz_vrp, robot.description.reach
    if walking.n_steps == 0:
        return standing_plan(feet, dz_vrp)
    timing = GaitTiming(
        walking.single_support_s, walking.double_support_s, walking.initial_transfer_s, walking.final_transfer_s
    )
    pattern = plan_walk(
        walking.n_steps,
        step_length=walking.step_length,
        step_width=walking.step_width,
        step_height=walking.step_height,
        turn_per_step=walking.turn_per_step,
        lateral_step=walking.lateral_step,
        timing=timing,
        order=walking.order,
        dz_vrp=dz_vrp,
        first_swing=walking.first_swing or None,
        start_position=0.5 * (feet["left"].position + feet["right"].position),
        start_yaw=0.5 * (feet["left"].yaw + feet["right"].yaw),
        ss_vrp_travel=walking.ss_vrp_travel,
        limits=limits,
    )
    return plan_from_footsteps(
        pattern.footsteps, feet["left"], feet["right"], timing, dz_vrp, walking.order, walking.ss_vrp_travel,
        limits=limits,
    )


def _measured_state(builder, state, model_plant, sensing):
    """The port the controllers read the state from: a ``sensor`` adding the scenario's noise and
    latency to the true state, or with exact sensing the plant's state port itself (a sensor
    would pass it on unchanged, at a Python callback a tick)."""
    if sensing.is_exact:
        return state
    sensor = builder.AddNamedSystem("sensor", StateSensor(model_plant, sensing, CONTROL_PERIOD))
    builder.Connect(state, sensor.GetInputPort("plant_state"))
    return sensor.GetOutputPort("measured_state")


def _add_disturbance_observer(builder, scenario, estimator, tracking, controller):
    """(42)-(49): estimate the perturbing force from momentum, shift the references against it and
    compensate it in the contact forces. The horizontal axes with ``disturbance_observer``; the
    vertical one unless its gain is 0 (a mass error). Returns the estimate's output port."""
    mass, gains = estimator.mass, scenario.controller.observer_gains(scenario.disturbance_observer)
    observer = builder.AddNamedSystem(
        "disturbance_observer", DisturbanceObserver(mass, gains[0] if len(set(gains)) == 1 else gains, CONTROL_PERIOD)
    )
    builder.Connect(estimator.GetOutputPort("com_velocity"), observer.GetInputPort("com_velocity"))
    # The known force on the CoM: the commanded contact forces plus gravity.
    known = builder.AddNamedSystem("known_force", Adder(2, 3))
    gravity = builder.AddNamedSystem("gravity_force", ConstantVectorSource([0.0, 0.0, -GRAVITY * mass]))
    builder.Connect(controller.GetOutputPort("contact_force_cmd"), known.get_input_port(0))
    builder.Connect(gravity.get_output_port(), known.get_input_port(1))
    builder.Connect(known.get_output_port(), observer.GetInputPort("known_force"))
    estimate = observer.GetOutputPort("perturbation_force")
    builder.Connect(estimate, tracking.GetInputPort("perturbation_force"))  # shift (47)-(49)
    builder.Connect(estimate, controller.GetInputPort("perturbation_force"))  # compensation
    return estimate


def sole_outlines(robot: RobotInfo) -> dict:
    """Per side, the sole outline (the contact points in convex order, (k, 3), z = 0) in that foot's
    sole frame, the frame footsteps give the pose of: what the overlay draws each footstep as."""
    return {side: np.column_stack([foot.outline, np.zeros(len(foot.outline))]) for side, foot in robot.feet.items()}


def _add_meshcat(builder, scene_graph, meshcat, plan, scenario, exports, pushes, robot):
    """The robot (``meshcat_visualizer``) and the overlay of footsteps, DCM, VRP, CoM, forces."""
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration)
    )
    visualizer.set_name("meshcat_visualizer")
    # The estimate is drawn with the disturbance observer (its vertical axis alone, a mass error,
    # runs in every scenario and is not drawn).
    adjusted, estimate = "footstep_offsets" in exports, scenario.disturbance_observer
    overlay = builder.AddNamedSystem("meshcat_overlay", MeshcatOverlay(
        meshcat, plan, len(scenario.pushes) + 1, sole_outlines(robot), scenario.controller.dz_vrp,
        footstep_offsets=adjusted, estimate=estimate))
    for name in [*POINTS, *(["footstep_offsets"] if adjusted else []), *(["perturbation_force"] if estimate else [])]:
        builder.Connect(exports[name], overlay.GetInputPort(name))
    builder.Connect(pushes.GetOutputPort("force_on_body"), overlay.GetInputPort("push_arrows"))


def build_walking_diagram(scenario: Scenario, meshcat=None, plant_config: MultibodyPlantConfig | None = None):
    """Builds the scenario's Diagram (see the module docstring); the plant starts standing.

    Args:
        scenario: what to simulate.
        meshcat: a ``pydrake.geometry.Meshcat`` to visualise in (None: no visualisation).
        plant_config: overrides :func:`dcm_drake.robot.make_plant_config`.
    """
    scenario = resolve_for_robot(scenario)  # fills what it leaves to the robot
    scenario.validate()
    builder = DiagramBuilder()
    # The controller's own model (the description's); the simulated robot may differ from it.
    model = build_controller_plant(scenario.robot)
    made = build_robot_plant(builder, scenario.robot, plant_config, scenario.friction, scenario.terrain,
                             scenario.model_error, model=model)
    plant, scene_graph, robot = made.plant, made.scene_graph, model.info

    b = scenario.controller.b
    plan = make_walking_plan(scenario, initial_feet(plant, made.q0, robot), robot)
    swing = SwingParams(scenario.walking.swing_apex_m, scenario.walking.swing_lift_s, scenario.walking.swing_land_s)
    planner = builder.AddNamedSystem(
        "planner", DcmPlanner(plan, swing, period=CONTROL_PERIOD, start_time_s=scenario.walking.start_s)
    )
    # One evaluation of the model per measured state, shared by the estimator and the controller.
    kinematics = MeasuredKinematics(model.plant)
    estimator = builder.AddNamedSystem("estimator", CentroidalStateEstimator(model.plant, b, kinematics))
    tracking = builder.AddNamedSystem(
        "dcm_tracking", DcmTrackingController(b, scenario.controller.k_xi, mass=estimator.mass,
                                               shift_axes=(True, True, scenario.controller.observer_vertical_shift))
    )
    params = dataclasses.replace(scenario.controller.whole_body, b=b)
    controller = builder.AddNamedSystem(
        "whole_body_controller", WholeBodyController(model.plant, params, robot=robot, period=CONTROL_PERIOD,
                                                     kinematics=kinematics)
    )
    pushes = builder.AddNamedSystem("pushes", ExternalPushes(plant, scenario.pushes))

    state = plant.get_state_output_port()
    builder.Connect(state, pushes.GetInputPort("plant_state"))
    measured = _measured_state(builder, state, model.plant, scenario.sensing)
    for system in (estimator, controller):
        builder.Connect(measured, system.GetInputPort("plant_state"))
    builder.Connect(estimator.GetOutputPort("dcm"), tracking.GetInputPort("dcm"))
    references = {name: planner.GetOutputPort(name) for name in ("dcm_ref", "vrp_ref")}
    adjuster = None
    if scenario.step_adjustment:
        # (41): track the references adapted to the footstep adjustments, which move the swing foot.
        adjuster = builder.AddNamedSystem(
            "step_adjuster",
            StepAdjuster(plan, robot.description.reach, period=CONTROL_PERIOD, start_time_s=scenario.walking.start_s,
                         freeze_s=max(0.1, scenario.walking.swing_land_s),  # the foot cannot follow later
                         shift_following=scenario.step_adjuster.shift_following,
                         blend_s=scenario.step_adjuster.blend_s, k_xi=scenario.controller.k_xi,
                         timing=scenario.step_adjuster.timing),  # (timing.enabled: false turns it off)
        )
        builder.Connect(estimator.GetOutputPort("dcm"), adjuster.GetInputPort("dcm"))
        for name in ("footstep_offsets", "phase_durations"):
            builder.Connect(adjuster.GetOutputPort(name), planner.GetInputPort(name))
        references = {"dcm_ref": adjuster.GetOutputPort("dcm_adj"), "vrp_ref": adjuster.GetOutputPort("vrp_adj")}
    for name, port in references.items():
        builder.Connect(port, tracking.GetInputPort(name))
    builder.Connect(tracking.GetOutputPort("vrp_cmd"), controller.GetInputPort("vrp_cmd"))
    for name in ("contact_state", "foot_refs", "torso_rpy_ref"):
        builder.Connect(planner.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(controller.GetOutputPort("joint_torques"), plant.get_actuation_input_port())
    builder.Connect(pushes.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())

    exports = {
        "plant_state": state,
        "measured_state": measured,
        "com": estimator.GetOutputPort("com"),
        "com_velocity": estimator.GetOutputPort("com_velocity"),
        "dcm": estimator.GetOutputPort("dcm"),
        "dcm_ref": planner.GetOutputPort("dcm_ref"),
        "vrp_ref": planner.GetOutputPort("vrp_ref"),
        "com_ref": planner.GetOutputPort("com_ref"),
        "vrp_cmd": tracking.GetOutputPort("vrp_cmd"),
        "contact_state": planner.GetOutputPort("contact_state"),
        "foot_refs": planner.GetOutputPort("foot_refs"),
        "joint_torques": controller.GetOutputPort("joint_torques"),
        "contact_force_cmd": controller.GetOutputPort("contact_force_cmd"),
        "qp_failures": controller.GetOutputPort("qp_failures"),
        "push_force": pushes.GetOutputPort("total_force"),
        "contact_results": plant.get_contact_results_output_port(),
    }
    if scenario.disturbance_observer or scenario.controller.observer_vertical_gain > 0.0:
        exports["perturbation_force"] = _add_disturbance_observer(
            builder, scenario, estimator, tracking, controller
        )
    if adjuster is not None:
        for name in ("dv_adj", "dcm_adj", "vrp_adj", "d_phi", "footstep_offsets", "phase_durations"):
            exports[name] = adjuster.GetOutputPort(name)
    for name, port in exports.items():
        builder.ExportOutput(port, name)

    builder.ExportInput(pushes.GetInputPort("applied_force"), "applied_force")
    if meshcat is not None:
        _add_meshcat(builder, scene_graph, meshcat, plan, scenario, exports, pushes, robot)
    diagram = builder.Build()
    diagram.set_name(f"walking_diagram[{scenario.name}]")
    return diagram
