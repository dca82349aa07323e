# Flat floor, the default gait, one push on the pelvis (base_link) left in the robot's heading
# frame: 1.0 N s over 0.1 s (the issue's target level for this direction), at a uniformly
# random time over the nominal time of steps 2 and 3 (a random gait phase; the report gives
# the support state and the node's phase at the push). 5 steps: the walk goes on >= 6 s after.
# Other levels: run_scenario flat-push-left --set pushes[0].impulse_ns=0.6
name: flat-push-left
description: Flat, 5 steps, a 1.0 N s push left at a random phase of steps 2-3.
pushes:
  - impulse_ns: 1.0
    direction: left
    duration_s: 0.1
    at: {walking_steps: [2, 3]}
node_parameters: {}
command:
  steps: 5
run:
  duration_s: 40.0
  settle_s: 1.0
seed: 1
