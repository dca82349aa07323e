//! The walker's behaviour, driven like the node drives it: ticks at the control rate, sole
//! forces from a simple ground model, commands and parameter changes.

use pta_core::PhaseKind;
use pta_core::Value;
use pta_core::{Event, PressureReject, Touchdown};
use pta_core::{Params, RobotModel, Side, Support, Walker};
use std::sync::Arc;

const DT: f64 = 0.005;
const WEIGHT: f64 = 2.063 * 9.80665;

fn setup() -> (Arc<RobotModel>, Params) {
    let p = pta_walker::bridge::params::bundled().expect("params");
    (
        Arc::new(pta_walker::bridge::load_model(&p).expect("model")),
        p,
    )
}

/// Ground height under a sole centre at (x, y).
type Ground = fn(f64, f64) -> f64;

fn flat(_: f64, _: f64) -> f64 {
    0.0
}

/// Feeds the walker sole forces computed from its own targets: a sole within 0.2 mm of the
/// ground (or below it) touches it; the weight is split between touching soles by the hip
/// position between them, and a sole commanded below the ground presses with 2000 N/m of
/// penetration (what a position servo pushing against the floor does); each sole's load is
/// spread over its sensors so that the CoP is `cop_dx` ahead of the sole centre (as far as the
/// sensor triangle allows).
/// `sag`: the loaded legs give this much more than the node compensates (servos softer than
/// `servo.stiffness`, heavier links), so in single support the robot stands `sag` lower than
/// planned over its stance foot and the swing sole is `sag` lower than commanded relative to
/// it: it meets ground level with the stance foot (flat ground only) when its command is `sag`
/// above the stance foot's.
struct Sim {
    ground: Ground,
    cop_dx: f64,
    sag: f64,
    /// Where each sole's CoP is instead of `cop_dx`, from its centre's x (a sole across an
    /// edge carries its load on the supported part).
    cop_at: Option<fn(f64) -> f64>,
}

/// A 1 cm block whose edge runs across the walking direction at x = `BLOCK_EDGE`, and how a
/// sole rests on it: a sole any part of which is over the block rests on the block's top; its
/// CoP is the middle of the part of it that the block supports (uniform pressure there).
const BLOCK_EDGE: f64 = 0.11;
const SOLE_HALF: f64 = 0.05;

fn block_top(x: f64, _: f64) -> f64 {
    if x + SOLE_HALF > BLOCK_EDGE {
        0.01
    } else {
        0.0
    }
}

/// The CoP ahead of the centre of a sole centred at `x` on `block_top`'s ground.
fn block_cop(x: f64) -> f64 {
    let back = (BLOCK_EDGE - x).clamp(-SOLE_HALF, SOLE_HALF);
    if x + SOLE_HALF > BLOCK_EDGE {
        0.5 * (back + SOLE_HALF)
    } else {
        0.0
    }
}

