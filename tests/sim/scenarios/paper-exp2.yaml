# Paper section 5.1.2 (Fig. 12, Table 3): foot-sized wooden blocks, 2 cm high, scattered from about
# 15 cm to 50 cm ahead of the start. Blocks are 0.10 m (x) by 0.08 m (y) by 0.02 m, like the sole.
# Layout (world frame, start sole centres at x = 0, left foot track y = +0.056, right y = -0.056;
# with Ls = 0.10 m footholds fall near x = 0.1, 0.2, 0.3, ...):
#   b1  x 0.15..0.25, on the left track             -> a left foot near x = 0.20 lands fully on it
#   b2  x 0.28..0.38, on the right track            -> a right foot near x = 0.30 has its front
#                                                      7 cm on the block, the heel over the edge
#   b3  x 0.37..0.47, y 0.06..0.14 (outside left)   -> a left foot overlaps it by 3.6 cm sideways
#   b4  x 0.40..0.50, y -0.06..0.02 (inside right)  -> a right foot overlaps it by 4.4 cm sideways
# Depending on the actual step length some footholds land flat, some on an edge, some miss.
# The swing apex must clear 2 cm or the toe stubs the block faces.
name: paper-exp2
description: 2 cm foot-sized blocks between 15 and 50 cm (paper 5.1.2), Ts = 5 s, Ls = 10 cm.
terrain:
  - {name: b1, pos: [0.20, 0.056, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b2, pos: [0.33, -0.056, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b3, pos: [0.42, 0.10, 0.01], size: [0.10, 0.08, 0.02]}
  - {name: b4, pos: [0.45, -0.02, 0.01], size: [0.10, 0.08, 0.02]}
node_parameters:
  gait.single_support_duration: 5.0   # Ts, s (paper 5.1.2)
  gait.double_support_duration: 2.0   # Td, s (not in the paper)
  gait.step_length: 0.10              # Ls, m
  # Suggested: 0.05 m. The swing apex runs ~9 mm low in simulation (servo sag, README): with
  # the default 0.03 m it reaches 20.6 mm and the toe stubs the face of the 2 cm block b1 (open
  # loop: fall at 15.8 s). 0.05 m reaches 40 mm. (0.06 m is refused by the planner.)
  gait.swing_height: 0.05
command:
  steps: 10
run:
  duration_s: 120.0
  settle_s: 1.0
seed: 2
