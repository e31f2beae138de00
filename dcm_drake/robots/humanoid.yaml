# Our own Toro-sized humanoid (models/humanoid.urdf): 75.6 kg, 1.71 m, pelvis floating base, two
# 6-DoF legs, a torso yaw joint, 3-DoF arms. Contact: the URDF's own four r = 0.01 m spheres per
# foot, whose lowest points are the sole corners (the contact points below).
name: humanoid
model: package://dcm_drake_models/humanoid.urdf
package_map:
  dcm_drake_models: module:dcm_drake.models
base_body: pelvis
feet:
  left:
    body: l_foot
    sole_frame: l_sole
    sole_xyz: [0.02, 0.0, -0.09]
    # Counter-clockwise from above, from the front-right corner: the sole is 0.22 m x 0.11 m.
    contact_points: [[0.11, -0.055], [0.11, 0.055], [-0.11, 0.055], [-0.11, -0.055]]
    leg_joints: [l_hip_yaw, l_hip_roll, l_hip_pitch, l_knee, l_ankle_pitch, l_ankle_roll]
  right:
    body: r_foot
    sole_frame: r_sole
    sole_xyz: [0.02, 0.0, -0.09]
    contact_points: [[0.11, -0.055], [0.11, 0.055], [-0.11, 0.055], [-0.11, -0.055]]
    leg_joints: [r_hip_yaw, r_hip_roll, r_hip_pitch, r_knee, r_ankle_pitch, r_ankle_roll]
upper_body_frames: [torso]
standing:
  # Knees bent 0.98 rad: the hip-pitch-axis-to-ankle distance is 88 % of the stretched leg (room to
  # stretch in long steps and on stairs). hip_pitch + ankle_pitch = knee keeps the pelvis upright
  # and the soles flat; the 0.503/0.477 split puts the CoM over the sole centres.
  joint_angles:
    l_hip_pitch: 0.503
    r_hip_pitch: 0.503
    l_knee: 0.98
    r_knee: 0.98
    l_ankle_pitch: 0.477
    r_ankle_pitch: 0.477
    l_elbow: 0.30
    r_elbow: 0.30
contact:
  use_model: true
reach:
  max_forward_m: 0.45
  max_backward_m: 0.30
  min_width_m: 0.12
  max_width_m: 0.50
  max_turn_rad: 0.8
  max_rise_m: 0.25
step_length_m: 0.2
swing_apex_m: 0.06
fall_base_height_m: 0.6
fall_tilt_rad: 1.0