impl Sim {
    fn feed(&self, w: &mut Walker, t: f64) {
        let s = w.status().clone();
        let mut feet = s.targets.feet;
        if self.sag > 0.0 {
            if let Support::Single(stance) = s.support {
                // Relative to the stance foot, which stands on the ground whatever its command.
                let f = feet[stance.index()].p;
                let lift = f.z() - (self.ground)(f.x(), f.y());
                for f in &mut feet {
                    f.p.coords.z -= lift;
                }
                feet[stance.other().index()].p.coords.z -= self.sag;
            } else {
                for f in &mut feet {
                    f.p.coords.z = f.p.coords.z.min((self.ground)(f.p.x(), f.p.y()));
                }
            }
        }
        let on: [bool; 2] = std::array::from_fn(|i| {
            feet[i].p.z() <= (self.ground)(feet[i].p.x(), feet[i].p.y()) + 2e-4
        });
        let share = match on {
            [true, true] => {
                let (l, r) = (feet[0].p.coords, feet[1].p.coords);
                let h = s.targets.hip.p.coords;
                let d = (l - r).xy();
                let a = ((h - r).xy().dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                [a, 1.0 - a]
            }
            [true, false] => [1.0, 0.0],
            [false, true] => [0.0, 1.0],
            [false, false] => [0.0, 0.0],
        };
        let press: [f64; 2] = std::array::from_fn(|i| {
            if on[i] {
                share[i] * WEIGHT
                    + 2000.0
                        * ((self.ground)(feet[i].p.x(), feet[i].p.y()) - feet[i].p.z()).max(0.0)
            } else {
                0.0
            }
        });
        let total = press[0] + press[1];
        for side in Side::BOTH {
            let f = if total > 0.0 {
                WEIGHT * press[side.index()] / total
            } else {
                0.0
            };
            // Toe pair at +0.04, heel at -0.04: toe share a puts the CoP at 0.08 a - 0.04.
            let dx = self
                .cop_at
                .map_or(self.cop_dx, |c| c(feet[side.index()].p.x()));
            let a = ((dx + 0.04) / 0.08).clamp(0.0, 1.0);
            let forces = [0.5 * a * f, 0.5 * a * f, (1.0 - a) * f];
            w.accept_pressure(side, t, &forces).expect("valid forces");
        }
    }
}

fn walking(p: &mut Params, steps: u32) {
    p.command.walk_on_start = true;
    p.command.steps = steps;
}

/// Runs to `t_end`, with or without sensors; returns every event with its time.
fn run(w: &mut Walker, sim: Option<&Sim>, t0: f64, t_end: f64) -> Vec<(f64, Event)> {
    run_lowest(w, sim, t0, t_end).0
}

/// `run`, also returning the lowest foot target of the run.
fn run_lowest(w: &mut Walker, sim: Option<&Sim>, t0: f64, t_end: f64) -> (Vec<(f64, Event)>, f64) {
    let mut events = Vec::new();
    let mut lowest = f64::INFINITY;
    let mut t = t0;
    while t < t_end {
        if let Some(s) = sim {
            s.feed(w, t);
        }
        let feet = w.tick(t).targets.feet;
        lowest = lowest.min(feet[0].p.z()).min(feet[1].p.z());
        events.extend(w.events().iter().map(|e| (t, *e)));
        t += DT;
    }
    (events, lowest)
}

fn touchdowns(ev: &[(f64, Event)], kind: Touchdown) -> usize {
    ev.iter()
        .filter(|(_, e)| matches!(e, Event::Touchdown { kind: k, .. } if *k == kind))
        .count()
}

#[test]
fn standing_publishes_valid_windows() {
    let (model, p) = setup();
    let n = p.control.window_points as usize;
    let mut w = Walker::new(model.clone(), p, 10.0).expect("walker");
    for i in 0..50 {
        let t = 10.0 + i as f64 * DT;
        let s = w.tick(t).clone();
        assert_eq!(s.phase, PhaseKind::Stand);
        let win = w.window();
        assert_eq!(win.len(), n);
        for (k, sp) in win.iter().enumerate() {
            assert!((sp.time - (t + (k + 1) as f64 * DT)).abs() < 1e-9);
            for (j, info) in model.joints.iter().enumerate() {
                assert!(sp.joints.q[j] >= info.lower && sp.joints.q[j] <= info.upper);
                assert_eq!(sp.joints.qd[j], 0.0);
            }
        }
        assert!(win.windows(2).all(|a| a[1].time > a[0].time));
    }
    assert!(!w.status().sensors_live);
}

#[test]
fn command_starts_and_zero_command_stops_in_double_support() {
    let (model, p) = setup();
    let period = p.step_period();
    let mut w = Walker::new(model, p.clone(), 0.0).expect("walker");
    run(&mut w, None, 0.0, 1.0);
    assert_eq!(w.status().phase, PhaseKind::Stand);
    // 0.1 m per step.
    w.set_command(0.1 / period, 0.0);
    let ev = run(
        &mut w,
        None,
        1.0,
        1.0 + p.gait.start_duration + 0.5 * p.gait.single_support_duration,
    );
    assert_eq!(w.status().phase, PhaseKind::Single);
    assert!(ev.iter().any(|(_, e)| matches!(
        e,
        Event::PhaseStarted {
            kind: PhaseKind::Start,
            ..
        }
    )));
    let step = w.status().step;
    w.set_command(0.0, 0.0);
    let t = w.status().time + DT;
    let ev = run(&mut w, None, t, t + 3.0 * period);
    assert_eq!(w.status().phase, PhaseKind::Stand);
    let singles = ev
        .iter()
        .filter(|(_, e)| {
            matches!(
                e,
                Event::PhaseStarted {
                    kind: PhaseKind::Single,
                    ..
                }
            )
        })
        .count();
    assert_eq!(singles, 0, "no new step after the stop command");
    assert!(ev.iter().any(|(_, e)| matches!(
        e,
        Event::PhaseStarted {
            kind: PhaseKind::Stop,
            ..
        }
    )));
    assert_eq!(w.status().step, step);
    let f = w.status().targets.feet;
    assert!(
        (f[0].p.x() - f[1].p.x()).abs() > 0.09,
        "stopped with the feet a step apart"
    );
    assert!(f[0].v.coords.norm() == 0.0 && f[1].v.coords.norm() == 0.0);
    assert!(w.status().targets.hip.v.coords.norm() < 1e-12);
}

#[test]
fn cmd_vel_is_clamped_and_nonfinite_ignored() {
    let (model, p) = setup();
    let mut w = Walker::new(model, p.clone(), 0.0).expect("walker");
    w.set_command(10.0, -10.0);
    assert_eq!(w.command().length, p.command.max_step_length);
    assert_eq!(w.command().lateral, -p.command.max_lateral_step);
    w.set_command(f64::NAN, f64::INFINITY);
    assert!(w.command().is_zero());
}

#[test]
fn bad_pressure_messages_are_dropped_and_counted() {
    let (model, mut p) = setup();
    walking(&mut p, 0);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: flat,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    run(&mut w, Some(&sim), 0.0, 2.0);
    assert!(w.status().sensors_live);
    let before = w.counters().clone();
    let t = 2.0;
    let cases: [(&[f64], &str); 5] = [
        (&[1.0, 1.0], "wrong_length"),
        (&[1.0, 1.0, 1.0, 1.0], "wrong_length"),
        (&[1.0, f64::NAN, 1.0], "not_finite"),
        (&[f64::INFINITY, 1.0, 1.0], "not_finite"),
        (&[1.0, -0.5, 1.0], "negative_force"),
    ];
    for (forces, key) in cases {
        let e = w.accept_pressure(Side::Left, t, forces).unwrap_err();
        assert_eq!(e.key(), key, "{forces:?}");
    }
    assert!(matches!(
        w.accept_pressure(Side::Right, t, &[0.0; 2]),
        Err(PressureReject::WrongLength {
            expected: 3,
            got: 2,
            ..
        })
    ));
    let c = w.counters();
    assert_eq!(c.rejected_wrong_length - before.rejected_wrong_length, 3);
    assert_eq!(c.rejected_not_finite - before.rejected_not_finite, 2);
    assert_eq!(c.rejected_negative - before.rejected_negative, 1);
    assert_eq!(c.accepted_pressure, before.accepted_pressure);
    // The walk goes on, still closed loop.
    run(&mut w, Some(&sim), 2.0, 8.0);
    assert!(w.status().sensors_live);
    assert!(w.counters().steps >= 2);
}

#[test]
fn stale_sensors_turn_open_loop_and_back() {
    let (model, mut p) = setup();
    walking(&mut p, 0);
    let timeout = p.sensors.timeout;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: flat,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let ev = run(&mut w, Some(&sim), 0.0, 1.0);
    assert!(ev.iter().any(|(_, e)| *e == Event::SensorsLive(true)));
    let ev = run(&mut w, None, 1.0, 1.0 + timeout + 0.05);
    let off: Vec<f64> = ev
        .iter()
        .filter(|(_, e)| *e == Event::SensorsLive(false))
        .map(|(t, _)| *t)
        .collect();
    assert_eq!(off.len(), 1);
    assert!(
        off[0] > 1.0 + timeout - DT && off[0] <= 1.0 + timeout + 2.0 * DT,
        "open loop at {}",
        off[0]
    );
    assert!(!w.status().sensors_live && w.status().zmp_measured.is_none());
    let t = w.status().time + DT;
    let ev = run(&mut w, Some(&sim), t, t + 0.1);
    assert!(ev.iter().any(|(_, e)| *e == Event::SensorsLive(true)));
    assert!(w.status().sensors_live);
}

fn raised_under_second_step(x: f64, _: f64) -> f64 {
    if x > 0.05 {
        0.01
    } else {
        0.0
    }
}

fn lowered_under_second_step(x: f64, _: f64) -> f64 {
    if x > 0.05 {
        -0.01
    } else {
        0.0
    }
}

fn cliff(x: f64, _: f64) -> f64 {
    if x > 0.05 {
        -0.2
    } else {
        0.0
    }
}

/// Largest change of a target velocity between consecutive ticks, over what the target's
/// acceleration allows.
fn velocity_jumps(w: &mut Walker, sim: &Sim, t0: f64, t1: f64) -> f64 {
    let mut prev: Option<pta_core::CartesianTargets> = None;
    let mut worst: f64 = 0.0;
    let mut t = t0;
    while t < t1 {
        sim.feed(w, t);
        let s = w.tick(t).targets;
        if let Some(p) = prev {
            for (a, b) in [
                (p.hip, s.hip),
                (p.feet[0], s.feet[0]),
                (p.feet[1], s.feet[1]),
            ] {
                let dv = (b.v - a.v).coords.norm();
                let allowed = a.a.coords.norm().max(b.a.coords.norm()) * DT;
                worst = worst.max(dv - allowed);
            }
        }
        prev = Some(s);
        t += DT;
    }
    worst
}

#[test]
fn early_touchdown_ends_the_swing_on_higher_ground() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let hip_height = p.gait.hip_height;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: raised_under_second_step,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let events = run(&mut w, Some(&sim), 0.0, 20.0);
    assert!(touchdowns(&events, Touchdown::Early) >= 1, "{events:?}");
    // The foot stopped on the 1 cm rise: the walk ends standing on it.
    assert_eq!(w.status().phase, PhaseKind::Stand);
    let f = w.status().targets.feet;
    let raised = if f[0].p.x() > f[1].p.x() { f[0] } else { f[1] };
    // Stopped on it, pressing in by what the detection and the settling take (the test's
    // ground is soft: 2000 N/m), never lifted back above it.
    assert!(
        raised.p.z() <= 0.01 && raised.p.z() > 0.01 - 2.5e-3,
        "front foot at z = {}",
        raised.p.z()
    );
    // The hip keeps its height over the new stance.
    assert!(w.status().targets.hip.p.z() > hip_height + 0.004);
    // C1 through the early touchdown.
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let jump = velocity_jumps(&mut w, &sim, 0.0, 14.0);
    assert!(
        jump < 1e-3,
        "velocity jumps by {jump} m/s beyond its acceleration"
    );
}

