//! "Adjusting some intermediate positions in order to assure the best ZMP trajectory" (paper,
//! section 1): for each step, the free choices of [`StepDesign`] — the hip's intermediate point
//! x_h1 and the centre of its x travel, the lateral shift and the sway y_he - y_hs — are chosen
//! within their bounds to maximise the smallest model-ZMP margin over the step.
//!
//! In single support the support polygon is the stance sole's rectangle, whose margin is
//! min(margin along x, margin along y); x depends (to first order) only on the x choices and y
//! only on the y choices, so the search alternates two bounded 2-D compass searches, one per
//! axis, each maximising the smaller of its axis margin and the double-support margin. Every
//! sample of a candidate is put through the leg IK and the URDF limits: a candidate that leaves
//! them is infeasible. Deterministic, bounded number of evaluations, no allocation.

use crate::config::GaitParams;
use crate::config::Generator;
use crate::frames::Motion;
use crate::gait::planner::{plan_step, DesignBounds, StepCommand, StepDesign, StepStart};
use crate::gait::trajectory::Phase;
use crate::robot::{BodyError, Kinematics, RobotModel};
use crate::zmp::{model_zmp, Polygon};
use crate::Support;

/// Samples of the single support per evaluation.
const SS_SAMPLES: usize = 24;
/// Samples of the double support per evaluation.
const DS_SAMPLES: usize = 8;
/// Most candidate evaluations per step.
const MAX_EVALUATIONS: usize = 240;
/// Units of work of one evaluation, the unit a search's budget is given in: planning the
/// candidate step, then each of its samples.
pub const EVALUATION_UNITS: usize = 1 + (DS_SAMPLES + 1) + (SS_SAMPLES + 1);
/// Extra knee bend and joint headroom the search keeps over the planning limits [rad].
const SEARCH_EXTRA_KNEE_BEND: f64 = 0.02;
const SEARCH_EXTRA_JOINT_MARGIN: f64 = 0.01;
/// Score of a candidate that leaves the IK or the joint limits.
const INFEASIBLE: f64 = -1.0;

/// How good a candidate is.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Smallest model-ZMP margin over the single support (signed distance to the sole edge).
    pub ss_margin: f64,
    /// Its x and y parts (sole half length / width minus the ZMP's distance from the centre).
    pub ss_margin_x: f64,
    pub ss_margin_y: f64,
    /// Smallest margin over the double support (convex hull of both soles).
    pub ds_margin: f64,
    /// None if every sample is inside the IK's reach and the joint limits.
    pub failure: Option<BodyError>,
}

impl Evaluation {
    pub fn feasible(&self) -> bool {
        self.failure.is_none()
    }
    fn score_x(&self) -> f64 {
        if self.feasible() {
            self.ss_margin_x.min(self.ds_margin)
        } else {
            INFEASIBLE
        }
    }
    fn score_y(&self) -> f64 {
        if self.feasible() {
            self.ss_margin_y.min(self.ds_margin)
        } else {
            INFEASIBLE
        }
    }
}

/// The chosen design of one step and how it scored.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    pub step: u32,
    pub stance: crate::frames::Side,
    pub design: StepDesign,
    pub evaluation: Evaluation,
    pub evaluations: usize,
}

/// The search for one step's design: a resumable state machine, so that a control tick can
/// spend a bounded number of evaluations on it and the result is the same however the work is
/// split across ticks.
#[derive(Clone, Debug)]
pub struct DesignSearch {
    gait: GaitParams,
    start: StepStart,
    cmd: StepCommand,
    separation: f64,
    bounds: DesignBounds,
    design: StepDesign,
    best: Option<Evaluation>,
    stage: Stage,
    steps: [f64; 2],
    min_steps: [f64; 2],
    /// Next (coordinate, direction) pair of the current compass pass: 2 k + (0 for +, 1 for -).
    cursor: usize,
    improved: bool,
    evaluations: usize,
    /// The evaluation under way, when a budget ran out inside it.
    pending: Option<Pending>,
}

