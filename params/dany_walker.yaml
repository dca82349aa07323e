# pta_walker parameters for Dany Walker (paper Table 1; urdf/dany_walker.urdf).
# ROS 2 parameter-file form: use with `--ros-args --params-file params/dany_walker.yaml`.
# Every key is checked at start-up (type, range, cross-checks, and a whole step planned on the
# robot model within its joint limits); a bad value stops start-up naming this file and the key.
# Units: SI (m, s, N, Hz), angles in radians.
pta_walker:
  ros__parameters:
    # Which URDF elements the walker drives. Read-only while running.
    robot:
      urdf_path: ""                 # empty: the bundled urdf/dany_walker.urdf
      base_link: base_link
      left_leg_joints: [l_hip_roll, l_hip_pitch, l_knee, l_ankle_pitch, l_ankle_roll]
      right_leg_joints: [r_hip_roll, r_hip_pitch, r_knee, r_ankle_pitch, r_ankle_roll]
      left_sole_frame: l_sole
      right_sole_frame: r_sole
    # Three force sensors per sole; FootPressure.forces come in this order.
    sensors:
      left_frames: [l_fsr_toe_left, l_fsr_toe_right, l_fsr_heel]
      right_frames: [r_fsr_toe_left, r_fsr_toe_right, r_fsr_heel]
      timeout: 0.1                  # s without data -> open loop
      min_force: 0.05               # N, lighter sensors are left out of the CoP
      force_input: foot_pressure    # or wrench: geometry_msgs/WrenchStamped on foot_wrench/left|right
      wrench_height: 0.0            # m, F/T sensor origin above the sole centre (axes as the sole's)
    control:
      rate_hz: 200.0                # control ticks per second (10 .. 1000)
      window_points: 20             # JointTrajectory points per tick, 1/rate_hz apart
      max_joint_acceleration: 200.0 # rad/s^2, every published point (the URDF gives none)
    # The PTA gait (paper section 4). Ts = 2 s and Ls = 10 cm are the paper's flat-ground walk.
    gait:
      single_support_duration: 2.0  # Ts [s]
      double_support_duration: 1.0  # Td [s], step period T = Ts + Td
      start_duration: 1.0           # first weight shift from a stand [s]
      step_length: 0.10             # Ls [m] (used without cmd_vel, and by `plan`)
      lateral_step: 0.0             # [m], positive to the left
      swing_height: 0.02            # z_fm above the higher of lift-off and landing [m]
      tv_ratio: 0.5                 # Tv/Ts, T1 = Tm = Tv (paper 4.6: close to Ts/2)
      approach_height: 0.0          # m: the swing ends with a slow vertical approach from here (0: off, the paper's swing)
      approach_speed: 0.01          # m/s of that approach (touchdown speed whatever the servo sag)
      hip_velocity_x: 0.015         # v_xhs = v_xhe [m/s]
      hip_travel_ratio: 0.3         # share of Ls the hip travels in single support
      hip_acceleration_x: 0.0       # a0 [m/s^2]
      hip_velocity_y: 0.02          # v_yhs, outward [m/s]
      hip_height: 0.20              # base_link above the stance sole [m]
      lateral_shift_max: 0.12       # planner bound: hip shift towards the stance foot [m]
      lateral_sway_max: 0.02        # planner bound: y_he - y_hs [m]
      first_support: left           # stance side of the first step
      knee_bend_min: 0.3            # rad: planned steps keep the knees at least this bent
      joint_limit_margin: 0.05      # rad of headroom inside the URDF limits (servo compensation, feedback)
      generator: pta                # hip pattern: pta, ohishi_ipm, kajita_preview, park_gcipm, vanderpol (README "Comparison systems")
      pendulum_height: 0.0          # m, comparison generators' pendulum/cart height (0: each one's default, see the README table)
      pendulum_offset_y: 0.01       # m, IPMs: pendulum beside the stance foot at the support exchange; vanderpol: at the extreme
      zmp_inset_y: 0.025            # m, kajita_preview's reference ZMP / park_gcipm's pivot inside the stance sole's centre
      com_offset_x: 0.0             # m, comparison generators' mass point ahead of the hip (bundled URDF's CoM: 0.0203; 0 keeps 10 cm steps in the knees' reach)
      leg_mass_share: 0.39          # one leg's mass / robot mass (bundled URDF: 0.804 / 2.063 kg)
      preview_horizon: 1.6          # s, kajita_preview's preview (Kajita 2003: 1.6 s)
      vanderpol_mu: 3.0             # vanderpol: mu / omega, the limit cycle's shape (3: the hip dwells over the stance foot)
    # Touchdown from the swing sole's force, and terrain adaptation.
    contact:
      touchdown_force: 2.0          # N (10 % of the robot's weight)
      release_force: 0.8            # N, hysteresis
      min_swing_fraction: 0.6       # accept touchdown after 0.6 Ts
      late_descent_speed: 0.01      # m/s, searching for lower ground
      late_descent_max: 0.03        # m below the planned landing height
      settle_time: 0.03             # s to bring an early-landed foot to rest
      landing_bias_gain: 0.0        # share of a touchdown's height error learned per landing (0: off)
      landing_bias_max: 0.006       # m: larger touchdown height errors are terrain, not the robot
      foothold_check: false         # judge a sole landed off the planned ground; re-place it if only part is supported
      foothold_height: 0.004        # m: only touchdowns this far off the planned ground are judged
      foothold_cop_x: 0.015         # m: CoP outside the ellipse of these half-axes about the sole
      foothold_cop_y: 0.015         #   centre: only the toe, heel or an edge is supported
      foothold_cop_inward: 0.013    # m: the ellipse's centre, inward of the sole centre
      foothold_time: 0.04           # s the CoP must stay there to reject the foothold
      foothold_load: 0.4            # share of the weight on the landed sole that accepts it
      foothold_retries: 2           # re-placements of one foot before a foothold is kept
      foothold_margin: 0.01         # m: clearance of the re-placed sole from the supported part
    # Measured-ZMP feedback onto the hip.
    feedback:
      enabled: true
      zmp_gain: 0.3                 # hip shift per metre of ZMP error
      max_hip_shift: 0.01           # m
      settle_time: 0.3              # s
    # Position servos: a 20 kg cm hobby servo reaches its 2 N m stall torque about 3 degrees
    # from its setpoint (40 N m/rad); the node adds the static joint torque / stiffness to every
    # setpoint so that loaded joints reach their targets. 0 for stiff actuators.
    servo:
      stiffness: 40.0               # N m/rad
    # What cmd_vel may ask for (linear.x * T = step length, linear.y * T = lateral step).
    command:
      max_step_length: 0.10         # m
      max_lateral_step: 0.015       # m (wider lateral steps cannot keep the ZMP inside)
      walk_on_start: false          # true: walk with gait.step_length without cmd_vel
      steps: 0                      # with walk_on_start: stop after this many steps (0: never)
    # Legged odometry (stance foot held fixed + FK of the joints): odom_frame -> base_frame on
    # /tf and nav_msgs/Odometry on odom. Off for a robot with its own estimator.
    odometry:
      enabled: true
      odom_frame: odom              # REP 105
      base_frame: base_link         # the URDF's root link, so robot_state_publisher's frames hang under it
      sole_target_frames: false     # true: the planned soles as l_sole_target / r_sole_target
    markers:
      rate_hz: 5.0                  # ~/markers (MarkerArray) per second; 0: off
    fall:                           # fall prediction and the safe halt
      enabled: true
      tilt: 0.5                     # rad: pelvis tilt (imu), now or horizon ahead, that predicts a fall
      horizon: 0.1                  # s
      edge_margin: 0.002            # m: without an imu, the measured ZMP this close to the edge ...
      edge_time: 0.0                # s: ... this long predicts a fall; 0: off
      crouch: 0.02                  # m the halt lowers the hip
      halt_duration: 0.3            # s
      imu_timeout: 0.1              # s
    push:                           # push recognition (imu) and the catch step
      enabled: true
      lean_rate: 0.9                # 1/s: the pelvis's lean rate (gyro) that marks a push
      rise_time: 0.05               # s: risen to it from calm this fast: a push; slower: tipping
      step_time: 0.3                # s: swing foot onto the ground at the capture point
      margin: 0.02                  # m beyond the capture point
      settle_time: 0.5              # s: hip between the feet after the catch
    record_path: ""                 # rosbag2 MCAP recording of all topics; empty: off
    realtime:
      priority: 0                   # SCHED_FIFO 1-99 for the control loop, memory locked; 0: off