#[test]
fn late_touchdown_keeps_descending_on_lower_ground() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let max = p.contact.late_descent_max;
    let hip_height = p.gait.hip_height;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: lowered_under_second_step,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let (events, lowest) = run_lowest(&mut w, Some(&sim), 0.0, 25.0);
    assert!(
        touchdowns(&events, Touchdown::LateSearch) >= 1,
        "{events:?}"
    );
    assert!(touchdowns(&events, Touchdown::Late) >= 1, "{events:?}");
    assert_eq!(touchdowns(&events, Touchdown::NoContact), 0);
    assert!(lowest < -0.0095 && lowest > -max, "lowest foot {lowest}");
    assert_eq!(w.status().phase, PhaseKind::Stand);
    assert_eq!(w.counters().unreachable_setpoints, 0);
    // Standing with the hip at the walking height above the lower foot.
    let s = w.status().targets;
    let low = s.feet[0].p.z().min(s.feet[1].p.z());
    assert!(
        (s.hip.p.z() - low - hip_height).abs() < 1e-6,
        "hip {} over the lower foot at {low}",
        s.hip.p.z()
    );
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let jump = velocity_jumps(&mut w, &sim, 0.0, 16.0);
    assert!(
        jump < 1e-3,
        "velocity jumps by {jump} m/s beyond its acceleration"
    );
}

#[test]
fn descent_into_nothing_is_bounded() {
    let (model, mut p) = setup();
    walking(&mut p, 2);
    let hip_height = p.gait.hip_height;
    let max = p.contact.late_descent_max;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: cliff,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let (events, lowest) = run_lowest(&mut w, Some(&sim), 0.0, 25.0);
    assert_eq!(touchdowns(&events, Touchdown::NoContact), 1, "{events:?}");
    assert!(
        (lowest + max).abs() < 1e-9,
        "the foot went to {lowest}, bound {max}"
    );
    assert_eq!(w.counters().landings_without_contact, 1);
    // The default depth is within the legs' reach: searched in full, no setpoint held.
    assert_eq!(w.counters().limited_descents, 0);
    assert_eq!(w.counters().unreachable_setpoints, 0);
    // It stopped rather than walk on into nothing.
    assert_eq!(w.status().phase, PhaseKind::Stand);
    assert!(!w.is_walking());
    assert_back_on_known_ground(&w, hip_height);
}

/// A search deeper than the legs reach (late_descent_max 0.15 m, the hip at about 0.2 m) ends
/// where they end, reported once; every setpoint of the walk has a solution inside the URDF
/// limits (none held and jumped), and the robot stops in double support.
#[test]
fn descent_ends_where_the_legs_end() {
    let (model, mut p) = setup();
    walking(&mut p, 2);
    p.contact.late_descent_max = 0.15;
    let hip_height = p.gait.hip_height;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: cliff,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let (events, lowest) = run_lowest(&mut w, Some(&sim), 0.0, 40.0);
    let limited: Vec<_> = events
        .iter()
        .filter_map(|(_, e)| match e {
            Event::DescentLimited { depth, asked, .. } => Some((*depth, *asked)),
            _ => None,
        })
        .collect();
    assert_eq!(limited.len(), 1, "{events:?}");
    let (depth, asked) = limited[0];
    assert_eq!(asked, 0.15);
    // The README's figure (where the legs end below a 0 cm landing at the defaults):
    // `cargo test --release --test walker descent_ends -- --nocapture`.
    eprintln!(
        "the search for lower ground ends {:.1} mm down",
        depth * 1e3
    );
    // Deeper than the default search (the hip goes down with the foot), short of the asked one.
    assert!(depth > 0.03 && depth < 0.15, "depth {depth}");
    assert!(
        lowest > -0.15 && (lowest + depth).abs() < 1e-5,
        "the foot went to {lowest}, limited depth {depth}"
    );
    assert_eq!(touchdowns(&events, Touchdown::NoContact), 1, "{events:?}");
    assert_eq!(w.counters().limited_descents, 1);
    assert_eq!(w.counters().unreachable_setpoints, 0);
    assert_eq!(w.counters().clamped_setpoints, 0);
    assert_eq!(w.status().phase, PhaseKind::Stand);
    assert!(!w.is_walking());
    assert_back_on_known_ground(&w, hip_height);
    // C1 through the descent and the way back.
    let (model, mut p) = setup();
    walking(&mut p, 2);
    p.contact.late_descent_max = 0.15;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let jump = velocity_jumps(&mut w, &sim, 0.0, 40.0);
    assert!(
        jump < 1e-3,
        "velocity jumps by {jump} m/s beyond its acceleration"
    );
}

/// After a search that found no ground: both soles on the flat ground they started on (the
/// swing foot went back to where it lifted off), the hip at the walking height above them.
fn assert_back_on_known_ground(w: &Walker, hip_height: f64) {
    let s = w.status().targets;
    for f in s.feet {
        assert!(f.p.z().abs() < 1e-9, "sole at {:?}", f.p);
        assert!(f.v.coords.norm() < 1e-12);
    }
    assert!(
        (s.feet[0].p.x() - s.feet[1].p.x()).abs() < 1e-9,
        "soles side by side: {:?}",
        s.feet
    );
    assert!((s.hip.p.z() - hip_height).abs() < 1e-9, "hip {:?}", s.hip.p);
}

