# Random versions of paper experiment 2 (issue 14): 4-8 foot-sized blocks 10 x 8 x 2 cm, their
# centres uniformly at random 15-80 cm ahead and within +-15 cm of the walking line (the foot
# tracks are at y = +-0.056), random yaw, not overlapping; the gait of paper-exp2.yaml (Ts 5 s,
# Td 2 s, Ls 10 cm, swing 5 cm). The seed (run_scenario --seed N) draws the layout.
# Crossed = 10 true steps without a fall (report.py, "Ground truth").
name: blocks2
description: 4-8 random 10x8x2 cm blocks 15-80 cm ahead, random yaw; Ts 5 s, Td 2 s, swing 5 cm.
random_terrain:
  - kind: blocks
    name: b
    count: [4, 8]
    length_m: 0.10
    width_m: 0.08
    height_m: 0.02
    yaw_deg: [-180, 180]
    region: {x_m: [0.15, 0.80], y_m: [-0.15, 0.15]}
    footprint_x_min_m: 0.08      # the start position stays clear (toes at x = 0.05)
    overlap: false
node_parameters:
  gait.single_support_duration: 5.0
  gait.double_support_duration: 2.0
  gait.step_length: 0.10
  gait.swing_height: 0.05
command:
  steps: 10
run:
  duration_s: 120.0
  settle_s: 1.0
seed: 1
