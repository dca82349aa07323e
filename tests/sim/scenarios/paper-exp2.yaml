# Paper section 5.1.2 (Fig. 12, Table 3): foot-sized wooden blocks, 2 cm high, scattered from about
# 15 cm to 50 cm ahead of the start. Blocks are 0.10 m (x) by 0.08 m (y) by 0.02 m, like the sole.
# Layout (world frame, start sole centres at x = 0, left foot track y = +0.056, right y = -0.056;
# with Ls = 0.10 m the footholds fall near x = 0.1, 0.2, 0.3, ...; an early touchdown on a block
# ends the swing short, which shifts the footholds after it). Footholds as measured in closed loop
# (sole centre x, share of the 10 cm sole length on the block):
#   b1  x 0.150..0.250, left track   -> left sole lands at 0.177 (early, on the block's top): 77 %
#   b2  x 0.235..0.335, right track  -> right sole at 0.278: 93 %
#   b3  x 0.335..0.435, left track   -> left sole at 0.378: 93 %
#   b4  x 0.415..0.515, right track  -> right sole at 0.479: 86 % (toe 1.4 cm over the front edge)
#   b5  x 0.235..0.335, y 0.16..0.24 -> scattered off the path
# then the left foot steps down to the floor at 0.58 (a late touchdown, 2 cm lower than planned)
# and the right one at 0.68; four more steps on the floor.
# Known narrow spot: the step down off b4 (sweep of b2-b4 positions, b1 fixed). With b4 0.5 cm
# or more further forward (e.g. the right sole fully on it) the stance sole tips over b4's front
# edge as the left foot reaches down, the left foot finds no ground within
# contact.late_descent_max and the walker stops there (no fall); with b2-b4 0.5 cm further back
# the step down lands at ~0.1 m/s with 1.7x the weight; 1.5 cm back or 2.5 cm forward and the
# robot falls.
# Footholds with much less of the sole on a block are not in this layout: with half the sole over
# an edge the foot tips about it as the weight comes on (a 45 % foothold made the robot fall in
# closed loop). The walker cannot see the terrain before it touches it, and three sensors per sole
# cannot tell a partly supported sole from a CoM that is not over it yet (README, "Limits").
# The swing apex must clear 2 cm or the toe stubs the block faces.
name: paper-exp2
description: 2 cm foot-sized blocks between 15 and 50 cm (paper 5.1.2), Ts = 5 s, Ls = 10 cm.
terrain:
  - {name: b1, pos: [0.20, 0.056, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b2, pos: [0.285, -0.056, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b3, pos: [0.385, 0.056, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b4, pos: [0.465, -0.056, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b5, pos: [0.285, 0.20, 0.01], size: [0.10, 0.08, 0.02]}
node_parameters:
  gait.single_support_duration: 5.0   # Ts, s (paper 5.1.2)
  gait.double_support_duration: 2.0   # Td, s (not in the paper)
  gait.step_length: 0.10              # Ls, m
  # Suggested: 0.05 m above the higher of lift-off and landing (the apex reaches it: 50 mm
  # stepping from the floor, 70 mm from a block, measured). The default 0.02 m is level with
  # the block tops, and found before the node compensated servo sag, 0.03 m stubbed the toe on
  # b1 (open loop: fall at 15.8 s). 0.06 m is refused by the planner.
  gait.swing_height: 0.05
command:
  steps: 10
run:
  duration_s: 120.0
  settle_s: 1.0
seed: 2
