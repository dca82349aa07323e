//! What a tick reports besides its status: the events of the tick and the running counters.

use super::fall::FallCause;
use super::push::{CatchStep, Push};
use crate::frames::{Odom, Point2, Side, Sole, Support, Vector2};
use crate::gait::trajectory::PhaseKind;

/// How a swing ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Touchdown {
    /// Contact before the planned end: higher ground; the swing ended there.
    Early,
    /// Contact at the planned end.
    OnTime,
    /// No contact at the planned end: the foot kept descending.
    LateSearch,
    /// Contact found while descending beyond the planned height.
    Late,
    /// The descent reached its bound without contact; the robot stops in double support.
    NoContact,
    /// Open loop: the phase ended on time, with no sensors to confirm it.
    Timed,
}

/// What happened during a tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    PhaseStarted {
        kind: PhaseKind,
        support: Support,
        step: u32,
    },
    Touchdown {
        side: Side,
        kind: Touchdown,
        /// Time into the single support.
        at: f64,
        /// The swing foot's commanded height at the touchdown above the ground its landing
        /// was planned on [m] (a step up is positive; None where no contact was made).
        height: Option<f64>,
    },
    /// The search for lower ground is shorter than `contact.late_descent_max` (`asked`): at
    /// `depth` below the planned landing the legs end (the planning IK's limits).
    DescentLimited {
        side: Side,
        depth: f64,
        asked: f64,
    },
    /// The landed foot's foothold was rejected: its sensors' CoP stayed at `cop` (sole frame),
    /// only part of the sole is supported. `shift`: the foot is lifted and re-placed that far
    /// (odom); None: out of re-placements, the foothold is kept.
    FootholdRejected {
        side: Side,
        cop: Point2<Sole>,
        shift: Option<Vector2<Odom>>,
    },
    /// A fall is predicted: the walk halts.
    FallPredicted(FallCause),
    /// The pelvis leans fast (imu): a push, or tipping over the stance sole's support
    /// (`Push::cause`).
    PushRecognised(Push),
    /// The lean's capture point is beyond the stance sole: the swing foot `side` steps there.
    CatchStep {
        side: Side,
        step: CatchStep,
    },
    SensorsLive(bool),
    ParamsApplied,
}

/// Running totals, for diagnostics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Counters {
    pub ticks: u64,
    pub steps: u64,
    pub early_touchdowns: u64,
    pub late_touchdowns: u64,
    pub landings_without_contact: u64,
    /// Searches for lower ground cut short where the legs end.
    pub limited_descents: u64,
    /// Setpoints with at least one joint clamped into its limits.
    pub clamped_setpoints: u64,
    /// Setpoints whose targets the legs could not reach (the previous setpoint was held).
    pub unreachable_setpoints: u64,
    /// Window points moved back within the joints' velocity limits (a target that jumped, or
    /// came back within reach after being held).
    pub rate_limited_setpoints: u64,
    pub rejected_wrong_length: u64,
    pub rejected_not_finite: u64,
    pub rejected_negative: u64,
    pub accepted_pressure: u64,
    /// Steps whose design search had to be finished inside one tick (a command or gait change
    /// shortly before the step boundary).
    pub synchronous_searches: u64,
    /// Landed feet lifted and re-placed because only part of the sole was supported.
    pub foot_replacements: u64,
    /// Footholds rejected but kept, the foot's re-placements used up.
    pub footholds_kept: u64,
    /// Falls predicted (each halted the walk).
    pub falls_predicted: u64,
    /// Pushes recognised from the imu, the pelvis found tipping over its support (terrain, not
    /// a push), and the steps taken to catch either.
    pub pushes_recognised: u64,
    pub tippings_recognised: u64,
    pub catch_steps: u64,
}
