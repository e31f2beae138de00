# The paper's Fig. 2 situation: walking forward, pushed sideways at the pelvis (25 N s: 250 N for
# 0.1 s, 0.33 N s/kg) in the middle of a left single support; the left foot steps out to catch it.
# Step adjustment on; with step_adjustment: false (force modulation alone) the robot falls.
name: walk_push_lateral
description: walking, pushed sideways at the pelvis (25 N s, the paper's Fig. 2); step adjustment on
duration_s: 11.0
step_adjustment: true
walking:
  n_steps: 8
  step_length: 0.2
  swing_apex_m: 0.09  # a higher swing: the moved foot must not touch down early
  swing_land_s: 0.1  # ... and ends its sideways travel 0.1 s before touchdown, to land at rest
controller:
  whole_body:
    swing_weight: 30.0  # tracks a moved target closely (10: 2 cm behind, 3 mm low at touchdown)
    pelvis_weight: 2.0  # the upper body stays nearer upright through hurried steps (1: rolls 0.5 rad)
    torso_weight: 2.0
pushes:
  - body: pelvis
    start_s: 4.85
    duration_s: 0.1
    force_N: [0.0, 250.0, 0.0]
