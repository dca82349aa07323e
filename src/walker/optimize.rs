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

use crate::gait::planner::{plan_step, DesignBounds, StepCommand, StepDesign, StepStart};
use crate::gait::trajectory::Phase;
use crate::params::GaitParams;
use crate::robot::{BodyError, Kinematics, PointMotion, RobotModel};
use crate::zmp::{model_zmp, Polygon};
use crate::Support;

/// Samples of the single support per evaluation.
const SS_SAMPLES: usize = 24;
/// Samples of the double support per evaluation.
const DS_SAMPLES: usize = 8;
/// Most candidate evaluations per step.
const MAX_EVALUATIONS: usize = 240;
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

/// Evaluates candidates for one step.
pub struct StepOptimizer<'a> {
    pub model: &'a RobotModel,
    pub gait: &'a GaitParams,
    pub start: &'a StepStart,
    pub cmd: StepCommand,
    pub separation: f64,
    pub kin: &'a mut Kinematics,
    evaluations: usize,
}

impl<'a> StepOptimizer<'a> {
    pub fn new(
        model: &'a RobotModel,
        gait: &'a GaitParams,
        start: &'a StepStart,
        cmd: StepCommand,
        separation: f64,
        kin: &'a mut Kinematics,
    ) -> Self {
        StepOptimizer {
            model,
            gait,
            start,
            cmd,
            separation,
            kin,
            evaluations: 0,
        }
    }

    /// Scores one design.
    pub fn evaluate(&mut self, design: &StepDesign) -> Evaluation {
        self.evaluations += 1;
        let (ds, ss) = plan_step(self.gait, self.start, self.cmd, self.separation, design);
        let mut e = Evaluation {
            ss_margin: f64::INFINITY,
            ss_margin_x: f64::INFINITY,
            ss_margin_y: f64::INFINITY,
            ds_margin: f64::INFINITY,
            failure: None,
        };
        for i in 0..=DS_SAMPLES {
            let t = ds.duration * i as f64 / DS_SAMPLES as f64;
            match self.sample(&ds, t) {
                Ok(m) => e.ds_margin = e.ds_margin.min(m.signed),
                Err(f) => {
                    e.failure = Some(f);
                    return e;
                }
            }
        }
        for i in 0..=SS_SAMPLES {
            let t = ss.duration * i as f64 / SS_SAMPLES as f64;
            match self.sample(&ss, t) {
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

    fn sample(&mut self, phase: &Phase, t: f64) -> Result<Margins, BodyError> {
        sample_margins(self.model, self.kin, phase, t, self.gait.knee_bend_min)
    }

    /// The design with the largest smallest margin, found by alternating compass searches.
    pub fn optimise(mut self, step: u32) -> StepReport {
        let bounds = DesignBounds::new(
            self.gait,
            self.model.leg(self.start.stance).sole.half_length(),
        );
        let mut design = bounds.initial(self.gait);
        let mut best = self.evaluate(&design);
        for _round in 0..2 {
            let (d, e) = self.compass(design, best.clone(), &bounds, Axis2::X);
            design = d;
            best = e;
            let (d, e) = self.compass(design, best.clone(), &bounds, Axis2::Y);
            design = d;
            best = e;
        }
        StepReport {
            step,
            stance: self.start.stance,
            design,
            evaluation: best,
            evaluations: self.evaluations,
        }
    }

    fn compass(
        &mut self,
        mut design: StepDesign,
        mut best: Evaluation,
        bounds: &DesignBounds,
        axis: Axis2,
    ) -> (StepDesign, Evaluation) {
        let ranges = axis.ranges(bounds);
        let mut steps = [
            0.25 * (ranges[0].1 - ranges[0].0),
            0.25 * (ranges[1].1 - ranges[1].0),
        ];
        let min_steps = [steps[0] / 32.0, steps[1] / 32.0];
        let score = |e: &Evaluation| match axis {
            Axis2::X => e.score_x(),
            Axis2::Y => e.score_y(),
        };
        let mut best_score = score(&best);
        while (steps[0] > min_steps[0] || steps[1] > min_steps[1])
            && self.evaluations + 4 <= MAX_EVALUATIONS
        {
            let mut improved = false;
            for k in 0..2 {
                if steps[k] <= min_steps[k] {
                    continue;
                }
                for dir in [1.0, -1.0] {
                    let mut cand = design;
                    let v = axis.get(&cand, k);
                    let nv = (v + dir * steps[k]).clamp(ranges[k].0, ranges[k].1);
                    if nv == v {
                        continue;
                    }
                    axis.set(&mut cand, k, nv);
                    let e = self.evaluate(&cand);
                    let s = score(&e);
                    if s > best_score + 1e-9 {
                        design = cand;
                        best = e;
                        best_score = s;
                        improved = true;
                        break;
                    }
                }
            }
            if !improved {
                steps = [steps[0] * 0.5, steps[1] * 0.5];
            }
        }
        (design, best)
    }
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
    knee_bend_min: f64,
) -> Result<Margins, BodyError> {
    let c = phase.eval(t);
    let hip = point_motion(&c.hip);
    let feet = [point_motion(&c.feet[0]), point_motion(&c.feet[1])];
    let j = model.solve_legs_for_planning(&hip, &feet, knee_bend_min)?;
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
                rect.half_length() - (z[0] - f.x - cx).abs(),
                rect.half_width() - (z[1] - f.y - cy).abs(),
            )
        }
        Support::Both => (signed, signed),
    };
    Ok(Margins { signed, x, y })
}

#[derive(Clone, Copy)]
enum Axis2 {
    X,
    Y,
}

impl Axis2 {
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

/// The raw odom motion of a typed one.
pub fn point_motion(m: &crate::gait::trajectory::Motion) -> PointMotion {
    PointMotion {
        p: m.p.coords,
        v: m.v.coords,
        a: m.a.coords,
    }
}

/// The ground height and support polygon for a support state with the feet at `feet`.
pub fn support_of(model: &RobotModel, support: Support, feet: &[PointMotion; 2]) -> (f64, Polygon) {
    let sole = |i: usize| Polygon::sole(&model.legs[i].sole, feet[i].p.x, feet[i].p.y);
    match support {
        Support::Single(s) => (feet[s.index()].p.z, sole(s.index())),
        Support::Both => (
            0.5 * (feet[0].p.z + feet[1].p.z),
            Polygon::hull_of(&sole(0), &sole(1)),
        ),
    }
}
