//! The compute table (the paper's Table 4, README "Comparison systems"): per hip pattern
//! generator (`gait.generator`), one criterion run over all five:
//!
//! * `plan_step/GEN`: planning one steady-state step (double + single support: footsteps, swing,
//!   hip height and the generator's hip pattern), what the node does once per step;
//! * `node_step/GEN`: the step as the node makes it, the design search (`optimise`: PTA's
//!   search over x_h1 and the lateral shift and sway, ~90 plans checked on the model ZMP; for
//!   the other generators one plan checked, as they have no free parameters) and the plan;
//! * `plan_and_sample/GEN`: that plan and the step's hip and feet sampled at 1 kHz, the whole
//!   step's trajectory as the paper's microcontroller computed it.
//!
//! Before the measurements it prints each generator's state: its working state while planning
//! (`pta_core::working_state_bytes`) and the hip pattern it stores for the step (Hermite pieces
//! of the hip's x and y over both phases, `size_of::<Cubic>()` each).
//!
//! `cargo bench --bench generators`

mod common;

use common::{setup, steady_start as start};
use criterion::{criterion_group, criterion_main, Criterion};
use pta_core::planner::StepDesign;
use pta_core::{planner, Cubic, Generator, StepCommand, StepStart};
use pta_core::{Params, Phase};
use std::hint::black_box;

fn hip_pieces(phases: &[&Phase]) -> usize {
    phases
        .iter()
        .map(|ph| ph.hip.axes[0].pieces().count() + ph.hip.axes[1].pieces().count())
        .sum()
}

fn benches(c: &mut Criterion) {
    let (model, base) = setup();
    // PTA's design: the optimiser's for the bundled gait (the others do not use it).
    let design = {
        let mut p = base.clone();
        p.gait.generator = Generator::Pta;
        pta_core::optimise(
            &model,
            &p.gait,
            start(&p),
            cmd(&p),
            model.foot_separation(),
            &mut pta_core::Kinematics::for_dynamics(&model),
        )
        .design
    };
    for g in Generator::ALL {
        let mut p = base.clone();
        p.gait.generator = g;
        let (ds, ss) = planner::plan_step(
            &p.gait,
            &start(&p),
            cmd(&p),
            model.foot_separation(),
            &design,
        );
        let n = hip_pieces(&[&ds, &ss]);
        println!(
            "state {}: working {} B, hip pattern {} pieces = {} B",
            g.name(),
            pta_core::working_state_bytes(g),
            n,
            n * std::mem::size_of::<Cubic>()
        );
    }
    let sep = model.foot_separation();
    let plan = |p: &Params, s: &StepStart, design: &StepDesign| {
        planner::plan_step(&p.gait, s, cmd(p), sep, design)
    };
    bench_each(c, "plan_step", &base, |p, s| {
        black_box(plan(p, black_box(s), &design))
    });
    let mut kin = pta_core::Kinematics::for_dynamics(&model);
    bench_each(c, "node_step", &base, |p, s| {
        let report = pta_core::optimise(&model, &p.gait, *black_box(s), cmd(p), sep, &mut kin);
        black_box(plan(p, s, &report.design))
    });
    bench_each(c, "plan_and_sample", &base, |p, s| {
        let (ds, ss) = plan(p, black_box(s), &design);
        let mut acc = 0.0;
        for phase in [&ds, &ss] {
            let n = (phase.duration * 1000.0).round() as usize;
            for i in 0..n {
                let m = phase.eval(i as f64 * 0.001);
                acc += m.hip.p.x() + m.feet[0].p.z() + m.feet[1].p.z();
            }
        }
        black_box(acc)
    });
}

/// Group `name`: `f` for each generator, with its parameters and the steady step's start.
fn bench_each<R>(
    c: &mut Criterion,
    name: &str,
    base: &Params,
    mut f: impl FnMut(&Params, &StepStart) -> R,
) {
    let mut group = c.benchmark_group(name);
    for g in Generator::ALL {
        let mut p = base.clone();
        p.gait.generator = g;
        let s = start(&p);
        group.bench_function(g.name(), |b| b.iter(|| f(&p, &s)));
    }
    group.finish();
}

fn cmd(p: &Params) -> StepCommand {
    StepCommand {
        length: p.gait.step_length,
        lateral: 0.0,
    }
}

criterion_group! {
    name = generators;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(generators);
