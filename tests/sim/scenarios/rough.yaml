# A rough floor (issue 14): 30-50 thin plates 3-8 mm high (each its own height), 3-15 cm by
# 3-15 cm, random yaw, centres 8-110 cm ahead within +-20 cm of the walking line, overlapping
# (an overlap is as high as the higher plate). The node's default gait.
name: rough
description: 30-50 random plates 3-8 mm high, 3-15 cm in size, 8-110 cm ahead; default gait.
random_terrain:
  - kind: blocks
    name: p
    count: [30, 50]
    length_m: [0.03, 0.15]
    width_m: [0.03, 0.15]
    height_m: [0.003, 0.008]
    yaw_deg: [-180, 180]
    region: {x_m: [0.08, 1.10], y_m: [-0.20, 0.20]}
    footprint_x_min_m: 0.07      # the start position stays clear (toes at x = 0.05)
    overlap: true
node_parameters: {}
command:
  steps: 10
run:
  duration_s: 60.0
  settle_s: 1.0
seed: 1
