//! The ROS 2 messages the node uses, field for field in ROS order, for CDR via serde (the
//! serialisation ros2-client's publishers and subscriptions use).
//!
//! CDR maps IDL types to serde as: `bool` -> `bool`, `byte`/`uint8` -> `u8`, `int32` -> `i32`,
//! `uint32` -> `u32`, `float64` -> `f64`, `string` -> `String`, `T[]` -> `Vec<T>`, nested
//! messages -> structs. Constants are Rust associated consts. Every type knows its ROS name
//! through [`RosMessage`].

use ros2_client::Message;
use serde::{Deserialize, Serialize};

/// A message type with a ROS 2 name (`package/msg/Type`).
pub trait RosMessage: Message {
    const PACKAGE: &'static str;
    const NAME: &'static str;

    /// `package/msg/Type`.
    fn ros_type() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The name ros2-client needs to create a topic.
    fn message_type_name() -> ros2_client::MessageTypeName {
        ros2_client::MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

macro_rules! ros_message {
    ($t:ty, $pkg:literal, $name:literal) => {
        impl Message for $t {}
        impl RosMessage for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}

// ---------------------------------------------------------------- builtin_interfaces

/// `builtin_interfaces/msg/Time`.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}
ros_message!(Time, "builtin_interfaces", "Time");

impl Time {
    pub const ZERO: Time = Time { sec: 0, nanosec: 0 };

    /// From nanoseconds since the epoch (negative values are before it). Seconds beyond the
    /// `i32` range saturate.
    pub fn from_nanos(nanos: i64) -> Time {
        let sec = nanos.div_euclid(1_000_000_000);
        let nanosec = nanos.rem_euclid(1_000_000_000);
        Time {
            sec: sec.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32,
            nanosec: nanosec as u32,
        }
    }

    pub fn to_nanos(self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }

    pub fn from_secs_f64(s: f64) -> Time {
        Time::from_nanos((s * 1e9).round() as i64)
    }

    pub fn as_secs_f64(self) -> f64 {
        self.to_nanos() as f64 * 1e-9
    }

    /// The system (wall) clock now.
    pub fn now_system() -> Time {
        match std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH) {
            Ok(d) => Time::from_nanos(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX)),
            Err(_) => Time::ZERO,
        }
    }
}

/// `builtin_interfaces/msg/Duration`. `nanosec` is always in `[0, 1e9)`, also for negative
/// durations (`-0.25 s` is `sec = -1, nanosec = 750_000_000`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct Duration {
    pub sec: i32,
    pub nanosec: u32,
}
ros_message!(Duration, "builtin_interfaces", "Duration");

impl Duration {
    pub fn from_nanos(nanos: i64) -> Duration {
        let t = Time::from_nanos(nanos);
        Duration {
            sec: t.sec,
            nanosec: t.nanosec,
        }
    }

    pub fn to_nanos(self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }

    pub fn from_secs_f64(s: f64) -> Duration {
        Duration::from_nanos((s * 1e9).round() as i64)
    }

    pub fn as_secs_f64(self) -> f64 {
        self.to_nanos() as f64 * 1e-9
    }
}

// ---------------------------------------------------------------- std_msgs

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}
ros_message!(Header, "std_msgs", "Header");

// ---------------------------------------------------------------- geometry_msgs

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}
ros_message!(Point, "geometry_msgs", "Point");

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}
ros_message!(Vector3, "geometry_msgs", "Vector3");

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}
ros_message!(Twist, "geometry_msgs", "Twist");

/// `geometry_msgs/msg/PointStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PointStamped {
    pub header: Header,
    pub point: Point,
}
ros_message!(PointStamped, "geometry_msgs", "PointStamped");

/// `geometry_msgs/msg/Quaternion` (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}
ros_message!(Quaternion, "geometry_msgs", "Quaternion");

impl Default for Quaternion {
    /// The identity rotation (as the ROS default: w = 1).
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}
ros_message!(Pose, "geometry_msgs", "Pose");

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}
ros_message!(Transform, "geometry_msgs", "Transform");

/// `geometry_msgs/msg/TransformStamped`: `child_frame_id` in `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}
ros_message!(TransformStamped, "geometry_msgs", "TransformStamped");

