# Flat floor, fast steps: Ts = 1 s (the paper's slowest is 5 s, Fig. 9 uses 2 s).
name: fast-flat
description: Flat floor, Ts = 1 s.
terrain: []
node_parameters:
  gait.single_support_duration: 1.0   # Ts, s
  gait.double_support_duration: 0.5   # Td, s: step period 1.5 s (the default 1.0 s gives 2 s);
                                      # open loop, joint speeds peak at 4.4 rad/s (limit 6.5)
  gait.step_length: 0.10              # Ls, m
command:
  steps: 10
run:
  duration_s: 30.0
  settle_s: 1.0
seed: 3
