# Walking forward, pushed backward at the pelvis (30 N s: 300 N for 0.1 s) in the middle of a left single
# support. Step adjustment on; compare with step_adjustment: false (force modulation alone).
name: walk_push_backward
description: walking, pushed backward at the pelvis (30 N s); step adjustment on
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
    force_N: [-300.0, 0.0, 0.0]
