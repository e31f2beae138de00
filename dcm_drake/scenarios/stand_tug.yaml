# Tug of war: standing, pulled forward at the pelvis by 20 % of the body weight (148 N), ramped
# up over 2 s and held 10 s; the robot leans back against it.
name: stand_tug
description: "tug of war: standing, pulled forward by 20 % of the weight for 10 s"
duration_s: 15.0
disturbance_observer: true
pushes:
  - body: pelvis
    start_s: 1.0
    duration_s: 14.0
    ramp_s: 2.0
    force_N: [148.3, 0.0, 0.0]
