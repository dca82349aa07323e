//! Criterion benchmarks of the walking core (no DDS): one control tick, and one whole step.
//!
//! `cargo bench --bench walking`

mod common;

use common::{feed, setup, steady_step, tick_core};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use pta_core::Kinematics;
use pta_walker::Walker;
use std::hint::black_box;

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
        "walker_200_ticks: 1 s of steady walking at 200 Hz, sensors and a 20-point window per tick",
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

criterion_group! {
    name = walking;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(walking);
