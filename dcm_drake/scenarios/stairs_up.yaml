# Climb 3 stairs of 0.10 m rise and 0.30 m tread (then close the feet on the top stair).
# The 3-D VRP follows the footstep heights. Stair k (k = 1..3) is a box from x = 0.3 k - 0.15 m
# to x = 1.5 m, 0.1 k high.
name: stairs_up
description: climb 3 stairs of 0.10 m
duration_s: 9.0
walking:
  n_steps: 4
  step_length: 0.3
  step_height: 0.1
  single_support_s: 1.0
  swing_apex_m: 0.04
  swing_lift_s: 0.25
terrain:
  - {center: [0.825, 0.0, 0.05], size: [1.35, 1.0, 0.1]}
  - {center: [0.975, 0.0, 0.1], size: [1.05, 1.0, 0.2]}
  - {center: [1.125, 0.0, 0.15], size: [0.75, 1.0, 0.3]}
