# Flat floor with model error in the simulated robot only (issue 14; the node still loads the
# URDF and assumes servo.stiffness 40 N m/rad): every link's mass x 0.8-1.2, every servo's
# stiffness 20-80 N m/rad, every foot sensor a constant bias of +-0.3 N, each drawn from the seed.
name: flat-model-error
description: Flat, 20 steps; link masses +-20 %, servo kp 20-80 N m/rad, sensor bias +-0.3 N.
model_error:
  link_mass_scale: [0.8, 1.2]
  servo_kp: [20.0, 80.0]
  sensor_bias_n: 0.3
node_parameters: {}
command:
  steps: 20
run:
  duration_s: 90.0
  settle_s: 1.0
seed: 1
