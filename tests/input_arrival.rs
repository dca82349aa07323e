//! Foot-pressure freshness is judged by when the samples arrived (`Latest::arrivals`), not by
//! the tick that took them: the walker as the runtime's controller, fed by hand (no DDS).
//! `sensors.timeout` is the bundled 0.1 s.

use std::sync::Arc;

use pta_walker::bridge::{
    params, CollectLog, Controller, Inputs, Latest, TickInfo, WalkerController,
};
use pta_walker::msgs::{FootPressure, Header, Time};

const MS: i64 = 1_000_000;
/// The first tick's time (any system time).
const T0: i64 = 1_700_000_000_000 * MS;

fn controller() -> WalkerController {
    let p = params::bundled().expect("bundled parameters");
    assert_eq!(p.sensors.timeout, 0.1);
    let model = Arc::new(pta_walker::bridge::load_model(&p).expect("model"));
    WalkerController::new(model, p, CollectLog::new("/pta_walker"), "/pta_walker")
        .expect("controller")
}

fn sample() -> FootPressure {
    FootPressure {
        header: Header {
            stamp: Time::from_nanos(0),
            frame_id: String::new(),
        },
        forces: vec![3.0, 3.0, 3.0],
    }
}

/// Both soles: one sample arrived at each of `arrived_ms` (relative to T0).
fn inputs(arrived_ms: &[i64]) -> Inputs {
    let side = || {
        let mut l = Latest::<FootPressure>::default();
        for &a in arrived_ms {
            l.batch.push(sample());
            l.arrivals.push(Time::from_nanos(T0 + a * MS));
        }
        l.new = l.batch.len();
        l
    };
    Inputs {
        foot_left: side(),
        foot_right: side(),
        ..Inputs::default()
    }
}

fn tick(c: &mut WalkerController, index: u64, at_ms: i64, inputs: &Inputs) -> bool {
    let info = TickInfo {
        index,
        now: Time::from_nanos(T0 + at_ms * MS),
        period: std::time::Duration::from_millis(5),
        missed: 0,
    };
    c.tick(&info, inputs);
    c.walker().status().sensors_live
}

#[test]
fn a_starved_loop_that_reads_late_keeps_samples_that_arrived_in_time() {
    let mut c = controller();
    assert!(tick(&mut c, 0, 0, &inputs(&[0])));
    // The loop was starved for 300 ms; samples kept arriving every 5 ms and waited in the
    // queue. The newest is 2 ms old at the late tick: fresh.
    let waited: Vec<i64> = (1..60).map(|k| k * 5 + 3).collect();
    assert!(tick(&mut c, 1, 300, &inputs(&waited)));
}

#[test]
fn samples_taken_late_are_as_old_as_their_arrival() {
    let mut c = controller();
    assert!(tick(&mut c, 0, 0, &inputs(&[0])));
    // The sender stopped at 40 ms; a tick at 300 ms takes what waited: 260 ms old, stale,
    // although the tick has only just taken it.
    assert!(!tick(&mut c, 1, 300, &inputs(&[10, 20, 30, 40])));
    // Just inside the timeout at the tick that takes it: live; just past it: not.
    let mut c = controller();
    assert!(tick(&mut c, 0, 0, &inputs(&[0])));
    assert!(tick(&mut c, 1, 149, &inputs(&[50])));
    assert!(!tick(&mut c, 2, 151, &Inputs::default()));
}

#[test]
fn samples_without_arrival_times_arrived_at_their_tick() {
    // What a bag recorded before arrival times replays as: every sample at its tick.
    let mut c = controller();
    let mut old = inputs(&[0]);
    old.foot_left.arrivals.clear();
    old.foot_right.arrivals.clear();
    assert!(tick(&mut c, 0, 0, &old));
    assert!(tick(&mut c, 1, 95, &Inputs::default()));
    assert!(!tick(&mut c, 2, 105, &Inputs::default()));
    assert!(
        tick(&mut c, 3, 300, &old),
        "taken at 300 ms: fresh at 300 ms"
    );
}