#[test]
fn zmp_feedback_moves_the_hip_against_the_error_within_bounds() {
    let (model, mut p) = setup();
    walking(&mut p, 0);
    let bound = p.feedback.max_hip_shift;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    // All the load on the toes: the measured ZMP is ahead of the model ZMP.
    let sim = Sim {
        ground: flat,
        cop_dx: 0.04,
        sag: 0.0,
        cop_at: None,
    };
    let mut min_offset: f64 = 0.0;
    let mut t = 0.0;
    while t < 12.0 {
        sim.feed(&mut w, t);
        let s = w.tick(t);
        assert!(
            s.feedback_offset.x().abs() <= bound + 1e-12
                && s.feedback_offset.y().abs() <= bound + 1e-12
        );
        min_offset = min_offset.min(s.feedback_offset.x());
        t += DT;
    }
    assert!(
        min_offset < -0.5 * bound,
        "the hip moved back by {min_offset} only"
    );
    // Without sensors the offset returns to zero.
    let t1 = t + 2.0;
    while t < t1 {
        w.tick(t);
        t += DT;
    }
    assert!(
        w.status().feedback_offset.x().abs() < 1e-9,
        "offset {:?} live {}",
        w.status().feedback_offset,
        w.status().sensors_live
    );
}

#[test]
fn the_walker_is_deterministic() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let sim = Sim {
        ground: raised_under_second_step,
        cop_dx: 0.01,
        sag: 0.0,
        cop_at: None,
    };
    let mut a = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
    let mut b = Walker::new(model, p, 0.0).expect("walker");
    let mut t = 0.0;
    while t < 12.0 {
        sim.feed(&mut a, t);
        sim.feed(&mut b, t);
        a.tick(t);
        b.tick(t);
        assert_eq!(a.window(), b.window());
        assert_eq!(a.status(), b.status());
        t += DT;
    }
}

#[test]
fn consecutive_windows_agree_where_they_overlap() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let mut prev: Vec<pta_core::Setpoint> = Vec::new();
    let mut t = 0.0;
    let mut compared = 0;
    let mut started = 0;
    while t < 14.0 {
        w.tick(t);
        let cur = w.window().to_vec();
        // Leaving the stand is the one event of an open-loop walk: the window before it
        // rightly showed standing.
        if w.events().iter().any(|e| {
            matches!(
                e,
                Event::PhaseStarted {
                    kind: PhaseKind::Start,
                    ..
                }
            )
        }) {
            started += 1;
            prev = cur;
            t += DT;
            continue;
        }
        for old in prev.iter().skip(1) {
            let new = cur
                .iter()
                .find(|s| (s.time - old.time).abs() < 1e-9)
                .expect("overlap");
            for j in 0..10 {
                assert!(
                    (new.joints.q[j] - old.joints.q[j]).abs() < 1e-12,
                    "t={t} joint {j} at {}: {} vs {}",
                    new.time,
                    new.joints.q[j],
                    old.joints.q[j]
                );
                assert!(
                    (new.joints.qd[j] - old.joints.qd[j]).abs() < 1e-9,
                    "t={t} joint {j} at {}: velocity {} vs {}",
                    new.time,
                    new.joints.qd[j],
                    old.joints.qd[j]
                );
            }
            compared += 1;
        }
        prev = cur;
        t += DT;
    }
    assert_eq!(started, 1);
    assert!(compared > 40_000);
}

#[test]
fn gait_changes_wait_for_the_step_boundary_and_bad_ones_are_refused() {
    let (model, mut p) = setup();
    walking(&mut p, 0);
    let mut w = Walker::new(model, p.clone(), 0.0).expect("walker");
    // Into the first single support.
    run(&mut w, None, 0.0, p.gait.start_duration + 0.5);
    assert_eq!(w.status().phase, PhaseKind::Single);
    let landing_before = swing_landing(&w);
    let mut q = w.params().clone();
    q.set("gait.step_length", &Value::Double(0.05))
        .expect("in range");
    w.set_params(q).expect("accepted");
    let t = w.status().time + DT;
    run(&mut w, None, t, t + 0.5);
    assert_eq!(
        swing_landing(&w),
        landing_before,
        "the current step is unchanged"
    );
    assert_eq!(w.params().gait.step_length, 0.1, "not yet applied");
    // Next single support: 5 cm steps.
    let t = w.status().time + DT;
    let ev = run(&mut w, None, t, t + p.step_period());
    assert!(ev.iter().any(|(_, e)| *e == Event::ParamsApplied));
    assert_eq!(w.requested_params().gait.step_length, 0.05);
    // Refused: the old value is kept, with the reason.
    let mut bad = w.params().clone();
    bad.set("gait.hip_height", &Value::Double(0.3))
        .expect("in range");
    let e = w.set_params(bad).unwrap_err();
    assert!(e.reason.contains("stand pose"), "{e}");
    assert_eq!(w.params().gait.hip_height, p.gait.hip_height);
    let mut ro = w.params().clone();
    ro.robot.base_link = "pelvis".into();
    assert!(w.set_params(ro).unwrap_err().reason.contains("read-only"));
}

fn swing_landing(w: &Walker) -> [f64; 3] {
    let cur = w.timeline().current();
    let Support::Single(stance) = cur.phase.support else {
        panic!("not in single support")
    };
    let p = cur.phase.feet[stance.other().index()].end().p;
    [p.x(), p.y(), p.z()]
}

#[test]
fn joint_targets_are_clamped_into_the_limits() {
    let (model, _) = setup();
    let mut t = pta_core::JointTargets::default();
    t.q[2] = -0.3; // knee bent backwards
    t.q[0] = f64::NAN;
    t.qd[1] = 100.0;
    let changed = model.clamp_to_limits(&mut t);
    assert_eq!(changed, 3);
    assert_eq!(t.q[2], 0.0);
    assert_eq!((t.qd[2], t.qdd[2]), (0.0, 0.0));
    assert!(t.q[0].is_finite() && t.q[0] >= -0.6 && t.q[0] <= 0.6);
    assert_eq!(t.qd[1], 6.5);
    assert!(pta_core::check_limits(&model, &t.q, &t.qd).is_ok());
}

/// A foot that bounces (loses contact for a tick) right after an early touchdown: the
/// touchdown is decided once, no late search follows, every swing has exactly one touchdown.
#[test]
fn a_bounce_after_an_early_touchdown_is_not_a_second_touchdown() {
    let (model, mut p) = setup();
    walking(&mut p, 4);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: raised_under_second_step,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let mut events = Vec::new();
    let mut bounce_at: Option<f64> = None;
    let mut t = 0.0;
    while t < 25.0 {
        sim.feed(&mut w, t);
        if bounce_at.is_some_and(|b| t - b < 1.5 * DT) {
            // The landed foot's reading drops to nothing for a tick.
            for side in Side::BOTH {
                let f = w.status().targets.feet[side.index()].p;
                if f.x() > 0.05 {
                    w.accept_pressure(side, t, &[0.0, 0.0, 0.0]).expect("valid");
                }
            }
        }
        w.tick(t);
        for e in w.events() {
            if matches!(
                e,
                Event::Touchdown {
                    kind: Touchdown::Early,
                    ..
                }
            ) && bounce_at.is_none()
            {
                bounce_at = Some(t);
            }
            events.push((t, *e));
        }
        t += DT;
    }
    assert!(
        bounce_at.is_some(),
        "an early touchdown happened: {events:?}"
    );
    assert_eq!(touchdowns(&events, Touchdown::LateSearch), 0, "{events:?}");
    let singles = events
        .iter()
        .filter(|(_, e)| {
            matches!(
                e,
                Event::PhaseStarted {
                    kind: PhaseKind::Single,
                    ..
                }
            )
        })
        .count();
    let decided = events
        .iter()
        .filter(|(_, e)| {
            matches!(
                e,
                Event::Touchdown {
                    kind: Touchdown::Early
                        | Touchdown::OnTime
                        | Touchdown::Late
                        | Touchdown::NoContact,
                    ..
                }
            )
        })
        .count();
    assert_eq!(singles, 4, "{events:?}");
    assert_eq!(decided, singles, "one touchdown per swing: {events:?}");
}

