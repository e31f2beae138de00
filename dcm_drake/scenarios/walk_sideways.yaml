# Stand, 4 lateral steps to the left (the centre moves 0.1 m a step, the last closes), stand.
name: walk_sideways
description: 4 side steps to the left
duration_s: 8.0
walking:
  n_steps: 4
  step_length: 0.0
  lateral_step: 0.1
  step_width: 0.25