/// A `float64[36]` (a 6x6 covariance, row major): CDR writes a fixed array without a length,
/// as serde writes a tuple.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Covariance, A::Error> {
                let mut out = [0.0; 36];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(out))
            }
        }
        d.deserialize_tuple(36, V)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: Covariance,
}
ros_message!(PoseWithCovariance, "geometry_msgs", "PoseWithCovariance");

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: Covariance,
}
ros_message!(TwistWithCovariance, "geometry_msgs", "TwistWithCovariance");

/// `geometry_msgs/msg/Wrench`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Wrench {
    pub force: Vector3,
    pub torque: Vector3,
}
ros_message!(Wrench, "geometry_msgs", "Wrench");

/// `geometry_msgs/msg/WrenchStamped` (a 6-axis force/torque sensor under a sole).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WrenchStamped {
    pub header: Header,
    pub wrench: Wrench,
}
ros_message!(WrenchStamped, "geometry_msgs", "WrenchStamped");

// ---------------------------------------------------------------- nav_msgs, tf2_msgs

/// `nav_msgs/msg/Odometry`: pose in `header.frame_id`, twist in `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}
ros_message!(Odometry, "nav_msgs", "Odometry");

/// `tf2_msgs/msg/TFMessage` (what `/tf` carries).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}
ros_message!(TFMessage, "tf2_msgs", "TFMessage");

// ---------------------------------------------------------------- std_msgs, sensor_msgs

/// `std_msgs/msg/String` (what `robot_description` carries).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    pub data: String,
}
ros_message!(StringMsg, "std_msgs", "String");

/// `std_msgs/msg/ColorRGBA`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}
ros_message!(ColorRGBA, "std_msgs", "ColorRGBA");

/// `sensor_msgs/msg/CompressedImage` (a member of Marker; always empty here).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    pub data: Vec<u8>,
}
ros_message!(CompressedImage, "sensor_msgs", "CompressedImage");

// ---------------------------------------------------------------- visualization_msgs

/// `visualization_msgs/msg/UVCoordinate`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    pub u: f32,
    pub v: f32,
}
ros_message!(UVCoordinate, "visualization_msgs", "UVCoordinate");

/// `visualization_msgs/msg/MeshFile`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    pub filename: String,
    pub data: Vec<u8>,
}
ros_message!(MeshFile, "visualization_msgs", "MeshFile");

/// `visualization_msgs/msg/Marker`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    #[serde(rename = "type")]
    pub kind: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRGBA,
    pub lifetime: Duration,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRGBA>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UVCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}
ros_message!(Marker, "visualization_msgs", "Marker");

impl Marker {
    pub const CUBE: i32 = 1;
    pub const SPHERE: i32 = 2;
    pub const LINE_STRIP: i32 = 4;
    pub const SPHERE_LIST: i32 = 7;
    pub const ADD: i32 = 0;
    pub const DELETE: i32 = 2;
}

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}
ros_message!(MarkerArray, "visualization_msgs", "MarkerArray");

// ---------------------------------------------------------------- trajectory_msgs

/// `trajectory_msgs/msg/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    pub effort: Vec<f64>,
    pub time_from_start: Duration,
}
ros_message!(
    JointTrajectoryPoint,
    "trajectory_msgs",
    "JointTrajectoryPoint"
);

/// `trajectory_msgs/msg/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectory {
    pub header: Header,
    pub joint_names: Vec<String>,
    pub points: Vec<JointTrajectoryPoint>,
}
ros_message!(JointTrajectory, "trajectory_msgs", "JointTrajectory");

// ---------------------------------------------------------------- sensor_msgs

/// `sensor_msgs/msg/JointState` (published by the simulator).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}
ros_message!(JointState, "sensor_msgs", "JointState");

/// `sensor_msgs/msg/Imu` (the simulator publishes one at the base link). A covariance's
/// element 0 of -1 means that quantity is not given (REP 145).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Imu {
    pub header: Header,
    pub orientation: Quaternion,
    pub orientation_covariance: [f64; 9],
    pub angular_velocity: Vector3,
    pub angular_velocity_covariance: [f64; 9],
    pub linear_acceleration: Vector3,
    pub linear_acceleration_covariance: [f64; 9],
}
ros_message!(Imu, "sensor_msgs", "Imu");