/// Runs a walk of `steps` over flat ground with soles that run `sag` low; returns the swing
/// foot's commanded downward speed at each detected touchdown (early, late or on time).
fn touchdown_speeds(p: Params, model: Arc<RobotModel>, sag: f64, steps: u32) -> (Vec<f64>, Walker) {
    let mut p = p;
    walking(&mut p, steps);
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim {
        ground: flat,
        cop_dx: 0.0,
        sag,
        cop_at: None,
    };
    let mut speeds = Vec::new();
    let mut t = 0.0;
    let mut last_v = [0.0; 2];
    while t < 4.0 * f64::from(steps) + 4.0 {
        sim.feed(&mut w, t);
        let s = w.tick(t).clone();
        let v = [s.targets.feet[0].v.z(), s.targets.feet[1].v.z()];
        let events = w.events().to_vec();
        for e in &events {
            if let Event::Touchdown { side, kind, .. } = e {
                if matches!(kind, Touchdown::Early | Touchdown::Late | Touchdown::OnTime) {
                    // The command of the tick before the detection: what the sole did when
                    // it met the ground.
                    speeds.push(-last_v[side.index()]);
                }
            }
        }
        last_v = v;
        t += DT;
    }
    (speeds, w)
}

#[test]
fn the_approach_bounds_the_touchdown_speed_of_a_sole_that_runs_low() {
    // Soles 3 mm lower than commanded (inside gait.approach_height): with the approach every
    // touchdown meets the ground at most at gait.approach_speed; with the paper's swing alone
    // (approach_height 0) the descent is still fast there. Landing bias off, to see the
    // approach alone.
    let (model, mut p) = setup();
    p.contact.landing_bias_gain = 0.0;
    p.gait.approach_height = 0.004;
    p.gait.approach_speed = 0.01;
    let bound = p.gait.approach_speed;
    let (with, _) = touchdown_speeds(p.clone(), model.clone(), 0.003, 6);
    assert_eq!(with.len(), 6, "{with:?}");
    assert!(
        with.iter().all(|v| *v <= bound + 1e-9),
        "{with:?} > {bound}"
    );
    p.gait.approach_height = 0.0;
    let (without, _) = touchdown_speeds(p, model, 0.003, 6);
    assert_eq!(without.len(), 6, "{without:?}");
    assert!(
        without.iter().all(|v| *v > 1.5 * bound),
        "{without:?} without the approach"
    );
}

#[test]
fn the_landing_bias_learns_how_low_the_soles_run() {
    // 3 mm of sag, learned from the touchdowns: each foot's bias grows to a fixed point and
    // the landings slow down. The fixed point is below the sag by what the sole presses into
    // the ground before the touchdown is detected (contact.touchdown_force against this
    // simulation's 2000 N/m: about 1.1 mm, plus its 0.2 mm contact distance): the bias
    // learns the commanded height at detection, not at first contact.
    let (model, mut p) = setup();
    p.gait.approach_height = 0.004;
    p.contact.landing_bias_gain = 0.5;
    p.contact.landing_bias_max = 0.006;
    let (speeds, w) = touchdown_speeds(p.clone(), model.clone(), 0.003, 12);
    assert_eq!(speeds.len(), 12, "{speeds:?}");
    for side in Side::BOTH {
        let b = w.landing_bias().bias(side);
        assert!((0.0015..=0.003).contains(&b), "{side:?}: bias {b}");
    }
    assert!(
        speeds[10..].iter().all(|v| *v < 0.5 * speeds[0]),
        "{speeds:?}"
    );
    // An error beyond contact.landing_bias_max is terrain: nothing learned.
    let (_, w) = touchdown_speeds(p.clone(), model, p.contact.landing_bias_max + 0.002, 4);
    for side in Side::BOTH {
        assert_eq!(w.landing_bias().bias(side), 0.0);
    }
}

/// Steps of `w` as (time, event) for the foothold events.
fn footholds(ev: &[(f64, Event)]) -> Vec<(f64, Event)> {
    ev.iter()
        .filter(|(_, e)| matches!(e, Event::FootholdRejected { .. }))
        .copied()
        .collect()
}

#[test]
fn a_sole_landed_across_a_block_edge_is_lifted_and_re_placed_off_it() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    p.contact.foothold_check = true;
    let mut w = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
    let sim = Sim {
        ground: block_top,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: Some(block_cop),
    };
    let events = run(&mut w, Some(&sim), 0.0, 40.0);
    // The first step lands about 0.09 ahead with its front half on the block: rejected. Each
    // rejection moves the foot back by 2 (h - c) + margin (h: half the sole's length, c: the
    // CoP's distance ahead of its centre), which takes the sole just off the block.
    let f = footholds(&events);
    assert!(!f.is_empty(), "{events:?}");
    let Event::FootholdRejected { side, .. } = f[0].1 else {
        unreachable!()
    };
    assert_eq!(side, Side::Right);
    for (t, e) in &f {
        let Event::FootholdRejected { cop, shift, .. } = *e else {
            unreachable!()
        };
        assert!(cop.x() > p.contact.foothold_cop_x, "{t}: CoP {cop:?}");
        let shift = shift.expect("re-placed");
        let expected = 2.0 * (SOLE_HALF - cop.x()) + p.contact.foothold_margin;
        assert!(
            (shift.x() + expected).abs() < 1e-6 && shift.y().abs() < 1e-9,
            "{t}: {shift:?}, expected {expected}"
        );
    }
    assert_eq!(w.counters().foot_replacements as usize, f.len());
    // The walk goes on: its three commanded steps, plus the re-placements, end in a stand on
    // footholds the check accepts (off the block, or with most of the sole on it).
    assert_eq!(w.status().phase, PhaseKind::Stand);
    assert_eq!(w.counters().steps, 3 + f.len() as u64);
    for foot in w.status().targets.feet {
        assert!(
            block_cop(foot.p.x()) <= p.contact.foothold_cop_x + 1e-9,
            "{foot:?}"
        );
    }
    assert!(w.last_fault().is_none(), "{:?}", w.last_fault());
    // C1 through the rejection and the re-placement.
    let mut w = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
    let jump = velocity_jumps(&mut w, &sim, 0.0, 40.0);
    assert!(
        jump < 1e-3,
        "velocity jumps by {jump} m/s beyond its acceleration"
    );
    // Off (the default), the same landing is kept.
    p.contact.foothold_check = false;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let events = run(&mut w, Some(&sim), 0.0, 40.0);
    assert!(footholds(&events).is_empty());
    assert_eq!(w.counters().steps, 3);
}

