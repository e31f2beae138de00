# Shift the CoM over the left foot, lift the right foot 5 cm, hold it up 5 s, put it down:
# one step in place with a 7 s single support (1 s lift, 5 s hold, 1 s lower).
name: stand_one_leg
description: CoM over the left foot, right foot 5 cm up for 5 s, down again
duration_s: 12.0
walking:
  n_steps: 1
  step_length: 0.0
  first_swing: right
  initial_transfer_s: 2.0
  single_support_s: 7.0
  final_transfer_s: 2.0
  swing_apex_m: 0.05
  swing_lift_s: 1.0
