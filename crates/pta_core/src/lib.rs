//! The walking core of pta_walker: walking trajectories for small bipeds after Cuevas, Zaldivar,
//! Perez-Cisneros and Ramirez, "Polynomial Trajectory Algorithm for a Biped Robot".
//!
//! Pure and deterministic: time and inputs are arguments; nothing here reads a clock, sleeps,
//! touches a socket or knows ROS. What each part holds (dependencies point down the list):
//! * frames: coordinate frames in the types (`Point3<Odom>`, ...), sides and support.
//! * config: the walker's typed configuration ([`Params`]) and its model-free checks.
//! * robot: the model built from a URDF: chains, limits, masses, soles and sensors; forward
//!   kinematics, closed-form 5-DOF leg IK, static joint torques.
//! * zmp: model ZMP (Eq. 2-3), centre of pressure, support polygon and stability margin.
//! * gait: Hermite segments (Eq. 8-12), the PTA phases (Eq. 13-23), the step sequence.
//! * walker: the per-tick controller ([`Walker`]) and the model-based parameter check
//!   ([`check_params`]).
#![doc = ""]
#![doc = include_str!("../README.md")]

// `pta_core::` paths inside the crate too, so that src/testing.rs serves the unit tests and the
// property tests (tests/properties.rs) alike.
extern crate self as pta_core;

mod config;
mod frames;
mod gait;
mod odometry;
mod robot;
#[cfg(test)]
mod testing;
mod walker;
mod wrench;
mod zmp;

pub use config::Generator;
pub use config::{
    descriptor, CommandParams, ConfigError, ContactParams, ControlParams, Descriptor, FallParams,
    FeedbackParams, GaitParams, MarkerParams, OdometryParams, Params, PushParams, RobotParams,
    SensorParams, ServoParams, Value, ValueKind, DESCRIPTORS, MAX_SENSORS,
};
pub use frames::{
    Base, Motion, Odom, Point2, Point3, Side, Sole, Support, Vector, Vector2, GRAVITY,
};
pub use gait::dispatch::working_state_bytes;
pub use gait::hermite::{Cubic, Sample};
pub use gait::planner::{self, StepCommand, StepStart};
pub use gait::trajectory::{CartesianTargets, Phase, PhaseKind, Traj3};
pub use odometry::{BasePose, CovarianceModel, LeggedOdometry, OdometryEstimate};
pub use robot::{
    check_limits, BodyError, JointInfo, JointTargets, Kinematics, Leg, LegGeometry, LegIkError,
    LegJoints, LimitError, LinkFrame, ModelError, PlanningLimits, RobotModel, SoleRect,
    DRIVEN_JOINTS,
};
pub use walker::mode::Mode;
pub use walker::optimize::{optimise, StepReport};
pub use walker::request::Request;
pub use walker::timeline::{Scheduled, Timeline};
pub use walker::{
    check_params, CatchStep, Contact, Counters, Event, FallCause, ImuReject, PressureReject, Push,
    PushCause, Setpoint, Status, Touchdown, TrunkSample, Walker,
};
pub use wrench::{forces_for_cop, wrench_cop, WrenchReject};
pub use zmp::{model_zmp, Cop, CopAccumulator, Polygon, MAX_VERTICES};
