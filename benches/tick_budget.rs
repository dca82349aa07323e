//! Distribution of the whole `Walker::tick` (sensors, events, design search share, status,
//! setpoint window) over a minute of closed-loop walking, at 200 Hz and 1 kHz: median, p99,
//! max, and the worst tick against the control period; and, in the same run, the mean of the
//! per-tick core (`tick_core` of `benches/walking.rs`: PTA + IK of both legs + model ZMP +
//! CoP) and the tick's mean and p99 over it. Wall time on this machine; run it on a quiet
//! machine.
//!
//! `cargo bench --bench tick_budget`

mod common;

use pta_core::Kinematics;
use pta_core::Value;
use pta_core::Walker;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

/// Mean wall time of one per-tick core evaluation, over `n` of them along a steady step.
fn core_mean(n: usize) -> f64 {
    let (model, p) = common::setup();
    let (_ds, ss) = common::steady_step(&model, &p);
    let mut kin = Kinematics::for_dynamics(&model);
    let forces = [[6.0, 6.0, 8.0], [0.0, 0.0, 0.0]];
    let mut t = 0.0;
    let start = Instant::now();
    for _ in 0..n {
        t += 0.001;
        if t > ss.duration {
            t = 0.0;
        }
        black_box(common::tick_core(
            &model,
            &mut kin,
            &ss,
            black_box(t),
            &forces,
        ));
    }
    start.elapsed().as_secs_f64() / n as f64
}

/// Tick times over `seconds` of walking at `rate`, and the share of window points reused.
fn run(rate: f64, seconds: f64, feedback: bool) -> (Vec<f64>, f64) {
    let mut p = pta_walker::bridge::params::bundled().expect("params");
    p.set("control.rate_hz", &Value::Double(rate))
        .expect("rate");
    p.set("feedback.enabled", &Value::Bool(feedback))
        .expect("feedback");
    p.command.walk_on_start = true;
    let model = Arc::new(pta_walker::bridge::load_model(&p).expect("model"));
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let dt = 1.0 / rate;
    let n = (seconds * rate) as usize;
    let mut times = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * dt;
        let start = Instant::now();
        common::feed(&mut w, t);
        w.tick(t);
        times.push(start.elapsed().as_secs_f64());
    }
    assert!(w.counters().steps > 10, "the walk went on");
    assert_eq!(
        w.counters().synchronous_searches,
        0,
        "every design search spread over ticks"
    );
    // With a servo stiffness a tick also has the point past the window (for the servo-sag
    // rate) and its own servo-sag offset.
    let extra = if w.params().servo.stiffness > 0.0 {
        2.0
    } else {
        0.0
    };
    let points = (f64::from(w.params().control.window_points) + extra) * n as f64;
    let reused = w.reused_window_points() as f64 / points;
    (times, reused)
}

fn main() {
    let us = |x: f64| format!("{:.1} µs", x * 1e6);
    let mut rows = Vec::new();
    let mut cores = vec![core_mean(200_000)];
    for (rate, feedback) in [
        (200.0, true),
        (1000.0, true),
        (200.0, false),
        (1000.0, false),
    ] {
        let (mut t, reused) = run(rate, 60.0, feedback);
        cores.push(core_mean(200_000));
        let n = t.len();
        let mean = t.iter().sum::<f64>() / n as f64;
        t.sort_by(|a, b| a.total_cmp(b));
        rows.push((
            rate,
            feedback,
            reused,
            n,
            [mean, t[n / 2], t[(n * 99) / 100], t[n - 1]],
        ));
    }
    // The core measured before, between and after the walks: their mean is the reference.
    let core = cores.iter().sum::<f64>() / cores.len() as f64;
    let spread: Vec<String> = cores.iter().map(|&c| us(c)).collect();
    println!(
        "per-tick core (tick_core) mean {} (before / between / after the walks: {})",
        us(core),
        spread.join(" / ")
    );
    println!();
    println!(
        "| rate | ZMP feedback | ticks | mean | median | p99 | max | max / period | mean / core | p99 / core | window points reused |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (rate, feedback, reused, n, [mean, p50, p99, max]) in rows {
        let fb = if feedback { "on" } else { "off" };
        println!(
            "| {rate} Hz | {fb} | {n} | {} | {} | {} | {} | {:.1} % | {:.1} | {:.1} | {:.0} % |",
            us(mean),
            us(p50),
            us(p99),
            us(max),
            100.0 * max * rate,
            mean / core,
            p99 / core,
            100.0 * reused
        );
    }
}
