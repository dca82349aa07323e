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

    /// Spends at most `budget` evaluations; true when the search is complete.
    pub fn run(&mut self, model: &RobotModel, kin: &mut Kinematics, budget: usize) -> bool {
        let mut used = 0;
        while used < budget {
            match self.stage {
                Stage::Done => break,
                Stage::Init => {
                    let e = self.evaluate(model, kin, &self.design.clone());
                    used += 1;
                    self.best = Some(e);
                    if self.gait.generator == Generator::Pta {
                        self.enter(0, Axis2::X);
                    } else {
                        // The free choices are PTA's; the other generators' hip patterns do
                        // not depend on them, and one evaluation checks the step.
                        self.stage = Stage::Done;
                    }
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
                    let e = self.evaluate(model, kin, &cand);
                    used += 1;
                    let best = self
                        .best
                        .as_ref()
                        .map_or(f64::NEG_INFINITY, |b| axis.score(b));
                    if axis.score(&e) > best + 1e-9 {
                        self.design = cand;
                        self.best = Some(e);
                        self.improved = true;
                        // First improvement along this coordinate: on to the next one.
                        self.cursor = 2 * (k + 1);
                    }
                }
            }
        }
        self.is_done()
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
        self.evaluations += 1;
        let (ds, ss) = plan_step(&self.gait, &self.start, self.cmd, self.separation, design);
        // The search samples a step sparsely; between samples a joint can come a little closer
        // to a limit. Searching with a little more headroom than the dense check of
        // `check_params` (and the planning limits) keeps its choices inside them.
        let mut knee = self.gait.planning_limits();
        knee.knee_bend_min += SEARCH_EXTRA_KNEE_BEND;
        knee.joint_margin += SEARCH_EXTRA_JOINT_MARGIN;
        let mut e = Evaluation {
            ss_margin: f64::INFINITY,
            ss_margin_x: f64::INFINITY,
            ss_margin_y: f64::INFINITY,
            ds_margin: f64::INFINITY,
            failure: None,
        };
        for i in 0..=DS_SAMPLES {
            let t = ds.duration * i as f64 / DS_SAMPLES as f64;
            match sample_margins(model, kin, &ds, t, &knee) {
                Ok(m) => e.ds_margin = e.ds_margin.min(m.signed),
                Err(f) => {
                    e.failure = Some(f);
                    return e;
                }
            }
        }
        for i in 0..=SS_SAMPLES {
            let t = ss.duration * i as f64 / SS_SAMPLES as f64;
            match sample_margins(model, kin, &ss, t, &knee) {
                Ok(m) => {
                    e.ss_margin = e.ss_margin.min(m.signed);
                    e.ss_margin_x = e.ss_margin_x.min(m.x);
                    e.ss_margin_y = e.ss_margin_y.min(m.y);
                }
                Err(f) => {
                    e.failure = Some(f);
                    return e;
                }
            }
        }
        e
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
