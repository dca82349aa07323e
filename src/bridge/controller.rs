//! What the runtime and a controller exchange each tick: the inputs taken since the last tick,
//! the tick's time, and what to publish. Pure data and a trait: no DDS, no clock.

use crate::bridge::param_table::ParamSet;
use crate::msgs::{
    DiagnosticStatus, FootPressure, Imu, JointState, JointTrajectory, MarkerArray, Odometry,
    PointStamped, TFMessage, Time, Twist, WalkState, WrenchStamped,
};
use ros_args::ParamValue;
use std::time::Duration;

/// An input: the samples taken this tick, and the newest sample ever, with when it arrived
/// (node time).
///
/// Arrival, not the tick that took it: on system time a sample's arrival is the time RustDDS's
/// event-loop thread took it off the socket (capped at the tick's time: a sample that came
/// while a late tick was waking up is as fresh as the tick), so a control thread that was
/// starved and reads its queue late sees how old the data really is, and a sample that came
/// in time is never called stale because the thread got to it late. On sim time it is the
/// tick that took it (the lockstep with the simulator delivers a tick's inputs before its
/// `/clock`).
#[derive(Debug, Clone)]
pub struct Latest<T> {
    pub msg: Option<T>,
    /// Node time at which the newest sample arrived.
    pub received_at: Option<Time>,
    /// Samples taken this tick, oldest first (the buffer is reused from tick to tick).
    pub batch: Vec<T>,
    /// When each sample of `batch` arrived (node time, at most the tick's time).
    pub arrivals: Vec<Time>,
    /// `batch.len()`.
    pub new: usize,
    pub total: u64,
    /// Samples that were waiting but superseded: more than one tick takes (the oldest are
    /// dropped so the tick gets the newest), counted.
    pub superseded: u64,
}

impl<T> Default for Latest<T> {
    fn default() -> Self {
        Latest {
            msg: None,
            received_at: None,
            batch: Vec::new(),
            arrivals: Vec::new(),
            new: 0,
            total: 0,
            superseded: 0,
        }
    }
}

impl<T> Latest<T> {
    /// When `batch[i]` arrived; `now` (the tick) if unknown.
    pub fn arrival(&self, i: usize, now: Time) -> Time {
        self.arrivals.get(i).copied().unwrap_or(now)
    }

    /// When `batch[i]` arrived, on the walker's time base: `t` (the tick's walker time, node
    /// time `now`) less how long ago it arrived.
    pub fn arrived_at(&self, i: usize, now: Time, t: f64) -> f64 {
        let ago = now.to_nanos() - self.arrival(i, now).to_nanos();
        if ago > 0 {
            t - ago as f64 * 1e-9
        } else {
            t
        }
    }

    /// Seconds since the newest sample, on the node's clock.
    pub fn age(&self, now: Time) -> Option<f64> {
        self.received_at
            .map(|t| (now.to_nanos() - t.to_nanos()) as f64 * 1e-9)
    }
}

/// Everything the controller may read in one tick.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    pub foot_left: Latest<FootPressure>,
    pub foot_right: Latest<FootPressure>,
    pub cmd_vel: Latest<Twist>,
    /// Measured joints (optional: the odometry uses them when they are fresh).
    pub joint_states: Latest<JointState>,
    /// The base link's IMU (optional: fall prediction uses it when it is fresh).
    pub imu: Latest<Imu>,
    /// The soles' force/torque sensors (with `sensors.force_input: wrench`).
    pub wrench_left: Latest<WrenchStamped>,
    pub wrench_right: Latest<WrenchStamped>,
}

/// The tick being run.
#[derive(Debug, Clone, Copy)]
pub struct TickInfo {
    pub index: u64,
    /// The tick's time (sim time or system time), on the control-period grid.
    pub now: Time,
    pub period: Duration,
    /// Grid points skipped before this tick (the loop was late or the clock jumped).
    pub missed: u64,
}

/// What one tick publishes (each optional).
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    pub trajectory: Option<JointTrajectory>,
    pub state: Option<WalkState>,
    pub zmp: Option<PointStamped>,
    /// `/tf`: odom -> base_link (and the planned sole targets when asked for).
    pub tf: Option<TFMessage>,
    pub odom: Option<Odometry>,
    /// `~/markers`, at `markers.rate_hz`.
    pub markers: Option<MarkerArray>,
}

/// The per-tick logic. Pure: no I/O, time comes in as an argument.
pub trait Controller {
    fn tick(&mut self, tick: &TickInfo, inputs: &Inputs) -> Outputs;

    /// Whether the inputs taken since the last tick call for a tick now, out of the fixed-rate
    /// cycle (a foot-pressure sample that changes a sole's contact state); the runtime then
    /// ticks at once with them, and the grid goes on. No by default.
    fn wants_tick_now(&self, _inputs: &Inputs) -> bool {
        false
    }

    /// The tick out of the cycle that [`Controller::wants_tick_now`] asked for; by default a
    /// tick like any other. Its outputs must not depend on its being out of the cycle beyond
    /// its time and inputs (replay runs it as a tick).
    fn tick_now(&mut self, tick: &TickInfo, inputs: &Inputs) -> Outputs {
        self.tick(tick, inputs)
    }

    /// Accepted parameter changes (already validated), with the full new set.
    fn parameters_changed(&mut self, _changed: &[(String, ParamValue)], _all: &ParamSet) {}

    /// Extra diagnostics, published with the loop's own once a second.
    fn diagnostics(&self, _now: Time) -> Vec<DiagnosticStatus> {
        Vec::new()
    }
}