/// An evaluation begun: the candidate, its planned step, the samples taken so far.
#[derive(Clone, Debug)]
struct Pending {
    design: StepDesign,
    purpose: Purpose,
    ds: Phase,
    ss: Phase,
    /// The next sample: double support 0..=DS_SAMPLES, then single support.
    next: usize,
    e: Evaluation,
}

/// What an evaluation's result is for.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Purpose {
    /// The initial design.
    Init,
    /// A candidate along coordinate `k` of the current axis.
    Candidate { k: usize },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    Init,
    Search { round: u8, axis: Axis2 },
    Done,
}

/// Rounds of alternating x and y searches.
const ROUNDS: u8 = 2;

impl DesignSearch {
    pub fn new(
        model: &RobotModel,
        gait: &GaitParams,
        start: StepStart,
        cmd: StepCommand,
        separation: f64,
    ) -> DesignSearch {
        let bounds = DesignBounds::new(gait, model.leg(start.stance).sole.half_length());
        DesignSearch {
            gait: gait.clone(),
            start,
            cmd,
            separation,
            design: bounds.initial(gait),
            bounds,
            best: None,
            stage: Stage::Init,
            steps: [0.0; 2],
            min_steps: [0.0; 2],
            cursor: 0,
            improved: false,
            evaluations: 0,
            pending: None,
        }
    }

    /// The inputs the search was made for.
    pub fn gait(&self) -> &GaitParams {
        &self.gait
    }
    pub fn command(&self) -> StepCommand {
        self.cmd
    }
    pub fn start(&self) -> &StepStart {
        &self.start
    }
    pub fn is_done(&self) -> bool {
        self.stage == Stage::Done
    }
    /// Units of work ([`EVALUATION_UNITS`] an evaluation) it may still need if it makes at
    /// most `evaluations` evaluations in all, or the most it may make once it made that many.
    pub fn units_left(&self, evaluations: usize) -> usize {
        if self.is_done() {
            return 0;
        }
        let begun = self.pending.as_ref().map_or(0, |p| 1 + p.next);
        // Once more than `evaluations` are made: the most it may make.
        let total = if evaluations > self.evaluations {
            evaluations.min(MAX_EVALUATIONS + 1)
        } else {
            MAX_EVALUATIONS + 1
        };
        // the evaluations not begun, and the rest of the one under way
        let pending = self
            .pending
            .as_ref()
            .map_or(0, |_| EVALUATION_UNITS.saturating_sub(begun));
        (total.saturating_sub(self.evaluations) * EVALUATION_UNITS + pending).max(1)
    }

    /// Spends at most `budget` units of work ([`EVALUATION_UNITS`] an evaluation, resumed
    /// where the budget ran out); true when the search is complete. The result does not depend
    /// on how the work is split.
    pub fn run(&mut self, model: &RobotModel, kin: &mut Kinematics, budget: usize) -> bool {
        let mut used = 0;
        while used < budget {
            if let Some(mut p) = self.pending.take() {
                let done = self.advance(model, kin, &mut p, budget - used, &mut used);
                if done {
                    self.conclude(p);
                    continue;
                }
                self.pending = Some(p);
                break;
            }
            match self.stage {
                Stage::Done => break,
                Stage::Init => {
                    let design = self.design;
                    self.pending = Some(self.begin(design, Purpose::Init));
                    used += 1;
                }
                Stage::Search { round, axis } => {
                    let active =
                        self.steps[0] > self.min_steps[0] || self.steps[1] > self.min_steps[1];
                    if !active || self.evaluations >= MAX_EVALUATIONS {
                        match axis {
                            Axis2::X => self.enter(round, Axis2::Y),
                            Axis2::Y if round + 1 < ROUNDS => self.enter(round + 1, Axis2::X),
                            Axis2::Y => self.stage = Stage::Done,
                        }
                        continue;
                    }
                    if self.cursor >= 4 {
                        if !self.improved {
                            self.steps = [self.steps[0] * 0.5, self.steps[1] * 0.5];
                        }
                        self.cursor = 0;
                        self.improved = false;
                        continue;
                    }
                    let k = self.cursor / 2;
                    let dir = if self.cursor % 2 == 0 { 1.0 } else { -1.0 };
                    self.cursor += 1;
                    if self.steps[k] <= self.min_steps[k] {
                        continue;
                    }
                    let range = axis.ranges(&self.bounds)[k];
                    let v = axis.get(&self.design, k);
                    let nv = (v + dir * self.steps[k]).clamp(range.0, range.1);
                    if nv == v {
                        continue;
                    }
                    let mut cand = self.design;
                    axis.set(&mut cand, k, nv);
                    self.pending = Some(self.begin(cand, Purpose::Candidate { k }));
                    used += 1;
                }
            }
        }
        self.is_done()
    }

