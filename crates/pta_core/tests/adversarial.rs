//! The published stream is safe whatever the sensors say: random and adversarial foot-pressure
//! streams (a swing sole that never touches, soles always loaded, flicker at any rate, ground
//! found late or never, one sole dead, forces at the float extremes) and irregular tick times,
//! over many walks. Every window, and the step from one window to the next, must respect the
//! URDF's position and velocity limits: each point inside the position limits with a finite
//! velocity inside the velocity limit, and the finite difference between consecutive points —
//! and between a window's first point and the previous window's first point — no faster than
//! the velocity limit; every written acceleration, and the change of that finite-difference
//! velocity from one point to the next, within `control.max_joint_acceleration`.

#[path = "../src/testing.rs"]
mod testing;

mod common;
use common::Lcg;

use proptest::prelude::*;
use pta_core::{PhaseKind, RobotModel, Side, StepCommand, Support, Walker};
use std::sync::Arc;

/// What the soles report.
#[derive(Clone, Copy, Debug)]
enum Stream {
    /// Loaded where the plan stands, unloaded where it swings (the nominal ground).
    Plan,
    /// The swing sole never touches anything.
    NeverTouch,
    /// Both soles always loaded.
    AlwaysLoaded,
    /// The swing sole toggles loaded / unloaded every `period` ticks.
    Flicker { period: u32 },
    /// The swing sole touches only `delay` seconds after the planned end of its swing.
    LateGround { delay: f64 },
    /// One sole stops reporting at `after` seconds.
    DeadSole { side: Side, after: f64 },
    /// Each sole's reading drawn at random every tick (loaded or not, any value class).
    Noise,
}

fn stream() -> impl Strategy<Value = Stream> {
    prop_oneof![
        Just(Stream::Plan),
        Just(Stream::NeverTouch),
        Just(Stream::AlwaysLoaded),
        (1u32..60).prop_map(|period| Stream::Flicker { period }),
        (0.0f64..3.0).prop_map(|delay| Stream::LateGround { delay }),
        (
            prop_oneof![Just(Side::Left), Just(Side::Right)],
            0.5f64..8.0
        )
            .prop_map(|(side, after)| Stream::DeadSole { side, after }),
        Just(Stream::Noise),
    ]
}

/// A load value of one of the classes a sensor might produce.
fn load_value(class: u8) -> f64 {
    match class % 8 {
        0 => 0.0,
        1 => 1e-300,
        2 => f64::MIN_POSITIVE / 2.0, // subnormal
        3 => 3.0,
        4 => 7.0,
        5 => 1e6,
        6 => 1e300,
        _ => f64::MAX,
    }
}

#[derive(Debug)]
struct Case {
    stream: Stream,
    magnitude: u8,
    seed: u64,
    /// Every `jump_every` ticks the clock skips `jump` seconds (0: regular ticks).
    jump_every: u32,
    jump: f64,
    seconds: f64,
    /// The opt-in touchdown aids on: the swing's slow approach (gait.approach_height), the
    /// learned landing bias (contact.landing_bias_gain) and the foothold check with its
    /// re-placements (contact.foothold_check).
    touchdown_aids: bool,
    /// The servo-sag compensation on (`servo.stiffness` as bundled); off, stiff actuators
    /// (stiffness 0: the window gets no servo sag, only the feedback offset on reused points).
    sag_compensation: bool,
    /// The IMU: 0 none, 1 upright, 2 tipping over from `fall_at` s on (the walk halts wherever
    /// it is), 3 noise (any orientation, some refused).
    imu: u8,
    fall_at: f64,
}

fn case() -> impl Strategy<Value = Case> {
    (
        stream(),
        0u8..8,
        any::<u64>(),
        prop_oneof![Just(0u32), 20u32..400],
        0.006f64..0.4,
        8.0f64..16.0,
        (any::<bool>(), any::<bool>()),
        (0u8..4, 0.5f64..12.0),
    )
        .prop_map(
            |(
                stream,
                magnitude,
                seed,
                jump_every,
                jump,
                seconds,
                (touchdown_aids, sag_compensation),
                (imu, fall_at),
            )| {
                Case {
                    stream,
                    magnitude,
                    seed,
                    jump_every,
                    jump,
                    seconds,
                    touchdown_aids,
                    sag_compensation,
                    imu,
                    fall_at,
                }
            },
        )
}

