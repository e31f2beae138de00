# Quiet standing for 10 s.
name: stand
description: quiet standing, 10 s
duration_s: 10.0
