//! Node parameters: typed, nested, validated.
//!
//! Every parameter has one entry in [`DESCRIPTORS`]: its ROS 2 name (dotted path of the nested
//! struct), type, range and description. The same table serves the parameter file, the
//! `--ros-args -p` overrides and the live ROS 2 parameter services, so a value is checked the
//! same way wherever it comes from. Checks that need the robot model (reachability, joint
//! limits over a whole step) are done by the walker on top of [`Params::validate`].

use crate::frames::Side;
use crate::ros_args::{parse_params_yaml, ParamsFileError};
use std::path::Path;

/// The bundled parameter file (Dany Walker defaults), compiled in.
pub const BUNDLED_PARAMS: &str = include_str!("../params/dany_walker.yaml");
/// The node's default fully qualified name, as the bundled parameter file names it.
pub const DEFAULT_NODE_FQN: &str = "/pta_walker";

pub use crate::ros_args::ParamValue;

/// The ROS 2 type of a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    Bool,
    Integer,
    Double,
    String,
    StringArray,
}

impl ParamKind {
    pub fn name(self) -> &'static str {
        match self {
            ParamKind::Bool => "bool",
            ParamKind::Integer => "integer",
            ParamKind::Double => "double",
            ParamKind::String => "string",
            ParamKind::StringArray => "string array",
        }
    }
}

/// One parameter: name, type, range, and whether it can change while the node runs.
#[derive(Clone, Copy, Debug)]
pub struct ParamDescriptor {
    pub name: &'static str,
    pub kind: ParamKind,
    /// Inclusive numeric range (for integer and double parameters).
    pub range: Option<(f64, f64)>,
    /// Read-only parameters are set at start-up only (robot structure, sensor frames).
    pub read_only: bool,
    pub description: &'static str,
}

/// Why a parameter value was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name}: {reason}")]
pub struct ParamError {
    pub name: String,
    pub reason: String,
}

impl ParamError {
    pub fn new(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            reason: reason.into(),
        }
    }
}

/// A parameter file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// Not a ROS 2 parameter file (names the file, line, column and key).
    #[error("{0}")]
    File(ParamsFileError),
    #[error("{file}: no parameters for node {node} (no `{node}: ros__parameters:` or `/**: ros__parameters:` section)")]
    NoSection { file: String, node: String },
    #[error("{file}: {key}: {reason}")]
    Value {
        file: String,
        key: String,
        reason: String,
    },
}

trait ParamType: Sized {
    const KIND: ParamKind;
    fn to_value(&self) -> ParamValue;
    fn from_value(v: &ParamValue) -> Result<Self, String>;
    fn as_number(&self) -> Option<f64> {
        None
    }
}

fn type_mismatch(expected: ParamKind, v: &ParamValue) -> String {
    format!("expected a {}, got {v}", expected.name())
}