// ---------------------------------------------------------------- rosgraph_msgs

/// `rosgraph_msgs/msg/Clock`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Clock {
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock");

// ---------------------------------------------------------------- diagnostic_msgs

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}
ros_message!(KeyValue, "diagnostic_msgs", "KeyValue");

impl KeyValue {
    pub fn new(key: impl Into<String>, value: impl ToString) -> Self {
        KeyValue {
            key: key.into(),
            value: value.to_string(),
        }
    }
}

/// `diagnostic_msgs/msg/DiagnosticStatus`. `level` is a ROS `byte`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}
ros_message!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus");

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");

// ---------------------------------------------------------------- rcl_interfaces

/// `rcl_interfaces/msg/Log` (what `/rosout` carries). ros2-client publishes rosout with its
/// own `ros2_client::Log`; this one is for reading `/rosout` and for tests.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Log {
    pub stamp: Time,
    pub level: u8,
    pub name: String,
    pub msg: String,
    pub file: String,
    pub function: String,
    pub line: u32,
}
ros_message!(Log, "rcl_interfaces", "Log");

impl Log {
    pub const DEBUG: u8 = 10;
    pub const INFO: u8 = 20;
    pub const WARN: u8 = 30;
    pub const ERROR: u8 = 40;
    pub const FATAL: u8 = 50;
}

// ---------------------------------------------------------------- pta_walker_msgs

/// `pta_walker_msgs/msg/FootPressure`: the force sensors under one sole.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FootPressure {
    /// `stamp`: when the forces were sampled; `frame_id`: the sole frame (e.g. `l_sole`).
    pub header: Header,
    /// One normal force per sensor, newtons, >= 0, in the order of the sensor frames named in
    /// the node's parameters.
    pub forces: Vec<f64>,
}
ros_message!(FootPressure, "pta_walker_msgs", "FootPressure");

/// `pta_walker_msgs/msg/WalkState`: the controller's state, published on `~/state`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WalkState {
    pub header: Header,
    pub phase: u8,
    /// `stand`, `start`, `single`, `double` or `stop`.
    pub phase_name: String,
    pub support: u8,
    /// Number of single-support phases begun since start-up.
    pub step_index: u32,
    pub time_in_phase: f64,
    pub phase_duration: f64,
    pub sensors_live: bool,
    pub swing_contact: bool,
    /// NaN when sensors are not live.
    pub zmp_measured: Point,
    pub zmp_model: Point,
    pub stability_margin: f64,
    pub model_margin: f64,
    pub hip_target: Point,
    pub left_foot_target: Point,
    pub right_foot_target: Point,
    pub hip_feedback_offset: Vector3,
}
ros_message!(WalkState, "pta_walker_msgs", "WalkState");

impl WalkState {
    pub const PHASE_STAND: u8 = 0;
    pub const PHASE_START: u8 = 1;
    pub const PHASE_SINGLE_SUPPORT: u8 = 2;
    pub const PHASE_DOUBLE_SUPPORT: u8 = 3;
    pub const PHASE_STOP: u8 = 4;
    pub const PHASE_HALT: u8 = 5;
    pub const PHASE_CATCH: u8 = 6;
    pub const SUPPORT_BOTH: u8 = 0;
    pub const SUPPORT_LEFT: u8 = 1;
    pub const SUPPORT_RIGHT: u8 = 2;
}

// ---------------------------------------------------------------- wire form

