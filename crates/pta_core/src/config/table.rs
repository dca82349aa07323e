//! The table of every setting: key, type, range, whether it may change while the walker runs,
//! and description; reading and setting a value by key, each checked against its type and range.

use super::types::Generator;
use super::types::Params;
use super::value::{ConfigError, Descriptor, Setting, Value};
use crate::frames::Side;

macro_rules! param_table {
    ($( ($name:literal, [$($path:ident).+], $ty:ty, $range:expr, $ro:expr, $desc:literal) ),* $(,)?) => {
        /// Every setting of the walker.
        pub const DESCRIPTORS: &[Descriptor] = &[
            $( Descriptor {
                name: $name,
                kind: <$ty as Setting>::KIND,
                range: $range,
                read_only: $ro,
                description: $desc,
            }, )*
        ];

        impl Params {
            /// The current value of a setting, or None if there is no such key.
            pub fn get(&self, name: &str) -> Option<Value> {
                match name {
                    $( $name => Some(Setting::to_value(&self.$($path).+)), )*
                    _ => None,
                }
            }

            /// Sets one value after checking its type and range. Cross-parameter checks are
            /// [`Params::validate`]'s job; on error nothing changes.
            pub fn set(&mut self, name: &str, value: &Value) -> Result<(), ConfigError> {
                match name {
                    $( $name => {
                        let v: $ty = <$ty as Setting>::from_value(name, value)?;
                        let range: Option<(f64, f64)> = $range;
                        check_range(name, Setting::as_number(&v), range)?;
                        self.$($path).+ = v;
                        Ok(())
                    } )*
                    _ => Err(ConfigError::new(name, "no such parameter")),
                }
            }
        }
    };
}

fn check_range(name: &str, v: Option<f64>, range: Option<(f64, f64)>) -> Result<(), ConfigError> {
    if let (Some(x), Some((lo, hi))) = (v, range) {
        if x < lo {
            return Err(ConfigError::new(
                name,
                format!("{x} is below the minimum {lo}"),
            ));
        }
        if x > hi {
            return Err(ConfigError::new(
                name,
                format!("{x} is above the maximum {hi}"),
            ));
        }
    }
    Ok(())
}

const fn r(lo: f64, hi: f64) -> Option<(f64, f64)> {
    Some((lo, hi))
}

