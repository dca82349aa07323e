//! The plan ahead of the current phase: the timeline of scheduled phases and the design
//! searches of steps planned or to plan (the state; `planning` does the planning).

use super::landing_bias::LandingBias;
use super::optimize::{DesignSearch, StepReport};
use super::timeline::{Scheduled, Timeline};

/// The planner's state between ticks.
#[derive(Clone, Debug)]
pub struct Planner {
    pub(super) timeline: Timeline,
    /// The design search for the next step to be planned while walking (the first step's
    /// search belongs to the standing mode).
    pub(super) search: Option<DesignSearch>,
    /// The design of a planned step that an event dropped, to plan it again with.
    pub(super) replan: Option<StepReport>,
    /// The free choices of the most recently planned step.
    pub(super) last_report: Option<StepReport>,
    /// Lateral distance between the feet at the start pose [m].
    separation: f64,
    /// How much higher than the expected ground each foot's landing is commanded.
    pub(super) landing_bias: LandingBias,
    /// Re-placements of the foot being judged since it landed from a commanded step.
    pub(super) foot_replacements: u32,
    /// The single support planned is a re-placement (its landing is judged as another try).
    pub(super) replacing: bool,
}

impl Planner {
    pub fn new(first: Scheduled, separation: f64) -> Planner {
        Planner {
            timeline: Timeline::new(first),
            search: None,
            replan: None,
            last_report: None,
            separation,
            landing_bias: LandingBias::default(),
            foot_replacements: 0,
            replacing: false,
        }
    }

    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    pub fn last_report(&self) -> Option<&StepReport> {
        self.last_report.as_ref()
    }

    pub fn separation(&self) -> f64 {
        self.separation
    }

    pub fn landing_bias(&self) -> &LandingBias {
        &self.landing_bias
    }
}
