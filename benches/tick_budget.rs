//! Distribution of the whole `Walker::tick` (sensors, events, design search share, status,
//! setpoint window) over a minute of closed-loop walking, at 200 Hz and 1 kHz: median, p99,
//! max, and the worst tick against the control period. Wall time on this machine; run it on
//! a quiet machine.
//!
//! `cargo bench --bench tick_budget`

mod common;

use pta_core::Value;
use pta_core::Walker;
use std::sync::Arc;
use std::time::Instant;

fn run(rate: f64, seconds: f64) -> Vec<f64> {
    let mut p = pta_walker::bridge::params::bundled().expect("params");
    p.set("control.rate_hz", &Value::Double(rate))
        .expect("rate");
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
    times
}

fn main() {
    println!("| rate | ticks | median | p99 | max | max / period | windows of |");
    println!("|---|---|---|---|---|---|---|");
    for rate in [200.0, 1000.0] {
        let mut t = run(rate, 60.0);
        let n = t.len();
        t.sort_by(|a, b| a.total_cmp(b));
        let us = |x: f64| format!("{:.1} µs", x * 1e6);
        println!(
            "| {rate} Hz | {n} | {} | {} | {} | {:.1} % | 20 points |",
            us(t[n / 2]),
            us(t[(n * 99) / 100]),
            us(t[n - 1]),
            100.0 * t[n - 1] * rate
        );
    }
}