    /// What a finished evaluation decides.
    fn conclude(&mut self, p: Pending) {
        match p.purpose {
            Purpose::Init => {
                self.best = Some(p.e);
                if self.gait.generator == Generator::Pta {
                    self.enter(0, Axis2::X);
                } else {
                    // The free choices are PTA's; the other generators' hip patterns do not
                    // depend on them, and one evaluation checks the step.
                    self.stage = Stage::Done;
                }
            }
            Purpose::Candidate { k } => {
                let Stage::Search { axis, .. } = self.stage else {
                    return;
                };
                let best = self
                    .best
                    .as_ref()
                    .map_or(f64::NEG_INFINITY, |b| axis.score(b));
                if axis.score(&p.e) > best + 1e-9 {
                    self.design = p.design;
                    self.best = Some(p.e);
                    self.improved = true;
                    // First improvement along this coordinate: on to the next one.
                    self.cursor = 2 * (k + 1);
                }
            }
        }
    }

    fn enter(&mut self, round: u8, axis: Axis2) {
        let r = axis.ranges(&self.bounds);
        self.steps = [0.25 * (r[0].1 - r[0].0), 0.25 * (r[1].1 - r[1].0)];
        self.min_steps = [self.steps[0] / 32.0, self.steps[1] / 32.0];
        self.cursor = 0;
        self.improved = false;
        self.stage = Stage::Search { round, axis };
    }

    /// The design found so far and how it scored.
    pub fn report(&self) -> StepReport {
        StepReport {
            step: self.start.step,
            stance: self.start.stance,
            design: self.design,
            evaluation: self.best.clone().unwrap_or(Evaluation {
                ss_margin: f64::NAN,
                ss_margin_x: f64::NAN,
                ss_margin_y: f64::NAN,
                ds_margin: f64::NAN,
                failure: None,
            }),
            evaluations: self.evaluations,
        }
    }

    /// Scores one design.
    pub fn evaluate(
        &mut self,
        model: &RobotModel,
        kin: &mut Kinematics,
        design: &StepDesign,
    ) -> Evaluation {
        let mut p = self.begin(*design, Purpose::Init);
        let mut used = 0;
        self.advance(model, kin, &mut p, usize::MAX, &mut used);
        p.e
    }

    /// Begins an evaluation: plans the candidate's step (one unit of work).
    fn begin(&mut self, design: StepDesign, purpose: Purpose) -> Pending {
        self.evaluations += 1;
        let (ds, ss) = plan_step(&self.gait, &self.start, self.cmd, self.separation, &design);
        Pending {
            design,
            purpose,
            ds,
            ss,
            next: 0,
            e: Evaluation {
                ss_margin: f64::INFINITY,
                ss_margin_x: f64::INFINITY,
                ss_margin_y: f64::INFINITY,
                ds_margin: f64::INFINITY,
                failure: None,
            },
        }
    }