param_table! {
    ("robot.urdf_path", [robot.urdf_path], String, None, true,
     "URDF of the robot; empty: the bundled Dany Walker model"),
    ("robot.base_link", [robot.base_link], String, None, true,
     "URDF link the hip trajectory moves (the pelvis)"),
    ("robot.left_leg_joints", [robot.left_leg_joints], Vec<String>, None, true,
     "left leg joints, pelvis to foot: hip roll, hip pitch, knee, ankle pitch, ankle roll"),
    ("robot.right_leg_joints", [robot.right_leg_joints], Vec<String>, None, true,
     "right leg joints, pelvis to foot: hip roll, hip pitch, knee, ankle pitch, ankle roll"),
    ("robot.left_sole_frame", [robot.left_sole_frame], String, None, true,
     "URDF frame at the middle of the left sole"),
    ("robot.right_sole_frame", [robot.right_sole_frame], String, None, true,
     "URDF frame at the middle of the right sole"),
    ("sensors.left_frames", [sensors.left_frames], Vec<String>, None, true,
     "URDF frames of the left sole's force sensors, in the order of FootPressure.forces"),
    ("sensors.right_frames", [sensors.right_frames], Vec<String>, None, true,
     "URDF frames of the right sole's force sensors, in the order of FootPressure.forces"),
    ("sensors.timeout", [sensors.timeout], f64, r(0.005, 10.0), false,
     "foot pressure older than this [s] turns the walker open loop"),
    ("sensors.min_force", [sensors.min_force], f64, r(0.0, 100.0), false,
     "sensor forces below this [N] are left out of the centre of pressure"),
    ("sensors.force_input", [sensors.force_input], String, None, true,
     "sole forces from foot_pressure (FootPressure, one force per sensor frame) or wrench (geometry_msgs/WrenchStamped on foot_wrench/left and foot_wrench/right)"),
    ("sensors.wrench_height", [sensors.wrench_height], f64, r(0.0, 0.5), false,
     "with sensors.force_input wrench: height of the force/torque sensor's origin above the middle of the sole [m] (its axes parallel to the sole frame)"),
    ("control.rate_hz", [control.rate_hz], f64, r(10.0, 1000.0), false,
     "control loop rate [Hz]; one JointTrajectory window per tick"),
    ("control.window_points", [control.window_points], u32, r(1.0, 200.0), false,
     "points per JointTrajectory window, one control period apart"),
    ("control.max_joint_acceleration", [control.max_joint_acceleration], f64, r(1.0, 1.0e5), false,
     "bound on every published joint acceleration [rad/s^2], as written and between consecutive points; planned walks must stay inside it"),
    ("gait.single_support_duration", [gait.single_support_duration], f64, r(0.3, 20.0), false,
     "Ts: single-support duration [s]"),
    ("gait.double_support_duration", [gait.double_support_duration], f64, r(0.1, 20.0), false,
     "Td: double-support duration [s]; step period T = Ts + Td"),
    ("gait.start_duration", [gait.start_duration], f64, r(0.1, 20.0), false,
     "duration of the first weight shift from a stand [s]"),
    ("gait.step_length", [gait.step_length], f64, r(-0.3, 0.3), false,
     "Ls: step length when walking without cmd_vel [m]"),
    ("gait.lateral_step", [gait.lateral_step], f64, r(-0.1, 0.1), false,
     "lateral step when walking without cmd_vel [m], positive to the left"),
    ("gait.swing_height", [gait.swing_height], f64, r(0.002, 0.15), false,
     "swing apex above the higher of lift-off and landing height [m] (z_fm)"),
    ("gait.tv_ratio", [gait.tv_ratio], f64, r(0.1, 0.9), false,
     "Tv/Ts with T1 = Tm = Tv: time of the hip's intermediate point and of the swing apex"),
    ("gait.approach_height", [gait.approach_height], f64, r(0.0, 0.02), false,
     "height above the landing where the swing foot, its horizontal motion done, descends slowly [m]; bounds the touchdown speed for a sole up to this much lower than planned; 0: the paper's swing"),
    ("gait.approach_speed", [gait.approach_speed], f64, r(0.001, 0.2), false,
     "downward speed of that approach [m/s]; raised where the approach would take more than half the descent from the apex"),
    ("gait.hip_velocity_x", [gait.hip_velocity_x], f64, r(0.0, 1.0), false,
     "v_xhs = v_xhe: hip speed along the walking direction at single-support start and end [m/s]"),
    ("gait.hip_travel_ratio", [gait.hip_travel_ratio], f64, r(0.0, 1.0), false,
     "share of the step length the hip travels in single support (the rest in double support)"),
    ("gait.hip_acceleration_x", [gait.hip_acceleration_x], f64, r(-5.0, 5.0), false,
     "a0: hip acceleration along the walking direction at single-support start [m/s^2]"),
    ("gait.hip_velocity_y", [gait.hip_velocity_y], f64, r(0.0, 1.0), false,
     "v_yhs: outward hip speed at single-support start [m/s]"),
    ("gait.hip_height", [gait.hip_height], f64, r(0.02, 2.0), false,
     "base_link origin above the stance sole [m]"),
    ("gait.lateral_shift_max", [gait.lateral_shift_max], f64, r(0.0, 0.3), false,
     "upper bound of the planner's lateral hip shift towards the stance foot [m]"),
    ("gait.lateral_sway_max", [gait.lateral_sway_max], f64, r(0.0, 0.1), false,
     "upper bound of the planner's lateral sway y_he - y_hs [m]"),
    ("gait.first_support", [gait.first_support], Side, None, false,
     "stance side of the first step: left or right"),
    ("gait.knee_bend_min", [gait.knee_bend_min], f64, r(0.0, 1.5), false,
     "least knee bend a planned step may use [rad] (the leg IK is singular at a straight knee)"),
    ("gait.joint_limit_margin", [gait.joint_limit_margin], f64, r(0.0, 0.5), false,
     "headroom planned steps keep inside every joint's URDF limits [rad], for the servo compensation and the ZMP feedback"),
    ("gait.generator", [gait.generator], Generator, None, false,
     "hip pattern generator: pta (the paper's algorithm) or a comparison system of the paper: ohishi_ipm (3-D inverted pendulum), kajita_preview (cart-table preview control), park_gcipm (gravity-compensated inverted pendulum), vanderpol (Van der Pol oscillator); changes only while standing"),
    ("gait.pendulum_height", [gait.pendulum_height], f64, r(0.0, 5.0), false,
     "height of the comparison generators' pendulum or cart above the stance sole [m]; 0: each generator's default (ohishi_ipm: the hip height; kajita_preview: the mass model's centre of mass height; park_gcipm: 1.5 x the hip height, the flat-ground sweep's choice)"),
    ("gait.pendulum_offset_y", [gait.pendulum_offset_y], f64, r(-0.05, 0.1), false,
     "ohishi_ipm, park_gcipm: lateral distance of the pendulum from the stance foot at single-support start and end; vanderpol: at the oscillation's extreme [m]"),
    ("gait.zmp_inset_y", [gait.zmp_inset_y], f64, r(0.0, 0.05), false,
     "kajita_preview: reference ZMP, park_gcipm: pendulum pivot, this far inside the stance sole's centre towards the other foot [m]"),
    ("gait.com_offset_x", [gait.com_offset_x], f64, r(-0.1, 0.1), false,
     "the robot's centre of mass ahead of the hip at the rest pose [m], where the comparison generators' models put their mass point (the bundled URDF's centre of mass is 0.020 ahead; 0, the default, keeps 10 cm steps of kajita_preview and park_gcipm within the knees' reach and the ZMP 2 cm ahead of the sole's centre)"),
    ("gait.leg_mass_share", [gait.leg_mass_share], f64, r(0.0, 0.45), false,
     "mass of one leg over the robot's mass, in the mass models of kajita_preview, park_gcipm (the bundled URDF: 0.39)"),
    ("gait.preview_horizon", [gait.preview_horizon], f64, r(0.1, 4.0), false,
     "kajita_preview: how far ahead the preview controller looks at the reference ZMP [s]"),
    ("gait.vanderpol_mu", [gait.vanderpol_mu], f64, r(0.01, 10.0), false,
     "vanderpol: the oscillator's nonlinearity mu / omega (its limit cycle's shape; the period is always two steps)"),
    ("contact.touchdown_force", [contact.touchdown_force], f64, r(0.05, 10000.0), false,
     "swing sole force [N] above which touchdown is detected"),
    ("contact.release_force", [contact.release_force], f64, r(0.0, 10000.0), false,
     "force [N] below which a detected contact is released (hysteresis)"),
    ("contact.min_swing_fraction", [contact.min_swing_fraction], f64, r(0.0, 1.0), false,
     "touchdown is accepted only after this fraction of Ts"),
    ("contact.late_descent_speed", [contact.late_descent_speed], f64, r(0.0005, 0.5), false,
     "speed of the continued descent when the ground is lower than planned [m/s]"),
    ("contact.late_descent_max", [contact.late_descent_max], f64, r(0.0, 0.2), false,
     "how far below the planned landing height the swing foot may search for ground [m]"),
    ("contact.settle_time", [contact.settle_time], f64, r(0.005, 2.0), false,
     "time to bring a foot that touched down early to rest [s]"),
    ("contact.landing_bias_gain", [contact.landing_bias_gain], f64, r(0.0, 1.0), false,
     "share of a touchdown's height error (commanded height at touchdown minus the expected ground) learned per landing; the next landing of that foot is commanded higher by what was learned, so that a foot that runs low (soft servos, heavy links) arrives at rest; 0: off"),
    ("contact.landing_bias_max", [contact.landing_bias_max], f64, r(0.0, 0.05), false,
     "touchdown height errors up to this size are the robot's own and learned, larger ones are terrain [m]"),
    ("contact.foothold_check", [contact.foothold_check], bool, None, false,
     "judge a sole that landed on unexpected ground as the weight comes onto it: a CoP that stays at the toe, heel or an edge means only that part is supported, and the foot is lifted and re-placed away from it"),
    ("contact.foothold_height", [contact.foothold_height], f64, r(0.0, 0.1), false,
     "only a touchdown this much higher or lower than the ground its landing was planned on is judged (terrain, where edges are); on the planned ground the foothold is what the step was designed on [m]"),
    ("contact.foothold_cop_x", [contact.foothold_cop_x], f64, r(0.001, 0.5), false,
     "half-axis ahead/behind of the ellipse about the sole centre outside which a landed sole's CoP means only part of the sole (its toe, heel or an edge) is supported [m]"),
    ("contact.foothold_cop_y", [contact.foothold_cop_y], f64, r(0.001, 0.5), false,
     "half-axis to the sides of that ellipse [m]"),
    ("contact.foothold_cop_inward", [contact.foothold_cop_inward], f64, r(-0.5, 0.5), false,
     "that ellipse's centre lies this far inward (towards the other foot) of the sole centre: where the CoP of a fully supported sole is as the double support loads it [m]"),
    ("contact.foothold_time", [contact.foothold_time], f64, r(0.0, 1.0), false,
     "how long the landed sole's CoP must stay beyond those bounds to reject the foothold [s]"),
    ("contact.foothold_load", [contact.foothold_load], f64, r(0.05, 1.0), false,
     "share of the robot's weight on the landed sole at which its foothold is accepted"),
    ("contact.foothold_retries", [contact.foothold_retries], u32, r(0.0, 10.0), false,
     "re-placements of one foot before its foothold is kept as it is"),
    ("contact.foothold_margin", [contact.foothold_margin], f64, r(0.0, 0.1), false,
     "clearance the re-placed sole keeps from where the rejected one was supported [m]"),
    ("feedback.enabled", [feedback.enabled], bool, None, false,
     "shift the hip against the measured ZMP error"),
    ("feedback.zmp_gain", [feedback.zmp_gain], f64, r(0.0, 5.0), false,
     "hip shift per metre of ZMP error (measured minus model)"),
    ("feedback.max_hip_shift", [feedback.max_hip_shift], f64, r(0.0, 0.1), false,
     "bound of the feedback hip shift [m]"),
    ("feedback.settle_time", [feedback.settle_time], f64, r(0.01, 10.0), false,
     "duration of the Hermite segment that moves the hip to a new feedback shift [s]"),
    ("servo.stiffness", [servo.stiffness], f64, r(0.0, 100000.0), false,
     "position-servo stiffness [N m/rad]; setpoints get the static joint torque / stiffness added so loaded joints reach their targets; 0: off"),
    ("command.max_step_length", [command.max_step_length], f64, r(0.0, 0.3), false,
     "largest step length cmd_vel can ask for [m]"),
    ("command.max_lateral_step", [command.max_lateral_step], f64, r(0.0, 0.1), false,
     "largest lateral step cmd_vel can ask for [m]"),
    ("command.walk_on_start", [command.walk_on_start], bool, None, false,
     "start walking with gait.step_length without waiting for cmd_vel"),
    ("command.steps", [command.steps], u32, r(0.0, 1.0e9), false,
     "with walk_on_start: stop after this many steps (0: keep walking)"),
    ("odometry.enabled", [odometry.enabled], bool, None, true,
     "publish legged odometry (odom_frame -> base_frame on /tf, nav_msgs/Odometry on odom); false for a robot with its own estimator"),
    ("odometry.odom_frame", [odometry.odom_frame], String, None, true,
     "REP 105 odometry frame: fixed at the start pose, on the ground"),
    ("odometry.base_frame", [odometry.base_frame], String, None, true,
     "REP 105 robot frame the odometry moves (the URDF's root link for robot_state_publisher)"),
    ("odometry.sole_target_frames", [odometry.sole_target_frames], bool, None, true,
     "also publish the walker's planned sole targets on /tf as <sole frame>_target under odom_frame"),
    ("fall.enabled", [fall.enabled], bool, None, false,
     "predict a fall (pelvis tilt from the imu input; without it, the measured ZMP held on the support polygon's edge) and halt: the walk stops, the feet go down where they are, the hip lowers by fall.crouch; a new walk needs a zero command first"),
    ("fall.tilt", [fall.tilt], f64, r(0.05, 1.5), false,
     "pelvis tilt from upright (imu), now or fall.horizon ahead at the gyro's rate, that predicts a fall [rad]"),
    ("fall.horizon", [fall.horizon], f64, r(0.0, 1.0), false,
     "how far ahead the tilt is extrapolated [s]"),
    ("fall.edge_margin", [fall.edge_margin], f64, r(-0.05, 0.05), false,
     "without a live imu: the measured ZMP this close to the support polygon's edge (or beyond) [m] ..."),
    ("fall.edge_time", [fall.edge_time], f64, r(0.0, 5.0), false,
     "... for this long predicts a fall [s]; 0: no prediction without an imu"),
    ("fall.crouch", [fall.crouch], f64, r(0.0, 0.1), false,
     "how far the halt lowers the hip [m]"),
    ("fall.halt_duration", [fall.halt_duration], f64, r(0.05, 5.0), false,
     "duration of the halt (swing foot down, hip lowered, weight onto both feet) [s]"),
    ("fall.imu_timeout", [fall.imu_timeout], f64, r(0.001, 10.0), false,
     "imu samples older than this are not used [s]"),
    ("push.enabled", [push.enabled], bool, None, false,
     "recognise a push from the imu input (the pelvis leaning faster than push.lean_rate) and catch it: in single support the swing foot steps to the capture point within push.step_time, the hip settles between the feet, and the walk goes on from a stand"),
    ("push.lean_rate", [push.lean_rate], f64, r(0.05, 20.0), false,
     "the pelvis's lean rate (imu gyro) that marks a push [1/s]"),
    ("push.rise_time", [push.rise_time], f64, r(0.005, 1.0), false,
     "a lean rate that rose from below a quarter of push.lean_rate to beyond it within this time is a push; more slowly, the pelvis is tipping over the stance sole's support (terrain, not a push) [s]"),
    ("push.step_time", [push.step_time], f64, r(0.05, 2.0), false,
     "duration of the catch step, swing foot onto the ground at the capture point [s]"),
    ("push.margin", [push.margin], f64, r(0.0, 0.1), false,
     "the catch step lands this far beyond the estimated capture point [m]"),
    ("push.settle_time", [push.settle_time], f64, r(0.05, 5.0), false,
     "duration of the double support after the catch (hip between the feet, at rest) [s]"),
    ("markers.rate_hz", [markers.rate_hz], f64, r(0.0, 50.0), false,
     "visualization_msgs/MarkerArray on ~/markers per second (support polygon, ZMPs, CoPs, footsteps, hip path); 0: none"),
}

/// Looks up a descriptor by key.
pub fn descriptor(key: &str) -> Option<&'static Descriptor> {
    DESCRIPTORS.iter().find(|d| d.name == key)
}

impl Params {
    /// The first read-only setting (robot structure, sensor frames) that differs between `self`
    /// and `other`: those are fixed once the walker is built from the robot model.
    pub fn read_only_change(&self, other: &Params) -> Option<&'static str> {
        DESCRIPTORS
            .iter()
            .filter(|d| d.read_only)
            .find(|d| self.get(d.name) != other.get(d.name))
            .map(|d| d.name)
    }
}
