//! The walker's configuration: typed, nested, validated, with no ROS in it.
//!
//! Every setting has one entry in [`DESCRIPTORS`]: its key (the dotted path of the nested
//! struct, e.g. `gait.step_length`), type, range and description. Whatever reads settings from
//! outside (the node's parameter table, a parameter file, a live parameter service) goes through
//! [`Params::set`], so a value is checked the same way wherever it comes from. Checks that need
//! the robot model (reachability, joint limits over a whole step) are
//! [`crate::check_params`]'s, on top of [`Params::validate`].

use crate::frames::Side;
use std::fmt;

/// Most force sensors one sole may have (fixed-size buffers keep the tick allocation-free).
pub const MAX_SENSORS: usize = 8;

/// A setting's value, as it comes from outside.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
    StringArray(Vec<String>),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Double(d) => write!(f, "{d:?}"),
            Value::String(s) => write!(f, "{s:?}"),
            Value::StringArray(v) => write!(f, "{v:?}"),
        }
    }
}

/// The type of a setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    Bool,
    Integer,
    Double,
    String,
    StringArray,
}

impl ValueKind {
    pub fn name(self) -> &'static str {
        match self {
            ValueKind::Bool => "bool",
            ValueKind::Integer => "integer",
            ValueKind::Double => "double",
            ValueKind::String => "string",
            ValueKind::StringArray => "string array",
        }
    }
}

/// One parameter: name, type, range, and whether it can change while the node runs.
#[derive(Clone, Copy, Debug)]
pub struct Descriptor {
    pub name: &'static str,
    pub kind: ValueKind,
    /// Inclusive numeric range (for integer and double parameters).
    pub range: Option<(f64, f64)>,
    /// Read-only parameters are set at start-up only (robot structure, sensor frames).
    pub read_only: bool,
    pub description: &'static str,
}

/// Why a setting was refused: its key and the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
#[error("{key}: {reason}")]
pub struct ConfigError {
    pub key: String,
    pub reason: String,
}

impl ConfigError {
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            reason: reason.into(),
        }
    }
}

trait Setting: Sized {
    const KIND: ValueKind;
    fn to_value(&self) -> Value;
    fn from_value(v: &Value) -> Result<Self, String>;
    fn as_number(&self) -> Option<f64> {
        None
    }
}

fn type_mismatch(expected: ValueKind, v: &Value) -> String {
    format!("expected a {}, got {v}", expected.name())
}

impl Setting for f64 {
    const KIND: ValueKind = ValueKind::Double;
    fn to_value(&self) -> Value {
        Value::Double(*self)
    }
    fn from_value(v: &Value) -> Result<Self, String> {
        // As rclcpp: the type must match, an integer is not taken for a double.
        let x = match v {
            Value::Double(d) => *d,
            Value::Integer(i) => {
                return Err(format!(
                    "expected a double, got the integer {i} (write {i}.0 for a double)"
                ))
            }
            _ => return Err(type_mismatch(Self::KIND, v)),
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("{x} is not a finite number"))
        }
    }
    fn as_number(&self) -> Option<f64> {
        Some(*self)
    }
}

impl Setting for u32 {
    const KIND: ValueKind = ValueKind::Integer;
    fn to_value(&self) -> Value {
        Value::Integer(i64::from(*self))
    }
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::Integer(i) => {
                u32::try_from(*i).map_err(|_| format!("{i} is not a non-negative 32-bit integer"))
            }
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
    fn as_number(&self) -> Option<f64> {
        Some(f64::from(*self))
    }
}

impl Setting for bool {
    const KIND: ValueKind = ValueKind::Bool;
    fn to_value(&self) -> Value {
        Value::Bool(*self)
    }
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::Bool(b) => Ok(*b),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

impl Setting for String {
    const KIND: ValueKind = ValueKind::String;
    fn to_value(&self) -> Value {
        Value::String(self.clone())
    }
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::String(s) => Ok(s.clone()),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

impl Setting for Vec<String> {
    const KIND: ValueKind = ValueKind::StringArray;
    fn to_value(&self) -> Value {
        Value::StringArray(self.clone())
    }
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::StringArray(s) => Ok(s.clone()),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

impl Setting for Side {
    const KIND: ValueKind = ValueKind::String;
    fn to_value(&self) -> Value {
        Value::String(self.name().to_string())
    }
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::String(s) if s == "left" => Ok(Side::Left),
            Value::String(s) if s == "right" => Ok(Side::Right),
            Value::String(s) => Err(format!("{s:?} is neither \"left\" nor \"right\"")),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

/// Robot structure: which URDF elements the walker drives.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotParams {
    pub urdf_path: String,
    pub base_link: String,
    pub left_leg_joints: Vec<String>,
    pub right_leg_joints: Vec<String>,
    pub left_sole_frame: String,
    pub right_sole_frame: String,
}

/// Foot force sensors.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorParams {
    pub left_frames: Vec<String>,
    pub right_frames: Vec<String>,
    pub timeout: f64,
    pub min_force: f64,
}

/// The control loop.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlParams {
    pub rate_hz: f64,
    pub window_points: u32,
}

/// The PTA gait (paper section 4), plus the double support the paper leaves open.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitParams {
    /// Ts: single-support duration [s].
    pub single_support_duration: f64,
    /// Td: double-support duration [s]; the step period is T = Ts + Td.
    pub double_support_duration: f64,
    /// Duration of the first weight shift from a stand [s].
    pub start_duration: f64,
    /// Ls: step length [m] used when walking without cmd_vel (and by `plan`).
    pub step_length: f64,
    /// Lateral step [m] used when walking without cmd_vel (positive: to the left).
    pub lateral_step: f64,
    /// Swing apex height above the higher of lift-off and landing height [m] (z_fm).
    pub swing_height: f64,
    /// Tv / Ts, with T1 = Tm = Tv (paper section 4.6: close to 1/2).
    pub tv_ratio: f64,
    /// v_xhs = v_xhe: hip velocity along the walking direction at the single-support boundaries [m/s].
    pub hip_velocity_x: f64,
    /// Share of the step length the hip travels during single support (the rest in double
    /// support).
    pub hip_travel_ratio: f64,
    /// a0: hip acceleration along the walking direction at single-support start [m/s^2].
    pub hip_acceleration_x: f64,
    /// v_yhs: outward hip velocity at single-support start [m/s].
    pub hip_velocity_y: f64,
    /// base_link origin above the stance sole [m].
    pub hip_height: f64,
    /// Upper bound of the planner's lateral hip shift over the stance foot [m].
    pub lateral_shift_max: f64,
    /// Upper bound of the planner's lateral sway y_he - y_hs [m].
    pub lateral_sway_max: f64,
    /// Stance side of the first step.
    pub first_support: Side,
    /// Least knee bend the planner allows [rad]: the leg IK is singular at a straight knee.
    pub knee_bend_min: f64,
    /// Headroom the planner keeps inside every joint's limits [rad], for what run time adds
    /// to the plan (servo compensation, ZMP feedback).
    pub joint_limit_margin: f64,
}

