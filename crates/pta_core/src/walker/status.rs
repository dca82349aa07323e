//! The walker's outputs: the status of a tick and the points of the setpoint window. Both are
//! computed anew every tick; nothing in them is read back as memory.

use super::fall::FallCause;
use crate::frames::{Odom, Point2, Support, Vector2};
use crate::gait::trajectory::{CartesianTargets, PhaseKind};
use crate::robot::{BodyError, JointTargets};

/// One point of the setpoint window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    /// Absolute time (the walker's time base).
    pub time: f64,
    pub joints: JointTargets,
}

/// The walker's state after a tick.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    pub time: f64,
    pub phase: PhaseKind,
    pub support: Support,
    pub step: u32,
    pub time_in_phase: f64,
    pub phase_duration: f64,
    pub sensors_live: bool,
    pub swing_contact: bool,
    /// Centre of pressure of the loaded sensors (None unless the sensors are live and loaded).
    pub zmp_measured: Option<Point2<Odom>>,
    /// Model ZMP of this tick's targets (None in free fall).
    pub zmp_model: Option<Point2<Odom>>,
    /// Margin of the ZMP in use: measured when live, model otherwise.
    pub margin: f64,
    pub model_margin: f64,
    /// Targets of this tick (hip including the feedback offset).
    pub targets: CartesianTargets,
    /// The ZMP feedback's hip offset in this tick's targets.
    pub feedback_offset: Vector2<Odom>,
    pub joints: JointTargets,
    /// The most recent setpoint that had to be clamped or held (this tick's own, any window
    /// point, this tick or earlier), and why: a copy of the setpoints' fault diagnostic, not
    /// memory of the walker.
    pub last_fault: Option<BodyError>,
    /// The pelvis's tilt from upright [rad] from a live IMU (None without one).
    pub tilt: Option<f64>,
    /// The walk was halted because a fall was predicted, and why; kept until a new walk is
    /// asked for after a zero command.
    pub halted: Option<FallCause>,
}
