# Stand, turn 90 degrees to the left over 6 footsteps (18 degrees each, the last closes), stand.
name: walk_turn
description: turn 90 degrees to the left in 6 footsteps
duration_s: 10.0
walking:
  n_steps: 6
  step_length: 0.1
  turn_per_step: 0.3141592653589793
