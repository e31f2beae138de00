# 60 s of walking: 56 footsteps of 0.2 m, then stand.
name: walk_long
description: 60 s of walking, 56 footsteps of 0.2 m
duration_s: 62.0
walking:
  n_steps: 56
  step_length: 0.2
