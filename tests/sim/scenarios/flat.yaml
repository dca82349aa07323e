# Flat floor, the node's default gait. The reference case for every other scenario.
name: flat
description: Flat floor, default gait parameters.
terrain: []
node_parameters: {}          # the node's defaults (params/dany_walker.yaml)
command:
  forward_speed_mps: 0.02    # cmd_vel.linear.x
run:
  duration_s: 60.0
  settle_s: 1.0
seed: 0
