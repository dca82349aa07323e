# Flat floor, fast steps: Ts = 1 s (the paper's slowest is 5 s, Fig. 9 uses 2 s).
name: fast-flat
description: Flat floor, Ts = 1 s.
terrain: []
node_parameters:
  gait.single_support_duration: 1.0   # Ts, s
  gait.step_length: 0.10              # Ls, m
command:
  steps: 10
run:
  duration_s: 30.0
  settle_s: 1.0
seed: 3
