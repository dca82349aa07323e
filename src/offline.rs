//! An open-loop walk planned and sampled tick by tick, as the node would run it without
//! sensors: the `plan` command. Pure: the caller writes the rows wherever it likes.

use pta_core::PhaseKind;
use pta_core::StepCommand;
use pta_core::Support;
use pta_core::Walker;
use pta_core::{ConfigError, Params, Value};
use pta_core::{RobotModel, DRIVEN_JOINTS};
use serde::Serialize;
use std::sync::Arc;

/// One control tick of the walk.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRow {
    pub t: f64,
    pub phase: PhaseKind,
    pub support: Support,
    /// base_link origin in odom.
    pub hip: [f64; 3],
    /// l_sole and r_sole origins in odom.
    pub feet: [[f64; 3]; 2],
    /// Model ZMP (NaN in free fall, which a planned walk never is).
    pub zmp: [f64; 2],
    pub margin: f64,
    /// Driven joints in the model's order.
    pub q: [f64; DRIVEN_JOINTS],
}

/// The free choices the optimiser made for one step, and their margins.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    pub step: u32,
    pub stance: &'static str,
    pub hip_offset_x_m: f64,
    pub x_h1_ratio: f64,
    pub lateral_shift_m: f64,
    pub lateral_sway_m: f64,
    pub single_support_margin_m: f64,
    pub double_support_margin_m: f64,
    pub evaluations: usize,
}

/// What the `plan` command prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanSummary {
    pub steps: u64,
    pub duration_s: f64,
    pub ticks: usize,
    pub rate_hz: f64,
    pub min_single_support_margin_m: f64,
    pub min_margin_m: f64,
    pub max_swing_speed_liftoff_mps: f64,
    pub max_swing_speed_touchdown_mps: f64,
    pub max_joint_speed_radps: f64,
    pub max_joint_speed_joint: String,
    pub clamped_setpoints: u64,
    pub unreachable_setpoints: u64,
    pub step_designs: Vec<StepSummary>,
}

/// Walks `steps` steps of the parameters' step length from a stand and back to a stand,
/// sampled at `rate_hz`.
pub fn plan_walk(
    model: Arc<RobotModel>,
    mut params: Params,
    steps: u32,
    rate_hz: f64,
) -> Result<(Vec<PlanRow>, PlanSummary), ConfigError> {
    params.set("control.rate_hz", &Value::Double(rate_hz))?;
    params.command.walk_on_start = false;
    let cmd = StepCommand {
        length: params.gait.step_length,
        lateral: params.gait.lateral_step,
    };
    let period = params.step_period();
    let mut walker = Walker::new(model.clone(), params, 0.0)?;
    walker.walk_steps(cmd, steps);
    let dt = 1.0 / rate_hz;
    let budget = ((f64::from(steps) + 3.0) * period * 2.0 + 10.0) * rate_hz;
    let mut rows = Vec::new();
    let mut summary = PlanSummary {
        steps: 0,
        duration_s: 0.0,
        ticks: 0,
        rate_hz,
        min_single_support_margin_m: f64::INFINITY,
        min_margin_m: f64::INFINITY,
        max_swing_speed_liftoff_mps: 0.0,
        max_swing_speed_touchdown_mps: 0.0,
        max_joint_speed_radps: 0.0,
        max_joint_speed_joint: String::new(),
        clamped_setpoints: 0,
        unreachable_setpoints: 0,
        step_designs: Vec::new(),
    };
    let mut seen_step = 0;
    let mut i: u64 = 0;
    loop {
        let t = i as f64 * dt;
        let s = walker.tick(t).clone();
        let hip = s.targets.hip.p;
        let f = s.targets.feet;
        rows.push(PlanRow {
            t,
            phase: s.phase,
            support: s.support,
            hip: [hip.x(), hip.y(), hip.z()],
            feet: [
                [f[0].p.x(), f[0].p.y(), f[0].p.z()],
                [f[1].p.x(), f[1].p.y(), f[1].p.z()],
            ],
            zmp: s.zmp_model.map_or([f64::NAN; 2], |z| z.xy()),
            margin: s.model_margin,
            q: s.joints.q,
        });
        summary.min_margin_m = summary.min_margin_m.min(s.model_margin);
        if s.phase == PhaseKind::Single {
            summary.min_single_support_margin_m =
                summary.min_single_support_margin_m.min(s.model_margin);
        }
        for (j, name) in model.joint_names().enumerate() {
            if s.joints.qd[j].abs() > summary.max_joint_speed_radps {
                summary.max_joint_speed_radps = s.joints.qd[j].abs();
                summary.max_joint_speed_joint = name.to_string();
            }
        }
        // Each single support once: the swing foot's speed at its exact boundaries, and the
        // optimiser's choices for it.
        let cur = walker.timeline().current();
        if let (PhaseKind::Single, Support::Single(stance)) = (cur.phase.kind, cur.phase.support) {
            if cur.phase.step != seen_step {
                seen_step = cur.phase.step;
                let swing = &cur.phase.feet[stance.other().index()];
                let lift = swing.eval(0.0).v.coords.norm();
                let land = swing.eval(cur.phase.duration).v.coords.norm();
                summary.max_swing_speed_liftoff_mps = summary.max_swing_speed_liftoff_mps.max(lift);
                summary.max_swing_speed_touchdown_mps =
                    summary.max_swing_speed_touchdown_mps.max(land);
            }
        }
        if let Some(r) = walker.last_step_report() {
            if summary.step_designs.last().is_none_or(|d| d.step != r.step) {
                summary.step_designs.push(step_summary(r));
            }
        }
        i += 1;
        if (!walker.is_walking() && i > 1) || i as f64 > budget {
            break;
        }
    }
    let c = walker.counters();
    summary.steps = c.steps;
    summary.ticks = rows.len();
    summary.duration_s = rows.last().map_or(0.0, |r| r.t);
    summary.clamped_setpoints = c.clamped_setpoints;
    summary.unreachable_setpoints = c.unreachable_setpoints;
    Ok((rows, summary))
}

fn step_summary(r: &pta_core::StepReport) -> StepSummary {
    StepSummary {
        step: r.step,
        stance: r.stance.name(),
        hip_offset_x_m: r.design.hip_offset_x,
        x_h1_ratio: r.design.x_h1_ratio,
        lateral_shift_m: r.design.lateral_shift,
        lateral_sway_m: r.design.lateral_sway,
        single_support_margin_m: r.evaluation.ss_margin,
        double_support_margin_m: r.evaluation.ds_margin,
        evaluations: r.evaluations,
    }
}

/// The CSV header: fixed columns, then one per joint.
pub fn csv_header(model: &RobotModel) -> String {
    let mut h = String::from(
        "t,phase,support,hip_x,hip_y,hip_z,lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z,zmp_x,zmp_y,margin",
    );
    for n in model.joint_names() {
        h.push(',');
        h.push_str(n);
    }
    h
}

/// One CSV line.
pub fn csv_line(r: &PlanRow) -> String {
    use std::fmt::Write;
    let mut s = String::with_capacity(256);
    let _ = write!(s, "{:.6},{},{}", r.t, r.phase.name(), r.support.name());
    for v in r
        .hip
        .iter()
        .chain(&r.feet[0])
        .chain(&r.feet[1])
        .chain(&r.zmp)
    {
        let _ = write!(s, ",{v:.9}");
    }
    let _ = write!(s, ",{:.9}", r.margin);
    for q in &r.q {
        let _ = write!(s, ",{q:.12}");
    }
    s
}
