# Standing, pushed at the pelvis: 15 N s forward, then 20 N s sideways (each 0.1 s of constant
# force). Recovered by force modulation only (no step).
name: stand_push
description: standing, pushed 15 N s forward and 20 N s sideways at the pelvis
duration_s: 6.0
pushes:
  - body: pelvis
    start_s: 1.0
    duration_s: 0.1
    force_N: [150.0, 0.0, 0.0]
  - body: pelvis
    start_s: 3.5
    duration_s: 0.1
    force_N: [0.0, 200.0, 0.0]