/// Touchdown detection and terrain adaptation from the sole forces.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    pub touchdown_force: f64,
    pub release_force: f64,
    pub min_swing_fraction: f64,
    pub late_descent_speed: f64,
    pub late_descent_max: f64,
    pub settle_time: f64,
}

/// Measured-ZMP feedback onto the hip.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackParams {
    pub enabled: bool,
    pub zmp_gain: f64,
    pub max_hip_shift: f64,
    pub settle_time: f64,
}

/// The joints' position servos.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoParams {
    /// Position-servo stiffness [N m/rad]: a servo holding torque tau sits tau / stiffness
    /// short of its setpoint; the walker adds that much to every published setpoint (static
    /// gravity torques from the URDF's masses). 0: stiff actuators, no compensation.
    pub stiffness: f64,
}

/// What cmd_vel may ask for, and walking without it.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandParams {
    pub max_step_length: f64,
    pub max_lateral_step: f64,
    pub walk_on_start: bool,
    pub steps: u32,
}

/// Everything the node is configured with.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub robot: RobotParams,
    pub sensors: SensorParams,
    pub control: ControlParams,
    pub gait: GaitParams,
    pub contact: ContactParams,
    pub feedback: FeedbackParams,
    pub servo: ServoParams,
    pub command: CommandParams,
}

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
                        let v: $ty = <$ty as Setting>::from_value(value)
                            .map_err(|r| ConfigError::new(name, r))?;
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
    ("control.rate_hz", [control.rate_hz], f64, r(10.0, 1000.0), false,
     "control loop rate [Hz]; one JointTrajectory window per tick"),
    ("control.window_points", [control.window_points], u32, r(1.0, 200.0), false,
     "points per JointTrajectory window, one control period apart"),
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
}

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
            },
            control: ControlParams {
                rate_hz: 200.0,
                window_points: 20,
            },
            gait: GaitParams {
                single_support_duration: 2.0,
                double_support_duration: 1.0,
                start_duration: 1.0,
                step_length: 0.1,
                lateral_step: 0.0,
                swing_height: 0.03,
                tv_ratio: 0.5,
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
            },
            contact: ContactParams {
                touchdown_force: 4.0,
                release_force: 1.5,
                min_swing_fraction: 0.6,
                late_descent_speed: 0.01,
                late_descent_max: 0.03,
                settle_time: 0.05,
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
        }
    }

    /// Ts + Td.
    pub fn step_period(&self) -> f64 {
        self.gait.single_support_duration + self.gait.double_support_duration
    }

    /// The control period 1 / rate_hz.
    pub fn control_period(&self) -> f64 {
        1.0 / self.control.rate_hz
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_refuses_out_of_range_and_keeps_old_value() {
        let mut p = crate::testing::bundled_params().expect("bundled");
        let before = p.clone();
        let e = p
            .set("gait.single_support_duration", &Value::Double(0.01))
            .unwrap_err();
        assert!(e.reason.contains("below the minimum"), "{e}");
        let e = p
            .set("control.rate_hz", &Value::String("fast".into()))
            .unwrap_err();
        assert!(e.reason.contains("expected a double"), "{e}");
        let e = p
            .set("gait.hip_height", &Value::Double(f64::NAN))
            .unwrap_err();
        assert!(e.reason.contains("finite"), "{e}");
        assert!(p.set("no.such", &Value::Bool(true)).is_err());
        assert_eq!(p, before);
        let e = p
            .set("gait.single_support_duration", &Value::Integer(3))
            .unwrap_err();
        assert!(e.reason.contains("write 3.0 for a double"), "{e}");
    }

    #[test]
    fn cross_checks() {
        let mut p = crate::testing::bundled_params().expect("bundled");
        p.contact.release_force = p.contact.touchdown_force;
        assert_eq!(p.validate().unwrap_err().key, "contact.release_force");
        let mut p = crate::testing::bundled_params().expect("bundled");
        p.robot.left_leg_joints.pop();
        assert_eq!(p.validate().unwrap_err().key, "robot.left_leg_joints");
    }
}
