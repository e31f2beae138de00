# Does the pre-joint-limit QP give back the reference envelope? dir 0 and 90, adjust on, limits off.
scenario: walk_push_lateral
grid:
  step_adjustment: [true]
  controller.whole_body.joint_limit_horizon_s: [0.0]
push:
  directions_deg: [0, 90]
  phases: [0.5]
  bisect: {max_N_s: 60, iterations: 5, check: []}
