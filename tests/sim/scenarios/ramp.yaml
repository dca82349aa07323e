# A ramp across the path (issue 14): up at 3-5 degrees over 25-35 cm (2-3 cm rise), a level top
# of 20-30 cm, down at 3-5 degrees to the floor; it starts 12-25 cm ahead and is 1 m wide.
# The node's default gait; 14 steps take it past the end of the longest ramp (~1.3 m).
name: ramp
description: Ramp up 3-5 deg, level top, down 3-5 deg, starting 12-25 cm ahead; default gait.
random_terrain:
  - kind: ramp
    name: ramp
    start_x_m: [0.12, 0.25]
    up_deg: [3.0, 5.0]
    up_length_m: [0.25, 0.35]
    top_length_m: [0.20, 0.30]
    down_deg: [3.0, 5.0]
    width_m: 1.0
node_parameters: {}
command:
  steps: 14
run:
  duration_s: 70.0
  settle_s: 1.0
seed: 1
