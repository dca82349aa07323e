//! Set-up shared by the benchmarks (`benches/walking.rs`) and the allocation test
//! (`tests/no_alloc.rs`): the bundled robot, a steady step planned by the optimiser, and the
//! per-tick core that `tick_core` measures. Each target uses a part of it.
#![allow(dead_code)]

use pta_core::optimise;
use pta_core::{model_zmp, CopAccumulator};
use pta_core::{planner, StepCommand, StepStart};
use pta_core::{Kinematics, Motion, RobotModel};
use pta_core::{Params, Side, Walker};
use pta_core::{Phase, PhaseKind, Traj3};
use std::sync::Arc;

pub fn setup() -> (Arc<RobotModel>, Params) {
    let p = pta_walker::bridge::params::bundled().expect("params");
    (
        Arc::new(pta_walker::bridge::load_model(&p).expect("model")),
        p,
    )
}

/// A steady-state step's start (after a first step, left foot ahead).
pub fn steady_start(p: &Params) -> StepStart {
    StepStart {
        hip: Motion {
            p: pta_core::Point3::new(0.0, -0.075, p.gait.hip_height),
            v: pta_core::Vector::new(0.015, 0.0, 0.0),
            a: Default::default(),
        },
        feet: [
            Traj3::hold(pta_core::Point3::new(0.1, 0.056, 0.0)),
            Traj3::hold(pta_core::Point3::new(0.0, -0.056, 0.0)),
        ],
        kind: PhaseKind::Double,
        stance: Side::Left,
        step: 2,
        landing_bias: 0.0,
    }
}

/// A steady-state step (double support + single support) planned by the optimiser.
pub fn steady_step(model: &RobotModel, p: &Params) -> (Phase, Phase) {
    let cmd = StepCommand {
        length: p.gait.step_length,
        lateral: 0.0,
    };
    let start = steady_start(p);
    let mut kin = Kinematics::for_dynamics(model);
    let report = optimise(
        model,
        &p.gait,
        start,
        cmd,
        model.foot_separation(),
        &mut kin,
    );
    planner::plan_step(
        &p.gait,
        &start,
        cmd,
        model.foot_separation(),
        &report.design,
    )
}

/// The per-tick core: PTA evaluation, IK of both legs, model ZMP (FK with accelerations over
/// every link), CoP of six sensors.
pub fn tick_core(
    model: &RobotModel,
    kin: &mut Kinematics,
    ss: &Phase,
    t: f64,
    forces: &[[f64; 3]; 2],
) -> f64 {
    let c = ss.eval(t);
    let hip = c.hip;
    let feet: [Motion; 2] = c.feet;
    let j = model.solve_legs(&hip, &feet).expect("reachable");
    kin.update(model, &hip, &j.q, &j.qd, &j.qdd);
    let z = model_zmp(model, &kin.frames, feet[0].p.z()).expect("supported");
    let mut cop = CopAccumulator::default();
    for (i, leg) in model.legs.iter().enumerate() {
        for (k, s) in leg.sensors.iter().enumerate() {
            cop.add(
                pta_core::Point2::new(feet[i].p.x() + s.x(), feet[i].p.y() + s.y()),
                forces[i][k],
                0.05,
            );
        }
    }
    z.x() + cop.cop().map_or(0.0, |c| c.at.x()) + j.q[2]
}

/// Foot pressure on flat ground for the walker's own plan: a sole whose target is on the
/// ground carries the robot's weight (20 N over its three sensors), shared when both are.
pub fn feed(w: &mut Walker, t: f64) {
    let f = w.status().targets.feet;
    let on = [f[0].p.z() <= 2e-4, f[1].p.z() <= 2e-4];
    let share = if on[0] && on[1] { 0.5 } else { 1.0 };
    let load = |on: bool| {
        if on {
            [6.0 * share, 6.0 * share, 8.0 * share]
        } else {
            [0.0; 3]
        }
    };
    let _ = w.accept_pressure(Side::Left, t, &load(on[0]));
    let _ = w.accept_pressure(Side::Right, t, &load(on[1]));
}