impl ParamType for f64 {
    const KIND: ParamKind = ParamKind::Double;
    fn to_value(&self) -> ParamValue {
        ParamValue::Double(*self)
    }
    fn from_value(v: &ParamValue) -> Result<Self, String> {
        // As rclcpp: the type must match, an integer is not taken for a double.
        let x = match v {
            ParamValue::Double(d) => *d,
            ParamValue::Integer(i) => {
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

impl ParamType for u32 {
    const KIND: ParamKind = ParamKind::Integer;
    fn to_value(&self) -> ParamValue {
        ParamValue::Integer(i64::from(*self))
    }
    fn from_value(v: &ParamValue) -> Result<Self, String> {
        match v {
            ParamValue::Integer(i) => {
                u32::try_from(*i).map_err(|_| format!("{i} is not a non-negative 32-bit integer"))
            }
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
    fn as_number(&self) -> Option<f64> {
        Some(f64::from(*self))
    }
}

impl ParamType for bool {
    const KIND: ParamKind = ParamKind::Bool;
    fn to_value(&self) -> ParamValue {
        ParamValue::Bool(*self)
    }
    fn from_value(v: &ParamValue) -> Result<Self, String> {
        match v {
            ParamValue::Bool(b) => Ok(*b),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

impl ParamType for String {
    const KIND: ParamKind = ParamKind::String;
    fn to_value(&self) -> ParamValue {
        ParamValue::String(self.clone())
    }
    fn from_value(v: &ParamValue) -> Result<Self, String> {
        match v {
            ParamValue::String(s) => Ok(s.clone()),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

impl ParamType for Vec<String> {
    const KIND: ParamKind = ParamKind::StringArray;
    fn to_value(&self) -> ParamValue {
        ParamValue::StringArray(self.clone())
    }
    fn from_value(v: &ParamValue) -> Result<Self, String> {
        match v {
            ParamValue::StringArray(s) => Ok(s.clone()),
            _ => Err(type_mismatch(Self::KIND, v)),
        }
    }
}

impl ParamType for Side {
    const KIND: ParamKind = ParamKind::String;
    fn to_value(&self) -> ParamValue {
        ParamValue::String(self.name().to_string())
    }
    fn from_value(v: &ParamValue) -> Result<Self, String> {
        match v {
            ParamValue::String(s) if s == "left" => Ok(Side::Left),
            ParamValue::String(s) if s == "right" => Ok(Side::Right),
            ParamValue::String(s) => Err(format!("{s:?} is neither \"left\" nor \"right\"")),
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

impl GaitParams {
    /// What planned motions keep away from.
    pub fn planning_limits(&self) -> crate::robot::body::PlanningLimits {
        crate::robot::body::PlanningLimits {
            knee_bend_min: self.knee_bend_min,
            joint_margin: self.joint_limit_margin,
        }
    }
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
    pub record_path: String,
}

macro_rules! param_table {
    ($( ($name:literal, [$($path:ident).+], $ty:ty, $range:expr, $ro:expr, $desc:literal) ),* $(,)?) => {
        /// Every parameter of the node.
        pub const DESCRIPTORS: &[ParamDescriptor] = &[
            $( ParamDescriptor {
                name: $name,
                kind: <$ty as ParamType>::KIND,
                range: $range,
                read_only: $ro,
                description: $desc,
            }, )*
        ];

        impl Params {
            /// The current value of a parameter, or None if there is no such parameter.
            pub fn get(&self, name: &str) -> Option<ParamValue> {
                match name {
                    $( $name => Some(ParamType::to_value(&self.$($path).+)), )*
                    _ => None,
                }
            }

            /// Sets one parameter after checking its type and range. Cross-parameter checks are
            /// [`Params::validate`]'s job; on error nothing changes.
            pub fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
                match name {
                    $( $name => {
                        let v: $ty = <$ty as ParamType>::from_value(value)
                            .map_err(|r| ParamError::new(name, r))?;
                        let range: Option<(f64, f64)> = $range;
                        check_range(name, ParamType::as_number(&v), range)?;
                        self.$($path).+ = v;
                        Ok(())
                    } )*
                    _ => Err(ParamError::new(name, "no such parameter")),
                }
            }
        }
    };
}

fn check_range(name: &str, v: Option<f64>, range: Option<(f64, f64)>) -> Result<(), ParamError> {
    if let (Some(x), Some((lo, hi))) = (v, range) {
        if x < lo {
            return Err(ParamError::new(
                name,
                format!("{x} is below the minimum {lo}"),
            ));
        }
        if x > hi {
            return Err(ParamError::new(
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
    ("record_path", [record_path], String, None, true,
     "write a rosbag2 (MCAP) recording of all topics to this path; empty: no recording"),
}

impl Params {
    /// The bundled Dany Walker defaults.
    pub fn bundled() -> Result<Params, LoadError> {
        let mut p = Params::built_in();
        p.apply_yaml(
            BUNDLED_PARAMS,
            "params/dany_walker.yaml (bundled)",
            DEFAULT_NODE_FQN,
        )?;
        Ok(p)
    }

    /// Loads a ROS 2 parameter file on top of the bundled defaults, for the node
    /// [`DEFAULT_NODE_FQN`]; a file with nothing for it is an error.
    pub fn load_file(path: &Path) -> Result<Params, LoadError> {
        let mut p = Params::bundled()?;
        p.apply_file(path, DEFAULT_NODE_FQN)?;
        Ok(p)
    }

    /// Applies a ROS 2 parameter file (`<node>: ros__parameters: {...}`, `/**` and the other
    /// wildcards of rcl) on top of `self`, for the node with fully qualified name `fqn`.
    /// Nothing changes on error.
    pub fn apply_file(&mut self, path: &Path, fqn: &str) -> Result<(), LoadError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            file: file.clone(),
            source,
        })?;
        self.apply_yaml(&text, &file, fqn)
    }

    fn apply_yaml(&mut self, text: &str, file: &str, fqn: &str) -> Result<(), LoadError> {
        let overrides = parse_params_yaml(text, file).map_err(LoadError::File)?;
        let addressed = overrides.nodes.iter().any(|n| {
            n.node == "/**" || n.node == fqn || crate::ros_args::node_key_matches(&n.node, fqn)
        });
        let entries = overrides.for_node(fqn);
        if !addressed {
            return Err(LoadError::NoSection {
                file: file.to_string(),
                node: fqn.to_string(),
            });
        }
        self.apply_all(&entries, file)
    }

    /// Applies (name, value) pairs, then the cross-checks; `origin` names where they came from
    /// in errors. Nothing changes on error.
    pub fn apply_all(
        &mut self,
        entries: &[(String, ParamValue)],
        origin: &str,
    ) -> Result<(), LoadError> {
        let mut next = self.clone();
        for (key, value) in entries {
            next.set(key, value).map_err(|e| LoadError::Value {
                file: origin.to_string(),
                key: key.clone(),
                reason: e.reason,
            })?;
        }
        next.validate().map_err(|e| LoadError::Value {
            file: origin.to_string(),
            key: e.name,
            reason: e.reason,
        })?;
        *self = next;
        Ok(())
    }

    /// Checks between parameters that need no robot model.
    pub fn validate(&self) -> Result<(), ParamError> {
        let c = &self.contact;
        if c.release_force >= c.touchdown_force {
            return Err(ParamError::new(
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
                return Err(ParamError::new(
                    name,
                    format!("needs exactly 5 joints (hip roll, hip pitch, knee, ankle pitch, ankle roll), got {}", list.len()),
                ));
            }
        }
        for (name, list) in [
            ("sensors.left_frames", &self.sensors.left_frames),
            ("sensors.right_frames", &self.sensors.right_frames),
        ] {
            if list.is_empty() || list.len() > crate::zmp::MAX_SENSORS {
                return Err(ParamError::new(
                    name,
                    format!(
                        "needs 1 to {} sensor frames, got {}",
                        crate::zmp::MAX_SENSORS,
                        list.len()
                    ),
                ));
            }
        }
        let g = &self.gait;
        if g.step_length.abs() > self.command.max_step_length + 1e-12 {
            return Err(ParamError::new(
                "gait.step_length",
                format!(
                    "|{}| exceeds command.max_step_length ({})",
                    g.step_length, self.command.max_step_length
                ),
            ));
        }
        if g.lateral_step.abs() > self.command.max_lateral_step + 1e-12 {
            return Err(ParamError::new(
                "gait.lateral_step",
                format!(
                    "|{}| exceeds command.max_lateral_step ({})",
                    g.lateral_step, self.command.max_lateral_step
                ),
            ));
        }
        let window = f64::from(self.control.window_points) / self.control.rate_hz;
        if window > 2.0 {
            return Err(ParamError::new(
                "control.window_points",
                format!(
                    "{} points at {} Hz look {window:.2} s ahead; at most 2 s",
                    self.control.window_points, self.control.rate_hz
                ),
            ));
        }
        Ok(())
    }

    /// The parameter values before any file is read: only used as the base the bundled file is
    /// applied to, so that every key of the bundled file is checked like any other file.
    fn built_in() -> Params {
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
            record_path: String::new(),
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

/// A parameter value as it is written in a ROS 2 parameter file.
pub fn value_to_yaml(v: &ParamValue) -> String {
    fn q(s: &str) -> String {
        // Double-quoted YAML scalar: always read back as a string.
        let mut out = String::with_capacity(s.len() + 2);
        out.push('"');
        for c in s.chars() {
            match c {
                '"' => out.push_str("\\\""),
                '\\' => out.push_str("\\\\"),
                '\n' => out.push_str("\\n"),
                '\r' => out.push_str("\\r"),
                '\t' => out.push_str("\\t"),
                // other control characters: YAML folds or refuses them raw
                c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
                c => out.push(c),
            }
        }
        out.push('"');
        out
    }
    let list = |items: Vec<String>| format!("[{}]", items.join(", "));
    match v {
        ParamValue::Bool(b) => b.to_string(),
        ParamValue::Integer(i) => i.to_string(),
        ParamValue::Double(d) => format!("{d:?}"),
        ParamValue::String(s) => q(s),
        ParamValue::BoolArray(a) => list(a.iter().map(|b| b.to_string()).collect()),
        ParamValue::IntegerArray(a) => list(a.iter().map(|i| i.to_string()).collect()),
        ParamValue::DoubleArray(a) => list(a.iter().map(|d| format!("{d:?}")).collect()),
        ParamValue::StringArray(a) => list(a.iter().map(|s| q(s)).collect()),
    }
}

impl Params {
    /// Every parameter as a ROS 2 parameter file for the node `fqn` (one dotted name per
    /// line), which [`Params::apply_file`] reads back to the same values.
    pub fn to_yaml(&self, fqn: &str) -> String {
        let mut s = format!("{fqn}:\n  ros__parameters:\n");
        for d in DESCRIPTORS {
            if let Some(v) = self.get(d.name) {
                s.push_str(&format!("    {}: {}\n", d.name, value_to_yaml(&v)));
            }
        }
        s
    }
}

/// Looks up a descriptor by name.
pub fn descriptor(name: &str) -> Option<&'static ParamDescriptor> {
    DESCRIPTORS.iter().find(|d| d.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_defaults_load_and_cover_every_parameter() {
        let p = Params::bundled().expect("bundled params load");
        let entries = parse_params_yaml(BUNDLED_PARAMS, "bundled")
            .expect("parse")
            .for_node(DEFAULT_NODE_FQN);
        for d in DESCRIPTORS {
            assert!(
                entries.iter().any(|(k, _)| k == d.name),
                "bundled file lacks {}",
                d.name
            );
            assert!(p.get(d.name).is_some());
        }
        assert_eq!(p.robot.left_leg_joints.len(), 5);
    }

    #[test]
    fn set_refuses_out_of_range_and_keeps_old_value() {
        let mut p = Params::bundled().expect("bundled");
        let before = p.clone();
        let e = p
            .set("gait.single_support_duration", &ParamValue::Double(0.01))
            .unwrap_err();
        assert!(e.reason.contains("below the minimum"), "{e}");
        let e = p
            .set("control.rate_hz", &ParamValue::String("fast".into()))
            .unwrap_err();
        assert!(e.reason.contains("expected a double"), "{e}");
        let e = p
            .set("gait.hip_height", &ParamValue::Double(f64::NAN))
            .unwrap_err();
        assert!(e.reason.contains("finite"), "{e}");
        assert!(p.set("no.such", &ParamValue::Bool(true)).is_err());
        assert_eq!(p, before);
        let e = p
            .set("gait.single_support_duration", &ParamValue::Integer(3))
            .unwrap_err();
        assert!(e.reason.contains("write 3.0 for a double"), "{e}");
    }

    #[test]
    fn file_errors_name_file_key_and_reason() {
        let text = "pta_walker:\n  ros__parameters:\n    gait:\n      tv_ratio: 1.5\n";
        let mut p = Params::bundled().expect("bundled");
        let e = p
            .apply_yaml(text, "x.yaml", DEFAULT_NODE_FQN)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x.yaml") && e.contains("gait.tv_ratio") && e.contains("above the maximum"),
            "{e}"
        );
        let e = p
            .apply_yaml(
                "pta_walker:\n  ros__parameters:\n    gait.bogus: 1\n",
                "y.yaml",
                DEFAULT_NODE_FQN,
            )
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("y.yaml") && e.contains("gait.bogus") && e.contains("no such parameter"),
            "{e}"
        );
        let e = p
            .apply_yaml(
                "other_node:\n  ros__parameters: {}\n",
                "z.yaml",
                DEFAULT_NODE_FQN,
            )
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("z.yaml") && e.contains("no parameters for node /pta_walker"),
            "{e}"
        );
        let e = p
            .apply_yaml("pta_walker: [", "s.yaml", DEFAULT_NODE_FQN)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.yaml:") && e.contains("YAML syntax error"),
            "{e}"
        );
    }

    #[test]
    fn an_empty_section_for_the_node_is_no_error() {
        let mut p = Params::bundled().expect("bundled");
        let before = p.clone();
        p.apply_yaml("/**:\n  ros__parameters: {}\n", "e.yaml", DEFAULT_NODE_FQN)
            .expect("nothing to change");
        assert_eq!(p, before);
    }

    #[test]
    fn wildcard_and_namespaced_sections_apply() {
        let text = "/**:\n  ros__parameters:\n    control.rate_hz: 500.0\n/robots/walker:\n  ros__parameters:\n    control:\n      window_points: 7\n";
        let mut p = Params::bundled().expect("bundled");
        p.apply_yaml(text, "w.yaml", "/robots/walker")
            .expect("apply");
        assert_eq!(p.control.rate_hz, 500.0);
        assert_eq!(p.control.window_points, 7);
    }

    #[test]
    fn yaml_dump_reads_back_to_the_same_values() {
        let mut p = Params::bundled().expect("bundled");
        p.set("gait.step_length", &ParamValue::Double(-0.0625))
            .expect("set");
        p.set(
            "robot.urdf_path",
            &ParamValue::String("/a \"quoted\" path\\x\r\t\u{1}end".into()),
        )
        .expect("set");
        p.set("command.steps", &ParamValue::Integer(7))
            .expect("set");
        let text = p.to_yaml("/ns/walker");
        let mut q = Params::bundled().expect("bundled");
        q.apply_yaml(&text, "dump", "/ns/walker")
            .expect("reads back");
        assert_eq!(p, q, "{text}");
    }

    #[test]
    fn cross_checks() {
        let mut p = Params::bundled().expect("bundled");
        p.contact.release_force = p.contact.touchdown_force;
        assert_eq!(p.validate().unwrap_err().name, "contact.release_force");
        let mut p = Params::bundled().expect("bundled");
        p.robot.left_leg_joints.pop();
        assert_eq!(p.validate().unwrap_err().name, "robot.left_leg_joints");
    }
}