    /// Takes at most `budget` more samples of an evaluation (one unit each, added to `used`);
    /// true when it is complete.
    fn advance(
        &self,
        model: &RobotModel,
        kin: &mut Kinematics,
        p: &mut Pending,
        budget: usize,
        used: &mut usize,
    ) -> bool {
        // The search samples a step sparsely; between samples a joint can come a little closer
        // to a limit. Searching with a little more headroom than the dense check of
        // `check_params` (and the planning limits) keeps its choices inside them.
        let mut knee = self.gait.planning_limits();
        knee.knee_bend_min += SEARCH_EXTRA_KNEE_BEND;
        knee.joint_margin += SEARCH_EXTRA_JOINT_MARGIN;
        let mut taken = 0;
        while p.next <= DS_SAMPLES + 1 + SS_SAMPLES {
            if taken == budget {
                *used += taken;
                return false;
            }
            taken += 1;
            let i = p.next;
            p.next += 1;
            let (phase, n, k) = if i <= DS_SAMPLES {
                (&p.ds, DS_SAMPLES, i)
            } else {
                (&p.ss, SS_SAMPLES, i - DS_SAMPLES - 1)
            };
            let t = phase.duration * k as f64 / n as f64;
            match sample_margins(model, kin, phase, t, &knee) {
                Ok(m) if i <= DS_SAMPLES => p.e.ds_margin = p.e.ds_margin.min(m.signed),
                Ok(m) => {
                    p.e.ss_margin = p.e.ss_margin.min(m.signed);
                    p.e.ss_margin_x = p.e.ss_margin_x.min(m.x);
                    p.e.ss_margin_y = p.e.ss_margin_y.min(m.y);
                }
                Err(f) => {
                    p.e.failure = Some(f);
                    break;
                }
            }
        }
        *used += taken;
        true
    }
}

/// Runs a whole search at once.
pub fn optimise(
    model: &RobotModel,
    gait: &GaitParams,
    start: StepStart,
    cmd: StepCommand,
    separation: f64,
    kin: &mut Kinematics,
) -> StepReport {
    let mut s = DesignSearch::new(model, gait, start, cmd, separation);
    s.run(model, kin, usize::MAX);
    s.report()
}

/// The model-ZMP margins of a planned phase at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    /// Signed distance to the support polygon's edge.
    pub signed: f64,
    /// In single support, the margins along x and y of the sole rectangle; in double support
    /// both equal `signed`.
    pub x: f64,
    pub y: f64,
}