fn feed(w: &mut Walker, case: &Case, t: f64, tick: u64, rng: &mut Lcg) {
    let s = w.status().clone();
    let load = load_value(case.magnitude).max(3.0);
    let weight = |on: bool| if on { [load, load, load] } else { [0.0; 3] };
    let planned = |side: Side| match s.support {
        Support::Both => true,
        Support::Single(stance) => stance == side,
    };
    let swing = match s.support {
        Support::Single(stance) if s.phase == PhaseKind::Single => Some(stance.other()),
        _ => None,
    };
    for side in Side::BOTH {
        let forces = match case.stream {
            // the swing sole lands where planned: loaded from the planned end of its swing
            Stream::Plan => weight(
                planned(side) || (swing == Some(side) && s.time_in_phase >= s.phase_duration),
            ),
            Stream::NeverTouch => weight(planned(side) && swing != Some(side)),
            Stream::AlwaysLoaded => weight(true),
            Stream::Flicker { period } => {
                if swing == Some(side) {
                    weight((tick / u64::from(period)) % 2 == 0)
                } else {
                    weight(planned(side))
                }
            }
            Stream::LateGround { delay } => {
                if swing == Some(side) {
                    weight(s.time_in_phase >= s.phase_duration + delay)
                } else {
                    weight(planned(side))
                }
            }
            Stream::DeadSole { side: dead, after } => {
                if dead == side && t >= after {
                    continue;
                }
                weight(planned(side))
            }
            Stream::Noise => {
                let r = rng.next();
                let v = load_value((r & 7) as u8);
                [v, load_value(((r >> 3) & 7) as u8), v]
            }
        };
        // A refused reading (none here: the values are finite and >= 0) changes nothing.
        let _ = w.accept_pressure(side, t, &forces);
    }
    let pitch = |a: f64| [0.0, (0.5 * a).sin(), 0.0, (0.5 * a).cos()];
    match case.imu {
        1 => {
            let _ = w.accept_imu(t, pitch(0.0), [0.0; 3]);
        }
        2 => {
            let tilt = (2.0 * (t - case.fall_at)).clamp(0.0, 1.5);
            let _ = w.accept_imu(t, pitch(tilt), [0.0, 2.0, 0.0]);
        }
        3 => {
            let r = rng.next();
            let c = |k: u32| ((r >> k) & 0xff) as f64 / 128.0 - 1.0;
            let _ = w.accept_imu(t, [c(0), c(8), c(16), c(24)], [c(4), c(12), c(20)]);
        }
        _ => {}
    }
}

