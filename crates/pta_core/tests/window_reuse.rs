//! Incremental setpoint windows: a walker that reuses the window points it computed from an
//! unchanged plan publishes exactly what a walker that computes every window anew publishes,
//! bit for bit (windows, status, counters, last fault), over walks with touchdowns early and
//! late, sensor noise and flicker, sensors lost, clock jumps, command and parameter changes.

#[path = "../src/testing.rs"]
mod testing;

mod common;
use common::Lcg;

use pta_core::{Params, PhaseKind, Side, StepCommand, Support, Value, Walker};
use std::sync::Arc;

/// What the soles report.
#[derive(Clone, Copy, Debug)]
enum Stream {
    /// No sensor data: open loop.
    None,
    /// Flat ground: loaded where the sole's target is on it.
    Plan,
    /// The swing sole touches this high, in the second half of its swing (higher ground).
    Early(f64),
    /// The swing sole touches this low (lower ground).
    Late(f64),
    /// The swing sole toggles every `n` ticks.
    Flicker(u64),
    /// Random loads, a different draw each tick.
    Noise,
}

fn forces(s: &pta_core::Status, stream: Stream, side: Side, tick: u64, rng: &mut Lcg) -> [f64; 3] {
    let weight = |on: bool, k: f64| {
        if on {
            [6.0 * k, 6.0 * k, 8.0 * k]
        } else {
            [0.0; 3]
        }
    };
    let z = s.targets.feet[side.index()].p.z();
    let swing =
        matches!(s.support, Support::Single(st) if st != side && s.phase == PhaseKind::Single);
    let late_half = s.time_in_phase > 0.5 * s.phase_duration;
    // On flat ground: loaded where the target is on it.
    let flat = z <= 2e-4;
    match stream {
        Stream::None => [0.0; 3],
        Stream::Plan => weight(flat, 1.0),
        Stream::Early(h) => weight(flat || (swing && late_half && z <= h), 1.0),
        Stream::Late(d) => weight(if swing { z <= -d } else { flat }, 1.0),
        Stream::Flicker(n) => weight(flat || (swing && (tick / n) % 2 == 0), 1.0),
        Stream::Noise => {
            let k = 0.5 + rng.unit();
            weight(flat || (swing && rng.unit() < 0.05), k)
        }
    }
}

