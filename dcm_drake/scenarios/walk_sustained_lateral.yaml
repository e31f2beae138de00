# Walking forward while pushed sideways at the pelvis by 10 % of the body weight (74 N), ramped
# up over 2 s before the first step and held to the end.
name: walk_sustained_lateral
description: walking while pulled sideways by 10 % of the weight; observer on
duration_s: 13.0
disturbance_observer: true
walking:
  n_steps: 8
  step_length: 0.2
  start_s: 3.0
pushes:
  - body: pelvis
    start_s: 0.5
    duration_s: 14.0
    ramp_s: 2.0
    force_N: [0.0, 74.2, 0.0]
