# Random 1 cm blocks of random size (issue 14): 6-12 blocks, 4-20 cm by 4-20 cm, 1 cm high,
# random yaw, centres 12-100 cm ahead within +-15 cm of the walking line, overlapping allowed
# (overlaps merge into one 1 cm level). Ts 2 s (the default gait) with a 3 cm swing (as the
# issue measured; the node's default is 2 cm, level with nothing here but low for 1 cm edges).
name: blocks1
description: 6-12 random 1 cm blocks 4-20 cm in size, 12-100 cm ahead; Ts 2 s, swing 3 cm.
random_terrain:
  - kind: blocks
    name: b
    count: [6, 12]
    length_m: [0.04, 0.20]
    width_m: [0.04, 0.20]
    height_m: 0.01
    yaw_deg: [-180, 180]
    region: {x_m: [0.12, 1.00], y_m: [-0.15, 0.15]}
    footprint_x_min_m: 0.08      # the start position stays clear (toes at x = 0.05)
    overlap: true
node_parameters:
  gait.swing_height: 0.03
command:
  steps: 10
run:
  duration_s: 60.0
  settle_s: 1.0
seed: 1
