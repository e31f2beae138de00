"""A baseline to measure against: the bare plant holding the stance with a stiff C++ joint PD."""

from __future__ import annotations

import numpy as np
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from dcm_drake.robot import build_plant, standing_positions


def pd_standing_diagram():
    """Bare plant holding the nominal stance with a stiff joint PD (C++ ``PidController``).

    Returns ``(diagram, plant, scene_graph, q0)``; the caller sets the plant's initial positions.
    Ankle stiffness must exceed ~m g h (76 kg * 9.81 * 0.85 m ~ 630 N m/rad) or the pose topples.
    """
    builder = DiagramBuilder()
    plant, scene_graph, instance = build_plant(builder)
    q0 = standing_positions(plant, instance)
    nq, nu = plant.num_positions(), plant.num_actuators()
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    # Rows pick each actuated joint's position and velocity from the plant state, in actuator
    # order, so the PID output is directly the actuation vector.
    projection = np.zeros((2 * nu, plant.num_multibody_states()))
    for row, actuator in enumerate(actuators):
        projection[row, actuator.joint().position_start()] = 1.0
        projection[nu + row, nq + actuator.joint().velocity_start()] = 1.0
    is_arm = np.array([a.name().endswith(("shoulder_pitch", "shoulder_roll", "elbow")) for a in actuators])
    # Legs/torso: kp well above m g h; kd = 200 damps the ~1 Hz sagittal sway that the initial
    # settling into contact excites (kd = 40 still sways at 1.5 s). Explicit PD stays stable at
    # 1 ms because the reflected rotor inertia (0.1-0.3 kg m^2) bounds kd dt / I below 2.
    kp = np.where(is_arm, 300.0, 2000.0)
    kd = np.where(is_arm, 10.0, 200.0)
    pid = builder.AddSystem(PidController(projection, kp, np.zeros(nu), kd))
    q_desired = projection[:nu, :nq] @ q0
    desired = builder.AddSystem(ConstantVectorSource(np.r_[q_desired, np.zeros(nu)]))
    builder.Connect(plant.get_state_output_port(), pid.get_input_port_estimated_state())
    builder.Connect(desired.get_output_port(), pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(), plant.get_actuation_input_port(instance))
    return builder.Build(), plant, scene_graph, q0
