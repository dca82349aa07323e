# Flat floor with the node's default gait: the reference case for every other scenario.
# World frame: x forward, y left, z up; z = 0 is the floor; the robot starts with the midpoint of
# its two sole frames at the origin (sole centres at x = 0, y = +-0.056).
name: flat
description: Flat floor, default gait parameters.
terrain: []
# Overrides of the pta_walker node's parameters (dotted names as in params/dany_walker.yaml,
# checked against it); none: the node's defaults (Ts 2 s, Td 1 s, Ls 10 cm).
node_parameters: {}
command:
  steps: 20                    # the node walks 20 steps (command.steps), then stands
run:
  duration_s: 90.0             # sim-time bound after settling (20 x 3 s + start and stop)
  settle_s: 1.0                # stand still in the start pose first
seed: 0
