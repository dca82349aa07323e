//! The checks between settings that need no robot model, the values before any file is read,
//! and what follows from the settings (periods).

use super::types::Generator;
use super::types::*;
use super::value::ConfigError;
use super::MAX_SENSORS;
use crate::frames::Side;

impl Params {
    /// Checks between parameters that need no robot model.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = &self.contact;
        if c.release_force >= c.touchdown_force {
            return Err(ConfigError::new(
                "contact.release_force",
                format!(
                    "{} must be below contact.touchdown_force ({}) for the hysteresis",
                    c.release_force, c.touchdown_force
                ),
            ));
        }
        for (name, list) in [
            ("robot.left_leg_joints", &self.robot.left_leg_joints),
            ("robot.right_leg_joints", &self.robot.right_leg_joints),
        ] {
            if list.len() != 5 {
                return Err(ConfigError::new(
                    name,
                    format!("needs exactly 5 joints (hip roll, hip pitch, knee, ankle pitch, ankle roll), got {}", list.len()),
                ));
            }
        }
        for (name, list) in [
            ("sensors.left_frames", &self.sensors.left_frames),
            ("sensors.right_frames", &self.sensors.right_frames),
        ] {
            if list.is_empty() || list.len() > MAX_SENSORS {
                return Err(ConfigError::new(
                    name,
                    format!(
                        "needs 1 to {} sensor frames, got {}",
                        MAX_SENSORS,
                        list.len()
                    ),
                ));
            }
        }
        let g = &self.gait;
        if g.step_length.abs() > self.command.max_step_length + 1e-12 {
            return Err(ConfigError::new(
                "gait.step_length",
                format!(
                    "|{}| exceeds command.max_step_length ({})",
                    g.step_length, self.command.max_step_length
                ),
            ));
        }
        if g.lateral_step.abs() > self.command.max_lateral_step + 1e-12 {
            return Err(ConfigError::new(
                "gait.lateral_step",
                format!(
                    "|{}| exceeds command.max_lateral_step ({})",
                    g.lateral_step, self.command.max_lateral_step
                ),
            ));
        }
        if g.approach_height > 0.0 && g.approach_height >= 0.5 * g.swing_height {
            return Err(ConfigError::new(
                "gait.approach_height",
                format!(
                    "{} must be below half of gait.swing_height ({}): the approach is the end of the descent from the apex",
                    g.approach_height, g.swing_height
                ),
            ));
        }
        if !Self::FORCE_INPUTS.contains(&self.sensors.force_input.as_str()) {
            return Err(ConfigError::new(
                "sensors.force_input",
                format!(
                    "{:?} is not one of {}",
                    self.sensors.force_input,
                    Self::FORCE_INPUTS.join(", ")
                ),
            ));
        }
        let o = &self.odometry;
        for (name, frame) in [
            ("odometry.odom_frame", &o.odom_frame),
            ("odometry.base_frame", &o.base_frame),
        ] {
            let ok = !frame.is_empty()
                && !frame.starts_with('/')
                && frame
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/');
            if !ok {
                return Err(ConfigError::new(
                    name,
                    format!(
                        "{frame:?} is not a tf2 frame name (letters, digits, _ and /, no leading /)"
                    ),
                ));
            }
        }
        if o.odom_frame == o.base_frame {
            return Err(ConfigError::new(
                "odometry.base_frame",
                format!("{:?} is also odometry.odom_frame", o.base_frame),
            ));
        }
        let window = f64::from(self.control.window_points) / self.control.rate_hz;
        if window > 2.0 {
            return Err(ConfigError::new(
                "control.window_points",
                format!(
                    "{} points at {} Hz look {window:.2} s ahead; at most 2 s",
                    self.control.window_points, self.control.rate_hz
                ),
            ));
        }
        Ok(())
    }

    /// The values before any file is read: the base a parameter file is applied to (the
    /// node's bundled file sets every key), not a configuration for any robot: the leg joints
    /// and sensor frames are empty.
    pub fn built_in() -> Params {
        let s = |v: &str| v.to_string();
        Params {
            robot: RobotParams {
                urdf_path: String::new(),
                base_link: s("base_link"),
                left_leg_joints: vec![],
                right_leg_joints: vec![],
                left_sole_frame: s("l_sole"),
                right_sole_frame: s("r_sole"),
            },
            sensors: SensorParams {
                left_frames: vec![],
                right_frames: vec![],
                timeout: 0.1,
                min_force: 0.05,
                force_input: s("foot_pressure"),
                wrench_height: 0.0,
            },
            control: ControlParams {
                rate_hz: 200.0,
                window_points: 20,
                max_joint_acceleration: 200.0,
            },
            gait: GaitParams {
                single_support_duration: 2.0,
                double_support_duration: 1.0,
                start_duration: 1.0,
                step_length: 0.1,
                lateral_step: 0.0,
                swing_height: 0.03,
                tv_ratio: 0.5,
                approach_height: 0.0,
                approach_speed: 0.01,
                hip_velocity_x: 0.0,
                hip_travel_ratio: 0.3,
                hip_acceleration_x: 0.0,
                hip_velocity_y: 0.0,
                hip_height: 0.2,
                lateral_shift_max: 0.08,
                lateral_sway_max: 0.02,
                first_support: Side::Left,
                knee_bend_min: 0.3,
                joint_limit_margin: 0.05,
                generator: Generator::Pta,
                pendulum_height: 0.0,
                pendulum_offset_y: 0.01,
                zmp_inset_y: 0.025,
                com_offset_x: 0.0,
                leg_mass_share: 0.39,
                preview_horizon: 1.6,
                vanderpol_mu: 3.0,
            },
            contact: ContactParams {
                touchdown_force: 4.0,
                release_force: 1.5,
                min_swing_fraction: 0.6,
                late_descent_speed: 0.01,
                late_descent_max: 0.03,
                settle_time: 0.05,
                landing_bias_gain: 0.0,
                landing_bias_max: 0.006,
                foothold_check: false,
                foothold_height: 0.004,
                foothold_cop_x: 0.015,
                foothold_cop_y: 0.015,
                foothold_cop_inward: 0.013,
                foothold_time: 0.04,
                foothold_load: 0.4,
                foothold_retries: 2,
                foothold_margin: 0.01,
            },
            feedback: FeedbackParams {
                enabled: true,
                zmp_gain: 0.3,
                max_hip_shift: 0.01,
                settle_time: 0.3,
            },
            servo: ServoParams { stiffness: 0.0 },
            command: CommandParams {
                max_step_length: 0.1,
                max_lateral_step: 0.03,
                walk_on_start: false,
                steps: 0,
            },
            odometry: OdometryParams {
                enabled: true,
                odom_frame: s("odom"),
                base_frame: s("base_link"),
                sole_target_frames: false,
            },
            markers: MarkerParams { rate_hz: 5.0 },
            fall: FallParams {
                enabled: true,
                tilt: 0.5,
                horizon: 0.1,
                edge_margin: 0.002,
                edge_time: 0.0,
                crouch: 0.02,
                halt_duration: 0.3,
                imu_timeout: 0.1,
            },
            push: PushParams {
                enabled: true,
                lean_rate: 0.9,
                rise_time: 0.05,
                step_time: 0.3,
                margin: 0.02,
                settle_time: 0.5,
            },
        }
    }

    /// The values of `sensors.force_input`.
    pub const FORCE_INPUTS: [&'static str; 2] = ["foot_pressure", "wrench"];

    /// Ts + Td.
    pub fn step_period(&self) -> f64 {
        self.gait.single_support_duration + self.gait.double_support_duration
    }

    /// The control period 1 / rate_hz.
    pub fn control_period(&self) -> f64 {
        1.0 / self.control.rate_hz
    }
}
