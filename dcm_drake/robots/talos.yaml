# PAL Robotics Talos (talos_reduced.urdf from example-robot-data: pip install 'dcm_drake[robots]'):
# 90 kg, 1.75 m, 32 joints (legs 6, torso 2, arms 7, head 2, grippers 1 each). The URDF declares
# actuators for 24 of them; the other 8 (torso, head, wrists, ...) get theirs from <limit effort>.
# Its mesh collisions are dropped; each sole touches the ground at the corners of the 0.21 m x
# 0.13 m sole box of the talos_reduced_box variant.
name: talos
model: package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf
package_map:
  example-robot-data: dist:example-robot-data/cmeel.prefix/share/example-robot-data
requires: dcm_drake[robots]
base_body: base_link
feet:
  left:
    body: left_sole_link
    sole_frame: left_sole_link
    contact_points: [[0.105, -0.065], [0.105, 0.065], [-0.105, 0.065], [-0.105, -0.065]]
    leg_joints: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint, leg_left_6_joint]
  right:
    body: right_sole_link
    sole_frame: right_sole_link
    contact_points: [[0.105, -0.065], [0.105, 0.065], [-0.105, 0.065], [-0.105, -0.065]]
    leg_joints: [leg_right_1_joint, leg_right_2_joint, leg_right_3_joint, leg_right_4_joint, leg_right_5_joint, leg_right_6_joint]
upper_body_frames: [torso_2_link]
standing:
  srdf: package://example-robot-data/robots/talos_data/srdf/talos.srdf
  srdf_state: half_sitting
  joint_angles:
    leg_left_6_joint: 0.0   # half_sitting rolls the ankles 1.7 mrad
    leg_right_6_joint: 0.0
    # Hip and ankle pitch 10.5 mrad more back/forward than half_sitting (their sum, and so the
    # level soles, unchanged): the CoM then stands over the middle of the soles (it was 5.7 mm
    # ahead).
    leg_left_3_joint: -0.4219
    leg_right_3_joint: -0.4219
    leg_left_5_joint: -0.4375
    leg_right_5_joint: -0.4375
add_missing_actuators: true
reach:  # our humanoid's scaled by the legs (0.705 m vs 0.86 m)
  max_forward_m: 0.37
  max_backward_m: 0.25
  min_width_m: 0.12
  max_width_m: 0.42
  max_turn_rad: 0.8
  max_rise_m: 0.2
step_length_m: 0.2
swing_apex_m: 0.06
fall_base_height_m: 0.6
fall_tilt_rad: 1.0
