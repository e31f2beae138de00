# Walking forward, pushed towards the stance side at the pelvis (24 N s: 240 N for 0.1 s, 0.32 N s/kg)
# early in a left single support (20 % into it), with the right foot on the ground: the left foot
# cannot step across it, so step adjustment alone (the paper's fixed timing, step_adjuster.timing.
# enabled: false) falls. Step-timing adaptation lands the left foot early beside the right one and
# hurries the right foot out to the right.
name: walk_push_inward
description: walking, pushed towards the stance foot (24 N s); caught by step-timing adaptation
duration_s: 9.0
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
    start_s: 4.66
    duration_s: 0.1
    force_N: [0.0, -240.0, 0.0]
