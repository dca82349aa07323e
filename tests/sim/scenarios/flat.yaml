# Flat floor with the node's default gait: the reference case for every other scenario.
# World frame: x forward, y left, z up; z = 0 is the floor; the robot starts with the midpoint of
# its two sole frames at the origin (sole centres at x = 0, y = +-0.056).
name: flat
description: Flat floor, default gait parameters.
terrain: []
# ROS parameters for the pta_walker node. Names are provisional until the node's parameter file
# (params/dany_walker.yaml) fixes them; the simulator passes them through untouched.
node_parameters: {}
command:
  forward_speed_mps: 0.02      # cmd_vel.linear.x
run:
  duration_s: 60.0             # walking time after settling (sim time)
  settle_s: 1.0                # stand still in the start pose first
seed: 0