#[test]
fn a_sole_fully_on_raised_ground_is_kept_and_re_placements_are_bounded() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    p.contact.foothold_check = true;
    // Fully supported on the 1 cm rise (CoP at the centre): judged, and accepted.
    let sim = Sim {
        ground: raised_under_second_step,
        cop_dx: 0.0,
        sag: 0.0,
        cop_at: None,
    };
    let mut w = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
    let events = run(&mut w, Some(&sim), 0.0, 20.0);
    assert!(touchdowns(&events, Touchdown::Early) >= 1);
    assert!(footholds(&events).is_empty(), "{:?}", footholds(&events));
    // Every landing on the rise reads its load at the toe: each is rejected and re-placed
    // `contact.foothold_retries` times, then kept; the walk still ends.
    let sim = Sim {
        ground: raised_under_second_step,
        cop_dx: 0.04,
        sag: 0.0,
        cop_at: None,
    };
    p.contact.foothold_retries = 2;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let events = run(&mut w, Some(&sim), 0.0, 60.0);
    let f = footholds(&events);
    let kept = f
        .iter()
        .filter(|(_, e)| matches!(e, Event::FootholdRejected { shift: None, .. }))
        .count();
    assert!(kept >= 1, "{f:?}");
    assert_eq!(w.status().phase, PhaseKind::Stand);
    assert_eq!(
        w.counters().foot_replacements as usize + kept,
        f.len(),
        "{f:?}"
    );
    assert!(w.counters().foot_replacements as usize <= 2 * (kept + 3));
}

impl Sim {
    /// Flat ground, the CoP under the sole centres, the servos as the node assumes.
    fn flat() -> Sim {
        Sim {
            ground: flat,
            cop_dx: 0.0,
            sag: 0.0,
            cop_at: None,
        }
    }
}

/// Quaternion (x, y, z, w) of a pitch by `a` [rad].
fn pitched(a: f64) -> [f64; 4] {
    [0.0, (0.5 * a).sin(), 0.0, (0.5 * a).cos()]
}

#[test]
fn a_predicted_fall_halts_the_walk_feet_down_hip_lowered_and_it_resumes_only_after_a_zero_command()
{
    let (model, mut p) = setup();
    walking(&mut p, 0);
    let crouch = p.fall.crouch;
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let sim = Sim::flat();
    let mut t = 0.0;
    // Walk upright until the middle of the second step's swing.
    loop {
        sim.feed(&mut w, t);
        w.accept_imu(t, pitched(0.02), [0.0; 3]).expect("imu");
        let s = w.tick(t).clone();
        assert_eq!(w.counters().falls_predicted, 0);
        if s.phase == PhaseKind::Single && s.step >= 2 && s.time_in_phase > 0.5 * s.phase_duration {
            break;
        }
        t += DT;
        assert!(t < 30.0, "never reached the second swing");
    }
    let Support::Single(stance) = w.status().support else {
        panic!("not in single support");
    };
    let swing = stance.other();
    let swing_z = w.status().targets.feet[swing.index()].p.z();
    let stance_at = w.status().targets.feet[stance.index()].p;
    assert!(swing_z > 0.01, "the swing foot is up: {swing_z}");
    let steps = w.counters().steps;
    let unreachable = w.counters().unreachable_setpoints;
    // The pelvis tips forward at 2 rad/s from 0.3 rad.
    t += DT;
    sim.feed(&mut w, t);
    w.accept_imu(t, pitched(0.3), [0.0, 2.0, 0.0]).expect("imu");
    let s = w.tick(t).clone();
    assert!(
        w.events()
            .iter()
            .any(|e| matches!(e, Event::FallPredicted(pta_core::FallCause::Tilt { .. }))),
        "{:?}",
        w.events()
    );
    assert_eq!(s.phase, PhaseKind::Halt);
    assert!(s.halted.is_some() && w.counters().falls_predicted == 1);
    let hip_z = s.targets.hip.p.z();
    // The halt: C1, the swing foot comes down, the hip lowers; then a stand.
    let mut prev = s.targets;
    let mut worst: f64 = 0.0;
    let end = t + 3.0;
    let mut cmds_ignored = 0;
    while t < end {
        t += DT;
        sim.feed(&mut w, t);
        w.accept_imu(t, pitched(0.02), [0.0; 3]).expect("imu");
        // A command stream that keeps asking to walk does not walk a halted robot.
        w.set_command(0.05, 0.0);
        cmds_ignored += 1;
        let s = w.tick(t).targets;
        for (a, b) in [
            (prev.hip, s.hip),
            (prev.feet[0], s.feet[0]),
            (prev.feet[1], s.feet[1]),
        ] {
            let dv = (b.v - a.v).coords.norm();
            worst = worst.max(dv - a.a.coords.norm().max(b.a.coords.norm()) * DT);
        }
        prev = s;
    }
    assert!(
        worst < 1e-3,
        "velocity jumps by {worst} m/s beyond its acceleration"
    );
    let s = w.status().clone();
    assert_eq!(
        s.phase,
        PhaseKind::Stand,
        "after {cmds_ignored} walk commands"
    );
    assert_eq!(w.counters().steps, steps, "no step after the halt");
    // The stance foot stayed; the swing foot came down to the ground its step was planned on
    // (the stance foot's level: this ground is flat).
    let f = s.targets.feet;
    assert_eq!(f[stance.index()].p, stance_at);
    assert!(
        (f[swing.index()].p.z() - stance_at.z()).abs() < 1e-9,
        "both feet on the ground: {f:?}"
    );
    assert!(
        (s.targets.hip.p.z() - (hip_z - crouch)).abs() < 1e-9,
        "hip {} lowered by {crouch} from {hip_z}",
        s.targets.hip.p.z()
    );
    assert_eq!(w.counters().unreachable_setpoints, unreachable);
    assert!(w.halted().is_some() && w.status().halted.is_some());
    // A zero command re-arms; the next command walks again.
    w.set_command(0.0, 0.0);
    assert!(w.halted().is_none());
    w.set_command(0.05, 0.0);
    let events = run(&mut w, Some(&sim), t, t + 6.0);
    assert!(w.counters().steps > steps, "{events:?}");
    assert!(w.status().halted.is_none());
}