/// The stream's violations of the limits, described; empty when safe.
fn check_stream(model: &RobotModel, case: &Case) -> Vec<String> {
    let mut p = testing::bundled_params().expect("params");
    p.command.walk_on_start = false;
    if !case.sag_compensation {
        p.servo.stiffness = 0.0;
    }
    if case.touchdown_aids {
        p.gait.approach_height = 0.004;
        p.contact.landing_bias_gain = 0.5;
        p.contact.foothold_check = true;
    }
    let model_arc = Arc::new(model.clone());
    let mut w = Walker::new(model_arc, p.clone(), 0.0).expect("walker");
    w.walk_steps(
        StepCommand {
            length: p.gait.step_length,
            lateral: 0.0,
        },
        100,
    );
    let dt = p.control_period();
    let mut rng = Lcg(case.seed);
    let mut bad = Vec::new();
    let mut prev_first: Option<(f64, [f64; 10], [f64; 10])> = None;
    let tol = 1e-9;
    let amax = p.control.max_joint_acceleration;
    let mut t = 0.0;
    let mut tick: u64 = 0;
    while t < case.seconds && bad.len() < 5 {
        feed(&mut w, case, t, tick, &mut rng);
        w.tick(t);
        let win = w.window();
        let mut last = prev_first;
        let mut first = None;
        for (k, sp) in win.iter().enumerate() {
            let mut v = sp.joints.qd;
            for (i, j) in model.joints.iter().enumerate() {
                let (q, qd, qdd) = (sp.joints.q[i], sp.joints.qd[i], sp.joints.qdd[i]);
                if !(q.is_finite() && qd.is_finite() && qdd.is_finite()) {
                    bad.push(format!(
                        "t {t:.3} point {k} {}: q {q} qd {qd} qdd {qdd}",
                        j.name
                    ));
                } else if q < j.lower - tol || q > j.upper + tol {
                    bad.push(format!(
                        "t {t:.3} point {k} {}: q {q:.4} outside [{:.4}, {:.4}]",
                        j.name, j.lower, j.upper
                    ));
                } else if qd.abs() > j.velocity * (1.0 + tol) {
                    bad.push(format!(
                        "t {t:.3} point {k} {}: qd {qd:.3} beyond {:.3} rad/s",
                        j.name, j.velocity
                    ));
                } else if qdd.abs() > amax * (1.0 + tol) {
                    bad.push(format!(
                        "t {t:.3} point {k} {}: qdd {qdd:.1} beyond {amax:.1} rad/s^2",
                        j.name
                    ));
                }
                if let Some((t0, q0, v0)) = last {
                    let span = sp.time - t0;
                    if span > 0.0 {
                        v[i] = (q - q0[i]) / span;
                        let rate = v[i].abs();
                        if rate > j.velocity * (1.0 + 1e-6) + 1e-9 / span {
                            bad.push(format!(
                                "t {t:.3} point {k} {}: moves {:.4} rad in {:.4} s = {rate:.2} rad/s (limit {:.2})",
                                j.name,
                                q - q0[i],
                                span,
                                j.velocity
                            ));
                        }
                        let acc = (v[i] - v0[i]).abs() / span;
                        if acc > amax * (1.0 + 1e-6) + 1e-9 / (span * span) {
                            bad.push(format!(
                                "t {t:.3} point {k} {}: velocity {:.3} -> {:.3} rad/s in {span:.4} s = {acc:.1} rad/s^2 (bound {amax:.1})",
                                j.name, v0[i], v[i]
                            ));
                        }
                    }
                }
            }
            last = Some((sp.time, sp.joints.q, v));
            if first.is_none() {
                first = last;
            }
        }
        prev_first = first;
        tick += 1;
        t += if case.jump_every > 0 && tick % u64::from(case.jump_every) == 0 {
            case.jump
        } else {
            dt
        };
    }
    bad
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn no_sensor_stream_makes_the_output_unsafe(case in case()) {
        let p = testing::bundled_params().expect("params");
        let model = testing::bundled_model(&p).expect("model");
        let bad = check_stream(&model, &case);
        prop_assert!(bad.is_empty(), "{:?} jump {} every {}: {}", case.stream, case.jump, case.jump_every, bad.join("; "));
    }
}

/// The fixed cases the issue measured, each on its own, so that a failure names the stream.
#[test]
fn the_measured_streams_are_safe() {
    let p = testing::bundled_params().expect("params");
    let model = testing::bundled_model(&p).expect("model");
    for stream in [
        Stream::NeverTouch,
        Stream::AlwaysLoaded,
        Stream::LateGround { delay: 1.0 },
        Stream::Flicker { period: 1 },
        Stream::Flicker { period: 7 },
    ] {
        for (touchdown_aids, imu, sag_compensation) in [
            (false, 0, true),
            (true, 0, true),
            (false, 2, true),
            (true, 2, true),
            (false, 0, false),
            (true, 2, false),
        ] {
            // imu 2: a fall predicted 6.3 s in, mid-step, halts the walk.
            let case = Case {
                stream,
                magnitude: 4,
                seed: 1,
                jump_every: 0,
                jump: 0.0,
                seconds: 16.0,
                touchdown_aids,
                sag_compensation,
                imu,
                fall_at: 6.3,
            };
            let bad = check_stream(&model, &case);
            assert!(
                bad.is_empty(),
                "{stream:?} (touchdown aids {touchdown_aids}, imu {imu}, sag compensation {sag_compensation}): {}",
                bad.join("; ")
            );
        }
    }
}
