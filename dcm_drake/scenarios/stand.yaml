# Quiet standing for 10 s.
name: stand
duration_s: 10.0