#[test]
fn without_an_imu_or_with_an_upright_one_nothing_halts() {
    let (model, mut p) = setup();
    walking(&mut p, 4);
    let sim = Sim::flat();
    for imu in [false, true] {
        let mut w = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
        let mut t = 0.0;
        while t < 20.0 {
            sim.feed(&mut w, t);
            if imu {
                // Swaying 10 degrees at 0.5 Hz: well inside fall.tilt.
                let a = 0.17 * (std::f64::consts::PI * t).sin();
                let rate = 0.17 * std::f64::consts::PI * (std::f64::consts::PI * t).cos();
                w.accept_imu(t, pitched(a), [0.0, rate, 0.0]).expect("imu");
            }
            w.tick(t);
            t += DT;
        }
        assert_eq!(w.counters().falls_predicted, 0);
        assert_eq!(w.counters().steps, 4, "imu {imu}");
        assert_eq!(w.status().phase, PhaseKind::Stand);
        assert_eq!(w.status().tilt.is_some(), imu);
    }
}

/// Walks upright (IMU level) until the middle of the second step's swing; returns the time.
fn walk_to_second_swing(w: &mut Walker, sim: &Sim) -> f64 {
    let mut t = 0.0;
    loop {
        sim.feed(w, t);
        w.accept_imu(t, pitched(0.0), [0.0; 3]).expect("imu");
        let s = w.tick(t).clone();
        if s.phase == PhaseKind::Single && s.step >= 2 && s.time_in_phase > 0.5 * s.phase_duration {
            return t;
        }
        t += DT;
        assert!(t < 30.0, "never reached the second swing");
    }
}