/// The CDR encapsulation header ros2-client (RustDDS) puts in front of every sample:
/// representation `CDR_LE` (`0x00 0x01`) and options `0x00 0x00` (RustDDS does not pad the
/// body to a multiple of 4 nor record padding in the options).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// The bytes of `msg` as a ros2-client publisher puts them on the wire: the same serializer
/// adapter its DataWriter uses, behind the encapsulation header.
pub fn to_wire_bytes<M: Serialize>(msg: &M) -> Result<Vec<u8>, String> {
    use rustdds::no_key::SerializerAdapter;
    use rustdds::serialization::CDRSerializerAdapter;
    let body =
        <CDRSerializerAdapter<M, byteorder::LittleEndian> as SerializerAdapter<M>>::to_bytes(msg)
            .map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Decodes wire bytes (encapsulation header + CDR, either endianness).
pub fn from_wire_bytes<M: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<M, String> {
    use rustdds::RepresentationIdentifier as Rep;
    if bytes.len() < 4 {
        return Err(format!(
            "{} bytes is too short for a CDR sample",
            bytes.len()
        ));
    }
    let rep = Rep::from_bytes(&bytes[..2]).map_err(|e| e.to_string())?;
    if rep != Rep::CDR_LE && rep != Rep::CDR_BE {
        return Err(format!(
            "unsupported encapsulation {:02x} {:02x}",
            bytes[0], bytes[1]
        ));
    }
    rustdds::serialization::deserialize_from_cdr_with_rep_id::<M>(&bytes[4..], rep)
        .map(|(m, _)| m)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_conversions() {
        assert_eq!(
            Time::from_nanos(1_500_000_000),
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(
            Time::from_nanos(-250_000_000),
            Time {
                sec: -1,
                nanosec: 750_000_000
            }
        );
        assert_eq!(Time::from_nanos(-250_000_000).to_nanos(), -250_000_000);
        assert_eq!(Duration::from_secs_f64(0.005).to_nanos(), 5_000_000);
        assert_eq!(Time::from_secs_f64(2.25).as_secs_f64(), 2.25);
    }

    #[test]
    fn type_names() {
        assert_eq!(
            JointTrajectory::ros_type(),
            "trajectory_msgs/msg/JointTrajectory"
        );
        assert_eq!(WalkState::ros_type(), "pta_walker_msgs/msg/WalkState");
        assert_eq!(
            Clock::message_type_name().dds_msg_type(),
            "rosgraph_msgs::msg::dds_::Clock_"
        );
    }

    #[test]
    fn cdr_layout_and_round_trip() {
        // std_msgs/Header{stamp: {1, 2}, frame_id: "ab"}: sec, nanosec, len 3, "ab\0".
        let h = Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "ab".into(),
        };
        let b = to_wire_bytes(&h).unwrap();
        assert_eq!(
            b,
            [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]
        );
        assert_eq!(from_wire_bytes::<Header>(&b).unwrap(), h);

        // A float64[] after a 3-byte string is aligned to 8 from the start of the body.
        let fp = FootPressure {
            header: Header {
                stamp: Time::ZERO,
                frame_id: "l".into(),
            },
            forces: vec![1.0],
        };
        let b = to_wire_bytes(&fp).unwrap();
        // 4 header + 8 stamp + 4 len + 2 "l\0" = body offset 14 -> length at 16, data at 24.
        assert_eq!(b.len(), 4 + 24 + 8);
        assert_eq!(from_wire_bytes::<FootPressure>(&b).unwrap(), fp);
        assert!(from_wire_bytes::<FootPressure>(&b[..3]).is_err());
    }
}

/// The .msg texts of this project's own interface package (`msg/`), for recording.
pub const PTA_WALKER_MSGS: &[(&str, &str)] = &[
    (
        "pta_walker_msgs/msg/FootPressure",
        include_str!("../msg/msg/FootPressure.msg"),
    ),
    (
        "pta_walker_msgs/msg/WalkState",
        include_str!("../msg/msg/WalkState.msg"),
    ),
];

/// The definitions a bag of the node needs: the standard ones and [`PTA_WALKER_MSGS`].
pub fn type_registry() -> rosbag2_mcap::TypeRegistry {
    let mut reg = rosbag2_mcap::TypeRegistry::builtin();
    for (name, text) in PTA_WALKER_MSGS {
        // Compiled-in texts that the unit test below parses: adding them cannot fail.
        let _ = reg.add(name, text);
    }
    reg
}

/// Bag options with [`type_registry`], the defaults otherwise.
pub fn bag_options() -> rosbag2_mcap::BagOptions {
    rosbag2_mcap::BagOptions {
        registry: type_registry(),
        ..rosbag2_mcap::BagOptions::default()
    }
}

#[cfg(test)]
mod registry_tests {
    #[test]
    fn the_projects_definitions_parse() {
        let mut reg = rosbag2_mcap::TypeRegistry::builtin();
        for (name, text) in super::PTA_WALKER_MSGS {
            reg.add(name, text).expect("parses");
            assert!(reg.type_hash(name).expect("hash").starts_with("RIHS01_"));
        }
    }
}
