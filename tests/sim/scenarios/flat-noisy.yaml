# Flat floor with noisy force sensors (0.1 N standard deviation per sensor, seeded).
name: flat-noisy
description: Flat floor, default gait, 0.1 N sensor noise.
terrain: []
node_parameters: {}
command:
  steps: 10
run:
  duration_s: 60.0
  settle_s: 1.0
sensors:
  noise_sigma_n: 0.1
seed: 4