/// Every point of the walker's window within the URDF's position limits, and consecutive
/// points within its velocity limits.
fn window_within_limits(w: &Walker, model: &RobotModel) -> Result<(), String> {
    let win = w.window();
    for (k, sp) in win.iter().enumerate() {
        for (j, info) in model.joints.iter().enumerate() {
            let q = sp.joints.q[j];
            if q < info.lower - 1e-9 || q > info.upper + 1e-9 {
                return Err(format!(
                    "point {k}: joint {j} at {q} outside [{}, {}]",
                    info.lower, info.upper
                ));
            }
            if k > 0 {
                let v = (q - win[k - 1].joints.q[j]) / (sp.time - win[k - 1].time);
                if v.abs() > info.velocity * (1.0 + 1e-6) {
                    return Err(format!("point {k}: joint {j} moves at {v} rad/s"));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn a_push_in_single_support_is_caught_with_a_step_c1_within_the_limits_and_the_walk_goes_on() {
    let (model, mut p) = setup();
    walking(&mut p, 5);
    let max_step = p.command.max_step_length;
    let mut w = Walker::new(model.clone(), p, 0.0).expect("walker");
    let sim = Sim::flat();
    let mut t = walk_to_second_swing(&mut w, &sim);
    let Support::Single(stance) = w.status().support else {
        panic!("not in single support");
    };
    let swing = stance.other();
    let stance_at = w.status().targets.feet[stance.index()].p;
    let planned = w.timeline().current().phase.end_state().feet[swing.index()].p;
    let steps = w.counters().steps;
    // A push backward: the pelvis tips back at 1.2 / s (the capture point still over the
    // stance sole), 1.8 / s (beyond its heel), then 3 / s (the push's momentum growing), 0.1 s
    // in all; then the robot comes upright again.
    let mut first = None;
    let mut caught = None;
    let mut prev = w.status().targets;
    let mut worst: f64 = 0.0;
    let t_push = t;
    let push_end = t + 0.1;
    let end = t + 3.0;
    while t < end {
        t += DT;
        sim.feed(&mut w, t);
        let (a, rate) = match t - t_push {
            x if x < 0.02 => (-0.03, -1.2),
            x if x < 0.05 => (-0.02, -1.8),
            x if x < 0.1 => (-0.05, -3.0),
            _ => (0.0, 0.0),
        };
        w.accept_imu(t, pitched(a), [0.0, rate, 0.0]).expect("imu");
        let s = w.tick(t).clone();
        for e in w.events() {
            match e {
                Event::PushRecognised(push) => assert_eq!(push.direction(), "backward"),
                Event::CatchStep { side, step } => {
                    assert_eq!(*side, swing);
                    first.get_or_insert(*step);
                }
                _ => {}
            }
        }
        if first.is_some() && t < push_end {
            assert_eq!(s.phase, PhaseKind::Catch);
        }
        if s.phase == PhaseKind::Catch {
            caught = Some((s.targets.feet, s.support));
        }
        window_within_limits(&w, &model).unwrap_or_else(|e| panic!("t = {t}: {e}"));
        for (a, b) in [
            (prev.hip, s.targets.hip),
            (prev.feet[0], s.targets.feet[0]),
            (prev.feet[1], s.targets.feet[1]),
        ] {
            let dv = (b.v - a.v).coords.norm();
            worst = worst.max(dv - a.a.coords.norm().max(b.a.coords.norm()) * DT);
        }
        prev = s.targets;
    }
    let first = first.expect("a catch step");
    // C1: no velocity jump. The check allows what the acceleration at the two ticks explains;
    // at a re-plan inside a tick the old path's acceleration up to the join is not seen, which
    // makes up to ~1 mm/s here; a jump in velocity would be the foot's speed (>= 0.1 m/s).
    assert!(
        worst < 3e-3,
        "velocity jumps by {worst} m/s beyond its acceleration"
    );
    assert_eq!(w.counters().pushes_recognised, 1);
    assert_eq!(w.counters().catch_steps, 1);
    assert_eq!(w.counters().falls_predicted, 0);
    // The first estimate: behind the stance sole's heel, the landing behind the planned one
    // (that was ahead), within a commanded step.
    let heel = model.leg(stance).sole.min_x;
    assert!(first.capture_point.x() < stance_at.x() + heel, "{first:?}");
    assert!(
        first.landing.x() < planned.x() - 0.05,
        "{first:?} vs {planned:?}"
    );
    // The landing followed the capture point as the push grew, within the longest step, on
    // the ground, beside the stance foot at its nominal place.
    let (feet, support) = caught.expect("a catch phase");
    assert_eq!(support, Support::Both, "the catch ends in double support");
    let landed = feet[swing.index()].p;
    assert!(
        landed.x() < first.landing.x() - 0.005,
        "{landed:?} vs {first:?}"
    );
    assert!(stance_at.x() - landed.x() <= max_step + 1e-9, "{landed:?}");
    assert!((landed.z() - stance_at.z()).abs() < 1e-9, "{landed:?}");
    assert!(
        (landed.y() - planned.y()).abs() < 1e-9,
        "{landed:?} vs {planned:?}"
    );
    assert_eq!(feet[stance.index()].p, stance_at);
    // From the stand after the catch the walk goes on: the catch is no commanded step, the
    // single support it cut is walked again; all 5 commanded steps, 6 single supports begun.
    let events = run(&mut w, Some(&sim), t, t + 25.0);
    assert!(steps < 5);
    assert_eq!(w.counters().steps, 6, "{events:?}");
    assert_eq!(w.status().phase, PhaseKind::Stand);
    assert_eq!(w.counters().catch_steps, 1);
}

#[test]
fn a_push_the_stance_sole_can_take_is_reported_and_walked_through() {
    let (model, mut p) = setup();
    walking(&mut p, 4);
    for rate in [0.3, 1.2] {
        let mut w = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
        let sim = Sim::flat();
        let mut t = walk_to_second_swing(&mut w, &sim);
        let end = t + 0.1;
        while t < end {
            t += DT;
            sim.feed(&mut w, t);
            // Leaning 1.2 / s with the hip 0.2 m up: the capture point 3.4 cm ahead, over the
            // stance sole (5 cm to its toe); 0.3 / s is the walk's own kind of sway.
            w.accept_imu(t, pitched(0.0), [0.0, rate, 0.0])
                .expect("imu");
            w.tick(t);
            assert_ne!(w.status().phase, PhaseKind::Catch);
        }
        run(&mut w, Some(&sim), t, t + 15.0);
        assert_eq!(
            w.counters().pushes_recognised,
            u64::from(rate > 0.9),
            "{rate}"
        );
        assert_eq!(w.counters().catch_steps, 0, "{rate}");
        assert_eq!(w.counters().steps, 4);
        assert_eq!(w.status().phase, PhaseKind::Stand);
    }
}

#[test]
fn a_lean_just_after_the_stance_sole_jolted_is_tipping_not_a_push() {
    // In the middle of a swing the pelvis tips forward at 1.2 / s within a tick, from calm;
    // without anything before it that is a push; 20 ms after the stance sole's load jumped by
    // a third of the robot's weight (the ground moved it first) it is tipping.
    let (model, mut p) = setup();
    walking(&mut p, 4);
    for jolt in [false, true] {
        let mut w = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
        let sim = Sim::flat();
        let mut t = walk_to_second_swing(&mut w, &sim);
        let Support::Single(stance) = w.status().support else {
            panic!("not in single support");
        };
        let mut seen = Vec::new();
        for k in 0..10 {
            t += DT;
            sim.feed(&mut w, t);
            if jolt && k == 0 {
                w.accept_pressure(stance, t, &[12.0, 12.0, 3.0])
                    .expect("valid forces");
            }
            let rate = if k >= 4 { 1.2 } else { 0.0 };
            w.accept_imu(t, pitched(0.0), [0.0, rate, 0.0])
                .expect("imu");
            w.tick(t);
            seen.extend(w.events().iter().filter_map(|e| match e {
                Event::PushRecognised(r) => Some(*r),
                _ => None,
            }));
        }
        let [r] = seen[..] else {
            panic!("jolt {jolt}: {seen:?}");
        };
        assert_eq!(r.ground_first, jolt, "{r}");
        assert_eq!(r.is_push(), !jolt, "{r}");
        assert_eq!(w.counters().pushes_recognised, u64::from(!jolt));
        assert_eq!(w.counters().tippings_recognised, u64::from(jolt));
    }
}

#[test]
fn without_an_imu_or_with_push_off_no_push_is_recognised() {
    let (model, mut p) = setup();
    walking(&mut p, 3);
    let sim = Sim::flat();
    let mut off = p.clone();
    off.push.enabled = false;
    for (params, imu) in [(p.clone(), false), (off, true)] {
        let mut w = Walker::new(model.clone(), params, 0.0).expect("walker");
        let mut t = 0.0;
        while t < 15.0 {
            sim.feed(&mut w, t);
            if imu {
                w.accept_imu(t, pitched(0.05), [0.0, 2.0, 0.0]).ok();
            }
            w.tick(t);
            t += DT;
        }
        assert_eq!(w.counters().pushes_recognised, 0);
        assert_eq!(w.counters().catch_steps, 0);
    }
}

#[test]
fn a_biased_gyro_is_learnt_standing_and_the_walk_then_sees_no_push() {
    // The gyro reads 2 rad/s about y on a pelvis that stays upright (the orientation says
    // so): a push at first, none once the bias is learnt, and the walk catches nothing.
    let (model, p) = setup();
    let period = p.step_period();
    let sim = Sim::flat();
    let mut w = Walker::new(model, p, 0.0).expect("walker");
    let mut t = 0.0;
    let step = |w: &mut Walker, t: &mut f64| {
        sim.feed(w, *t);
        w.accept_imu(*t, pitched(0.0), [0.0, 2.0, 0.0])
            .expect("imu");
        w.tick(*t);
        *t += DT;
    };
    while t < 12.0 {
        step(&mut w, &mut t);
    }
    let b = w.gyro_bias();
    assert!((b[1] - 2.0).abs() < 0.01 && b[0].abs() < 1e-9, "{b:?}");
    let standing = w.counters().pushes_recognised;
    assert!(standing <= 1, "{standing}");
    w.set_command(0.1 / period, 0.0);
    while w.counters().steps < 3 {
        step(&mut w, &mut t);
        assert!(t < 30.0, "3 steps by 30 s");
    }
    assert_eq!(w.counters().pushes_recognised, standing);
    assert_eq!(w.counters().catch_steps, 0);
    assert_eq!(w.counters().falls_predicted, 0);
}

#[test]
fn generator_changes_only_while_standing() {
    let (model, p) = setup();
    let period = p.step_period();
    let mut w = Walker::new(model, p.clone(), 0.0).expect("walker");
    run(&mut w, None, 0.0, 0.5);
    // Standing: taken at once.
    let mut kajita = p.clone();
    kajita
        .set("gait.generator", &Value::String("kajita_preview".into()))
        .expect("name");
    w.set_params(kajita.clone()).expect("standing: accepted");
    assert_eq!(w.requested_params().gait.generator.name(), "kajita_preview");
    w.set_command(0.1 / period, 0.0);
    run(&mut w, None, 0.5, 0.5 + p.gait.start_duration + 0.5);
    assert_eq!(w.status().phase, PhaseKind::Single);
    // Walking: refused with the reason, nothing changed.
    let mut ohishi = kajita.clone();
    ohishi
        .set("gait.generator", &Value::String("ohishi_ipm".into()))
        .expect("name");
    let e = w.set_params(ohishi).unwrap_err().to_string();
    assert!(
        e.contains("gait.generator") && e.contains("only while standing"),
        "{e}"
    );
    assert_eq!(w.requested_params().gait.generator.name(), "kajita_preview");
    // Other gait changes still stage while walking.
    let mut slower = kajita.clone();
    slower.gait.swing_height = 0.025;
    w.set_params(slower).expect("gait change while walking");
    // An unknown name is refused by the table, naming the values.
    let mut bad = p.clone();
    let e = bad
        .set("gait.generator", &Value::String("ipm".into()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("pta, ohishi_ipm, kajita_preview, park_gcipm, vanderpol"),
        "{e}"
    );
}
