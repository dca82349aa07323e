//! Criterion benchmarks of the walking core (no DDS): one control tick, and one whole step.
//!
//! `cargo bench --bench walking`

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use pta_walker::gait::planner::{self, StepCommand, StepStart};
use pta_walker::gait::trajectory::{Motion, Phase, PhaseKind, Traj3};
use pta_walker::robot::{Kinematics, PointMotion, RobotModel};
use pta_walker::walker::optimize::{optimise, point_motion};
use pta_walker::zmp::{model_zmp, CopAccumulator};
use pta_walker::{Params, Side, Walker};
use std::hint::black_box;
use std::sync::Arc;

fn setup() -> (Arc<RobotModel>, Params) {
    let p = Params::bundled().expect("params");
    (Arc::new(RobotModel::from_params(&p).expect("model")), p)
}

/// A steady-state step (double support + single support) planned by the optimiser.
fn steady_step(model: &RobotModel, p: &Params) -> (Phase, Phase) {
    let cmd = StepCommand {
        length: p.gait.step_length,
        lateral: 0.0,
    };
    let feet = [
        pta_walker::frames::Point3::new(0.1, 0.056, 0.0),
        pta_walker::frames::Point3::new(0.0, -0.056, 0.0),
    ];
    let start = StepStart {
        hip: Motion {
            p: pta_walker::frames::Point3::new(0.0, -0.075, p.gait.hip_height),
            v: pta_walker::frames::Vector::new(0.015, 0.0, 0.0),
            a: Default::default(),
        },
        feet: [Traj3::hold(feet[0]), Traj3::hold(feet[1])],
        kind: PhaseKind::Double,
        stance: Side::Left,
        step: 2,
    };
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
fn tick_core(
    model: &RobotModel,
    kin: &mut Kinematics,
    ss: &Phase,
    t: f64,
    forces: &[[f64; 3]; 2],
) -> f64 {
    let c = ss.eval(t);
    let hip = point_motion(&c.hip);
    let feet: [PointMotion; 2] = [point_motion(&c.feet[0]), point_motion(&c.feet[1])];
    let j = model.solve_legs(&hip, &feet).expect("reachable");
    kin.update(model, &hip, &j.q, &j.qd, &j.qdd);
    let z = model_zmp(model, &kin.frames, feet[0].p.z).expect("supported");
    let mut cop = CopAccumulator::default();
    for (i, leg) in model.legs.iter().enumerate() {
        for (k, s) in leg.sensors.iter().enumerate() {
            cop.add(feet[i].p.x + s.x(), feet[i].p.y + s.y(), forces[i][k], 0.05);
        }
    }
    z[0] + cop.cop().map_or(0.0, |c| c.xy[0]) + j.q[2]
}

fn benches(c: &mut Criterion) {
    let (model, p) = setup();
    let (_ds, ss) = steady_step(&model, &p);
    let mut kin = Kinematics::for_dynamics(&model);
    let forces = [[6.0, 6.0, 8.0], [0.0, 0.0, 0.0]];

    let mut t = 0.0;
    c.bench_function("tick_core: PTA + IK both legs + model ZMP + CoP", |b| {
        b.iter(|| {
            t += 0.001;
            if t > ss.duration {
                t = 0.0;
            }
            black_box(tick_core(&model, &mut kin, &ss, black_box(t), &forces))
        })
    });

    c.bench_function(
        "step_1khz: one whole step (DS + SS) sampled at 1 kHz",
        |b| {
            let (ds, ss) = steady_step(&model, &p);
            b.iter(|| {
                let mut acc = 0.0;
                for phase in [&ds, &ss] {
                    let n = (phase.duration * 1000.0).round() as usize;
                    for i in 0..n {
                        acc += tick_core(&model, &mut kin, phase, i as f64 * 0.001, &forces);
                    }
                }
                black_box(acc)
            })
        },
    );

    c.bench_function(
        "optimise_step: ZMP-margin choice of one step's free parameters",
        |b| b.iter(|| black_box(steady_step(&model, &p))),
    );

    // The walker as the node runs it: a walking tick with sensors and a 20-point window.
    let mut pw = p.clone();
    pw.command.walk_on_start = true;
    c.bench_function(
        "walker_tick: full tick with sensors and a 20-point window (steady walking)",
        |b| {
            b.iter_batched_ref(
                || {
                    let mut w = Walker::new(model.clone(), pw.clone(), 0.0).expect("walker");
                    // Into steady walking, with one step planned ahead.
                    let mut t = 0.0;
                    while t < 8.2 {
                        feed(&mut w, t);
                        w.tick(t);
                        t += 0.005;
                    }
                    (w, t)
                },
                |(w, t)| {
                    for _ in 0..200 {
                        feed(w, *t);
                        black_box(w.tick(*t));
                        *t += 0.005;
                    }
                },
                BatchSize::LargeInput,
            )
        },
    );
}

fn feed(w: &mut Walker, t: f64) {
    let _ = w.accept_pressure(Side::Left, t, &[5.0, 5.0, 10.0]);
    let _ = w.accept_pressure(Side::Right, t, &[0.1, 0.1, 0.1]);
}

criterion_group! {
    name = walking;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(walking);
