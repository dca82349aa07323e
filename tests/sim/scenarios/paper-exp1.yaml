# Paper section 5.1.1 (Fig. 11, Table 2): the ground rises by 1 cm about 6 cm ahead of the start.
# "Start" = the robot's initial sole centres at x = 0, so the toes (x = +0.05) are 1 cm short of
# the edge. The raised floor is one box from x = 0.06 to 2.06 m, 1 m wide, 1 cm high: the first
# swing foot that reaches past x = 0.06 lands on it early (higher ground), partially if its heel
# is still behind the edge.
name: paper-exp1
description: 1 cm rise 6 cm ahead of the start (paper 5.1.1), Ts = 5 s, Ls = 10 cm.
terrain:
  - name: rise_1cm
    pos: [1.06, 0.0, 0.005]    # centre: x from 0.06 to 2.06, y from -0.5 to 0.5, z from 0 to 0.01
    size: [2.0, 1.0, 0.01]
node_parameters:
  gait.single_support_duration: 5.0   # Ts, s (paper 5.1.1)
  gait.double_support_duration: 2.0   # Td, s (not in the paper; open loop with the 4 cm swing
                                      # 1 and 2 s walk, 3 s falls in the toe strike below)
  gait.step_length: 0.10              # Ls, m
  # Suggested: 0.04 m. Found before the node compensated servo sag (the apex then ran ~9 mm
  # low): 0.03 m clipped the 1 cm edge with the leading toe mid-swing. With 0.04 m (the apex
  # now reaches it: 40 mm measured) the leading foot clears it; the trailing toe, 1 cm behind
  # the edge at the start, still strikes it on lift-off (a bump, not counted as a touchdown).
  gait.swing_height: 0.04
command:
  steps: 6
run:
  duration_s: 90.0
  settle_s: 1.0
seed: 1
