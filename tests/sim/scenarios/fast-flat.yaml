# Flat floor, fast steps: Ts = 1 s (the paper's slowest is 5 s, Fig. 9 uses 2 s).
name: fast-flat
description: Flat floor, Ts = 1 s.
terrain: []
node_parameters:               # provisional names (see flat.yaml)
  gait.ts: 1.0
  gait.ls: 0.10
command:
  steps: 10
run:
  duration_s: 30.0
  settle_s: 1.0
seed: 3
