# The paper's test: standing, a force at the pelvis ramped from 0 to 15 % of the body weight
# (0.15 * 75.6 kg * 9.81 = 111 N, forward) over 6 s, held 4 s, ramped down over 6 s. The
# disturbance observer estimates it and the robot leans against it.
name: stand_sustained_push
description: standing, a forward pull ramped to 15 % of the weight; the observer leans against it
duration_s: 18.0
disturbance_observer: true
pushes:
  - body: pelvis
    start_s: 1.0
    duration_s: 16.0
    ramp_s: 6.0
    force_N: [111.2, 0.0, 0.0]
