//! Ticks out of the fixed-rate cycle: the node ticks the moment a foot-pressure sample changes
//! a sole's contact state (`Walker::pressure_changes_contact`), between the grid's ticks, with
//! `Walker::tick_out_of_cycle` (no share of the design search). Replay runs such a tick as an
//! ordinary `Walker::tick` at the same time on the same inputs: this checks that both give the
//! same stream bit for bit, over walks where the samples arrive between ticks.

#[path = "../src/testing.rs"]
mod testing;

use pta_core::{Side, StepCommand, Value, Walker};
use std::sync::Arc;

/// Forces on flat ground (or ground `rise` m higher for the swing foot in the second half of
/// its swing): loaded where the sole's target is on it.
fn forces(w: &Walker, side: Side, rise: f64) -> [f64; 3] {
    let s = w.status();
    let z = s.targets.feet[side.index()].p.z();
    let late = s.time_in_phase > 0.5 * s.phase_duration;
    if z <= 2e-4 || (late && z <= rise) {
        [6.0, 6.0, 8.0]
    } else {
        [0.0; 3]
    }
}

/// Runs two walkers through the same samples, each arriving `lag` of a period after a grid
/// tick; the first ticks out of the cycle on a contact-changing sample, the second ticks there
/// as replay does. Returns the number of out-of-cycle ticks.
fn run(rate: f64, rise: f64, lag: f64) -> u64 {
    let mut p = testing::bundled_params().expect("params");
    p.set("control.rate_hz", &Value::Double(rate))
        .expect("rate");
    p.command.walk_on_start = false;
    let model = Arc::new(testing::bundled_model(&p).expect("model"));
    let mut live = Walker::new(model.clone(), p.clone(), 0.0).expect("walker");
    let mut replay = Walker::new(model, p.clone(), 0.0).expect("walker");
    let cmd = StepCommand {
        length: p.gait.step_length,
        lateral: 0.0,
    };
    live.walk_steps(cmd, 100);
    replay.walk_steps(cmd, 100);
    let dt = 1.0 / rate;
    let mut events = 0;
    for i in 0..(10.0 * rate) as usize {
        let t = i as f64 * dt;
        for w in [&mut live, &mut replay] {
            w.tick(t);
        }
        // A sample of each sole between this tick and the next.
        let ta = t + lag * dt;
        let f: [[f64; 3]; 2] = [
            forces(&live, Side::Left, rise),
            forces(&live, Side::Right, rise),
        ];
        let react = Side::BOTH
            .iter()
            .any(|&s| live.pressure_changes_contact(s, &f[s.index()]));
        for w in [&mut live, &mut replay] {
            for s in Side::BOTH {
                w.accept_pressure(s, ta, &f[s.index()]).expect("forces");
            }
        }
        if react {
            events += 1;
            live.tick_out_of_cycle(ta);
            replay.tick(ta);
        }
        // Debug text: bit for bit (it tells -0.0 from 0.0), NaN included.
        let text = |w: &Walker| format!("{:?} {:?}", w.status(), w.window());
        assert_eq!(text(&live), text(&replay), "tick {i}");
        assert_eq!(live.last_fault(), replay.last_fault(), "tick {i}");
    }
    assert!(live.counters().steps >= 3, "{:?}", live.counters());
    events
}

#[test]
fn an_out_of_cycle_tick_publishes_what_an_ordinary_tick_at_its_time_does() {
    let mut events = 0;
    for (rate, rise, lag) in [
        (200.0, 0.0, 0.37),
        (200.0, 0.008, 0.81),
        (1000.0, 0.004, 0.5),
    ] {
        events += run(rate, rise, lag);
    }
    // Touchdowns and releases of every step reacted to.
    assert!(events >= 12, "{events} out-of-cycle ticks");
}
