"""A baseline to measure against: the bare plant holding its standing pose with Drake's own joint PD."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from dcm_drake.robot import build_robot_plant

#: Joint stiffness per N m of the actuator's effort limit [1/rad], and the damping ratio kd / kp [s].
KP_PER_EFFORT = 10.0
KD_PER_KP = 0.1


def pd_standing_diagram(robot="humanoid"):
    """Bare plant holding the standing pose with MultibodyPlant's built-in joint PD (C++, implicit
    in SAP, so no Python in the loop): kp = 10 x each actuator's effort limit, kd = kp / 10.

    Returns ``(diagram, plant, scene_graph, q0)``; the caller sets the plant's initial positions.
    The ankle stiffness must exceed ~m g h (our humanoid: 76 kg * 9.81 * 0.85 m ~ 630 N m/rad
    against 1500) or the pose topples. These gains hold our humanoid, Talos and G1, where the
    same gains as an explicit PID (a Python or ``PidController`` actuation input) make the
    lighter-limbed G1 and Talos unstable at 1 ms (measured, ``ROBOTS.md``).
    """
    builder = DiagramBuilder()
    made = build_robot_plant(builder, robot)
    plant, instance, q0 = made.plant, made.instance, made.q0
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    for actuator in actuators:
        kp = KP_PER_EFFORT * actuator.effort_limit()
        actuator.set_controller_gains(PdControllerGains(p=kp, d=KD_PER_KP * kp))
    # Desired state in actuator order: positions then velocities.
    q_desired = [q0[actuator.joint().position_start()] for actuator in actuators]
    desired = builder.AddSystem(ConstantVectorSource(np.r_[q_desired, np.zeros(len(actuators))]))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(instance))
    return builder.Build(), plant, made.scene_graph, q0
