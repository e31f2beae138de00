# Stand, walk 10 footsteps of 0.25 m (the last one closes beside the other foot), stand.
name: walk_forward
description: walk 10 footsteps of 0.25 m forward
duration_s: 14.0
walking:
  n_steps: 10
  step_length: 0.25