/// Puts a planned phase at `t` through the planning IK and the model ZMP.
pub fn sample_margins(
    model: &RobotModel,
    kin: &mut Kinematics,
    phase: &Phase,
    t: f64,
    limits: &crate::robot::PlanningLimits,
) -> Result<Margins, BodyError> {
    let c = phase.eval(t);
    let hip = c.hip;
    let feet = c.feet;
    let j = model.solve_legs_for_planning(&hip, &feet, limits)?;
    kin.update(model, &hip, &j.q, &j.qd, &j.qdd);
    let (ground, poly) = support_of(model, phase.support, &feet);
    let Some(z) = model_zmp(model, &kin.frames, ground) else {
        return Ok(Margins {
            signed: f64::NEG_INFINITY,
            x: f64::NEG_INFINITY,
            y: f64::NEG_INFINITY,
        });
    };
    let signed = poly.signed_distance(z);
    let (x, y) = match phase.support {
        Support::Single(s) => {
            let rect = &model.leg(s).sole;
            let (cx, cy) = rect.centre();
            let f = &feet[s.index()].p;
            (
                rect.half_length() - (z.x() - f.x() - cx).abs(),
                rect.half_width() - (z.y() - f.y() - cy).abs(),
            )
        }
        Support::Both => (signed, signed),
    };
    Ok(Margins { signed, x, y })
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Axis2 {
    X,
    Y,
}

impl Axis2 {
    fn score(self, e: &Evaluation) -> f64 {
        match self {
            Axis2::X => e.score_x(),
            Axis2::Y => e.score_y(),
        }
    }
    fn ranges(self, b: &DesignBounds) -> [(f64, f64); 2] {
        match self {
            Axis2::X => [b.hip_offset_x, b.x_h1_ratio],
            Axis2::Y => [b.lateral_shift, b.lateral_sway],
        }
    }
    fn get(self, d: &StepDesign, k: usize) -> f64 {
        match (self, k) {
            (Axis2::X, 0) => d.hip_offset_x,
            (Axis2::X, _) => d.x_h1_ratio,
            (Axis2::Y, 0) => d.lateral_shift,
            (Axis2::Y, _) => d.lateral_sway,
        }
    }
    fn set(self, d: &mut StepDesign, k: usize, v: f64) {
        match (self, k) {
            (Axis2::X, 0) => d.hip_offset_x = v,
            (Axis2::X, _) => d.x_h1_ratio = v,
            (Axis2::Y, 0) => d.lateral_shift = v,
            (Axis2::Y, _) => d.lateral_sway = v,
        }
    }
}

/// The ground height and support polygon for a support state with the feet at `feet`.
pub fn support_of(model: &RobotModel, support: Support, feet: &[Motion; 2]) -> (f64, Polygon) {
    let sole = |i: usize| Polygon::sole(&model.legs[i].sole, feet[i].p.xy());
    match support {
        Support::Single(s) => (feet[s.index()].p.z(), sole(s.index())),
        Support::Both => (
            0.5 * (feet[0].p.z() + feet[1].p.z()),
            Polygon::hull_of(&sole(0), &sole(1)),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::{Point3, Side, Vector};
    use crate::gait::trajectory::{PhaseKind, Traj3};

    /// A search's result does not depend on how its work is split: in budgets of one unit
    /// (every sample apart), of a few units (evaluations split anywhere inside), of whole
    /// evaluations, or all at once; with the kinematics buffer used for something else
    /// between the pieces, as the walker's ticks do.
    #[test]
    fn the_result_is_the_same_however_the_work_is_split() {
        let p = crate::testing::bundled_params().expect("params");
        let model = crate::testing::bundled_model(&p).expect("model");
        let start = StepStart {
            hip: Motion {
                p: Point3::new(0.0, -0.075, p.gait.hip_height),
                v: Vector::new(0.015, 0.0, 0.0),
                a: Default::default(),
            },
            feet: [
                Traj3::hold(Point3::new(0.1, 0.056, 0.0)),
                Traj3::hold(Point3::new(0.0, -0.056, 0.0)),
            ],
            kind: PhaseKind::Double,
            stance: Side::Left,
            step: 2,
            landing_bias: 0.0,
        };
        let cmd = StepCommand {
            length: p.gait.step_length,
            lateral: 0.0,
        };
        let sep = model.foot_separation();
        let mut kin = Kinematics::for_dynamics(&model);
        let whole = optimise(&model, &p.gait, start, cmd, sep, &mut kin);
        assert!(whole.evaluations > 10, "{whole:?}");
        // something else computed with the buffer between the pieces
        let (ds, _) = plan_step(&p.gait, &start, cmd, sep, &whole.design);
        let other = ds.eval(0.3 * ds.duration);
        let j = model
            .solve_legs(&other.hip, &other.feet)
            .expect("reachable");
        for budget in [
            1,
            2,
            7,
            EVALUATION_UNITS - 1,
            EVALUATION_UNITS,
            3 * EVALUATION_UNITS + 5,
        ] {
            let mut s = DesignSearch::new(&model, &p.gait, start, cmd, sep);
            let mut pieces = 0;
            let mut left = s.units_left(usize::MAX);
            while !s.run(&model, &mut kin, budget) {
                kin.update(&model, &other.hip, &j.q, &j.qd, &j.qdd);
                pieces += 1;
                assert!(pieces < 100_000, "budget {budget}: no end");
                let now = s.units_left(usize::MAX);
                assert!(
                    now < left,
                    "budget {budget}: no progress ({now} of {left} left)"
                );
                left = now;
            }
            assert_eq!(s.report(), whole, "budget {budget}");
            assert_eq!(s.units_left(usize::MAX), 0);
            if budget < EVALUATION_UNITS {
                // split inside evaluations: more pieces than evaluations
                assert!(
                    pieces >= whole.evaluations,
                    "budget {budget}: {pieces} pieces"
                );
            }
        }
    }
}