/// A change during the walk, at a tick.
#[derive(Clone, Debug)]
enum Change {
    Command(f64, f64),
    Param(&'static str, Value),
    /// The clock skips ahead by this much once.
    Jump(f64),
}

struct Case {
    stream: Stream,
    seconds: f64,
    rate: f64,
    stiffness: f64,
    changes: Vec<(u64, Change)>,
    seed: u64,
}

fn params(case: &Case) -> Params {
    let mut p = testing::bundled_params().expect("params");
    p.set("control.rate_hz", &Value::Double(case.rate))
        .expect("rate");
    p.set("servo.stiffness", &Value::Double(case.stiffness))
        .expect("stiffness");
    p.command.walk_on_start = false;
    p
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Runs both walkers through `case`; returns how many points the reusing one reused.
fn compare(case: &Case) -> u64 {
    let p = params(case);
    let model = Arc::new(testing::bundled_model(&p).expect("model"));
    let mut reusing = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
    let mut fresh = Walker::new(model, p.clone(), 0.0).expect("walker");
    fresh.set_window_reuse(false);
    let cmd = StepCommand {
        length: p.gait.step_length,
        lateral: 0.0,
    };
    for w in [&mut reusing, &mut fresh] {
        w.walk_steps(cmd, 100);
    }
    let mut rng_a = Lcg(case.seed);
    let mut rng_b = Lcg(case.seed);
    let mut t = 0.0;
    let mut tick = 0u64;
    let mut dt = 1.0 / case.rate;
    while t < case.seconds {
        for (at, change) in &case.changes {
            if *at != tick {
                continue;
            }
            match change {
                Change::Command(v, l) => {
                    reusing.set_command(*v, *l);
                    fresh.set_command(*v, *l);
                }
                Change::Param(key, value) => {
                    let mut np = reusing.requested_params().clone();
                    np.set(key, value).expect("param");
                    reusing.set_params(np.clone()).expect("accepted");
                    fresh.set_params(np).expect("accepted");
                    dt = reusing.params().control_period();
                }
                Change::Jump(s) => t += s,
            }
        }
        for (w, rng) in [(&mut reusing, &mut rng_a), (&mut fresh, &mut rng_b)] {
            if !matches!(case.stream, Stream::None) {
                let s = w.status().clone();
                for side in Side::BOTH {
                    let f = forces(&s, case.stream, side, tick, rng);
                    w.accept_pressure(side, t, &f).expect("finite forces");
                }
            }
            w.tick(t);
        }
        let (a, b) = (reusing.window(), fresh.window());
        assert_eq!(
            a.len(),
            b.len(),
            "{:?} tick {tick}: window length",
            case.stream
        );
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            let same = x.time.to_bits() == y.time.to_bits()
                && bits(&x.joints.q) == bits(&y.joints.q)
                && bits(&x.joints.qd) == bits(&y.joints.qd)
                && bits(&x.joints.qdd) == bits(&y.joints.qdd);
            assert!(
                same,
                "{:?} tick {tick} t {t}: point {k} differs:\n{x:?}\n{y:?}",
                case.stream
            );
        }
        assert_eq!(
            reusing.status(),
            fresh.status(),
            "{:?} tick {tick}",
            case.stream
        );
        assert_eq!(
            reusing.counters(),
            fresh.counters(),
            "{:?} tick {tick}",
            case.stream
        );
        assert_eq!(reusing.last_fault(), fresh.last_fault(), "tick {tick}");
        tick += 1;
        t += dt;
    }
    assert_eq!(fresh.reused_window_points(), 0);
    assert!(
        reusing.counters().steps >= 2,
        "{:?}: it walked: {:?}",
        case.stream,
        reusing.counters()
    );
    reusing.reused_window_points()
}

fn case(stream: Stream, rate: f64, stiffness: f64) -> Case {
    Case {
        stream,
        seconds: 9.0,
        rate,
        stiffness,
        changes: Vec::new(),
        seed: 7,
    }
}

#[test]
fn reused_windows_are_bit_identical_to_windows_computed_anew() {
    let stiffness = testing::bundled_params().expect("params").servo.stiffness;
    let mut reused = 0;
    for stream in [
        Stream::None,
        Stream::Plan,
        Stream::Early(0.008),
        Stream::Late(0.004),
        Stream::Flicker(3),
        Stream::Noise,
    ] {
        for (rate, k) in [(200.0, stiffness), (200.0, 0.0), (1000.0, 2.0)] {
            let n = compare(&case(stream, rate, k));
            reused += n;
        }
    }
    // The comparison is of something: most points were reused.
    assert!(reused > 10_000, "reused {reused}");
}

#[test]
fn reuse_survives_command_and_parameter_changes_and_clock_jumps() {
    let mut c = case(Stream::Noise, 200.0, 2.0);
    c.seconds = 12.0;
    c.changes = vec![
        (300, Change::Command(0.02, 0.0)),
        (500, Change::Param("servo.stiffness", Value::Double(4.0))),
        (700, Change::Jump(0.0371)),
        (
            800,
            Change::Param("control.window_points", Value::Integer(35)),
        ),
        (900, Change::Param("control.rate_hz", Value::Double(250.0))),
        (1100, Change::Jump(0.4)),
        (1300, Change::Command(0.0, 0.0)),
    ];
    let reused = compare(&c);
    assert!(reused > 1000, "reused {reused}");
    let mut c = case(Stream::Early(0.01), 1000.0, 0.0);
    c.changes = vec![(2000, Change::Param("servo.stiffness", Value::Double(3.0)))];
    assert!(compare(&c) > 1000);
}

/// The point the servos are sent to next is computed exactly with the feedback offset, not
/// through the Jacobian that carries it to the window's reused points: a window's first point
/// is, bit for bit, what the next tick's own setpoint is (the exact IK of the plan's hip plus
/// the offset, which is C1 across its re-plans: the same position). Without servo stiffness
/// (no sag), on noisy soles (the offset moving all the time), over ticks whose plan at that
/// instant did not change.
#[test]
fn the_first_window_point_is_the_exact_ik_of_the_offset_hip() {
    let c = case(Stream::Noise, 200.0, 0.0);
    let p = params(&c);
    let model = Arc::new(testing::bundled_model(&p).expect("model"));
    let mut w = Walker::new(model, p.clone(), 0.0).expect("walker");
    w.walk_steps(
        StepCommand {
            length: p.gait.step_length,
            lateral: 0.0,
        },
        100,
    );
    let dt = 1.0 / c.rate;
    let mut rng = Lcg(c.seed);
    let mut last: Option<(pta_core::Setpoint, u64)> = None;
    let (mut compared, mut largest_offset) = (0, 0.0f64);
    for tick in 0..(c.seconds * c.rate) as u64 {
        let t = tick as f64 * dt;
        let s = w.status().clone();
        for side in Side::BOTH {
            let f = forces(&s, c.stream, side, tick, &mut rng);
            w.accept_pressure(side, t, &f).expect("finite forces");
        }
        let s = w.tick(t).clone();
        let revision = w.timeline().at_revision(t).2;
        if let Some((first, rev)) = last.take() {
            if first.time.to_bits() == t.to_bits() && rev == revision {
                assert_eq!(bits(&first.joints.q), bits(&s.joints.q), "tick {tick}");
                assert_eq!(bits(&first.joints.qd), bits(&s.joints.qd), "tick {tick}");
                largest_offset = largest_offset.max(s.feedback_offset.coords.norm());
                compared += 1;
            }
        }
        let next = w.window()[0].clone();
        let next_rev = w.timeline().at_revision(next.time).2;
        last = Some((next, next_rev));
    }
    assert!(compared > 1000, "compared {compared}");
    // The offset moved the hip by several millimetres: there was something to carry.
    assert!(largest_offset > 0.005, "largest offset {largest_offset}");
}
