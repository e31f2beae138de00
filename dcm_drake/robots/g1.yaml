# Unitree G1, 29 DoF (g1_29dof_rev_1_0.urdf from example-robot-data: pip install 'dcm_drake[robots]'):
# 33 kg, 1.3 m; legs (hip pitch/roll/yaw, knee, ankle pitch/roll), waist yaw/roll/pitch, 7-DoF
# arms. The URDF has no <transmission>: every joint's actuator comes from its <limit effort>
# (ankles 35 N m). Its four 5 mm spheres per foot are off-centre (5 cm behind the ankle, 12 cm in
# front) and not a rectangle; the sole frame is put in the middle of them, 3.5 cm below the ankle.
name: g1
model: package://example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf
package_map:
  example-robot-data: dist:example-robot-data/cmeel.prefix/share/example-robot-data
requires: dcm_drake[robots]
base_body: pelvis
feet:
  left:
    body: left_ankle_roll_link
    sole_frame: left_sole
    sole_xyz: [0.035, 0.0, -0.035]
    contact_points: [[0.085, -0.03], [0.085, 0.03], [-0.085, 0.025], [-0.085, -0.025]]
    leg_joints: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint, left_knee_joint, left_ankle_pitch_joint, left_ankle_roll_joint]
  right:
    body: right_ankle_roll_link
    sole_frame: right_sole
    sole_xyz: [0.035, 0.0, -0.035]
    contact_points: [[0.085, -0.03], [0.085, 0.03], [-0.085, 0.025], [-0.085, -0.025]]
    leg_joints: [right_hip_pitch_joint, right_hip_roll_joint, right_hip_yaw_joint, right_knee_joint, right_ankle_pitch_joint, right_ankle_roll_joint]
# No orientation task on the torso: its waist roll and pitch motors (35 N m) cannot hold it upright
# in the world against a push (they saturated, the torso task pulled the QP off the DCM law's
# force, and a 0.25 N s/kg lateral push in mid-swing was lost); the waist keeps its posture
# relative to the pelvis instead, whose orientation task holds the robot upright.
upper_body_frames: []
standing:
  joint_angles:
    # Knees bent 1.0 rad: hip-to-ankle is 88 % of the stretched leg, as for our humanoid (with
    # 0.5 rad, 97 %, the stance knee hit its stop at the end of each step and the robot fell).
    # hip + knee + ankle pitch = 0 keeps the soles level; the hip/ankle split puts the CoM over
    # the middle of the soles.
    left_hip_pitch_joint: -0.4959
    right_hip_pitch_joint: -0.4959
    left_knee_joint: 1.0
    right_knee_joint: 1.0
    left_ankle_pitch_joint: -0.5041
    right_ankle_pitch_joint: -0.5041
    left_shoulder_roll_joint: 0.2
    right_shoulder_roll_joint: -0.2
    left_elbow_joint: 0.6
    right_elbow_joint: 0.6
add_missing_actuators: true
contact:
  sphere_radius_m: 0.005
reach:  # our humanoid's scaled by the legs (0.6 m vs 0.86 m)
  max_forward_m: 0.32
  max_backward_m: 0.21
  min_width_m: 0.1
  max_width_m: 0.35
  max_turn_rad: 0.8
  max_rise_m: 0.15
step_length_m: 0.15
swing_apex_m: 0.05
fall_base_height_m: 0.45
fall_tilt_rad: 1.0
whole_body:
  # The base held upright harder than our humanoid's push scenarios do (2): with the torso task
  # gone, the pelvis task alone keeps the light upper body over the hips; at 2 the pelvis rolled
  # and a 0.25 N s/kg push towards the stance foot in mid-swing was lost, at 5 it is caught.
  pelvis_weight: 5.0
