//! `sensors.force_input: wrench`: a 6-axis force/torque sensor per sole (WrenchStamped) instead
//! of FootPressure. The walker's controller is fed the wrench of a point force at a known spot
//! of each sole, computed here as r x F; the measured ZMP it reports must be the force-weighted
//! mean of those spots in odom, and a bad wrench is dropped and counted.

use std::sync::Arc;

use pta_walker::bridge::{CollectLog, Controller, Inputs, TickInfo, WalkerController};
use pta_walker::msgs::{Header, Time, Vector3, Wrench, WrenchStamped};

fn wrench_at(x: f64, y: f64, height: f64, f: [f64; 3]) -> WrenchStamped {
    // torque about the sensor origin, `height` above the sole centre, of F applied at (x, y, 0)
    let r = [x, y, -height];
    let tau = [
        r[1] * f[2] - r[2] * f[1],
        r[2] * f[0] - r[0] * f[2],
        r[0] * f[1] - r[1] * f[0],
    ];
    WrenchStamped {
        header: Header::default(),
        wrench: Wrench {
            force: Vector3 {
                x: f[0],
                y: f[1],
                z: f[2],
            },
            torque: Vector3 {
                x: tau[0],
                y: tau[1],
                z: tau[2],
            },
        },
    }
}

#[test]
fn wrench_cop_becomes_the_measured_zmp_and_bad_wrenches_are_counted() {
    let mut params = pta_walker::bridge::params::bundled().expect("params");
    params.sensors.force_input = "wrench".into();
    params.sensors.wrench_height = 0.02;
    params.validate().expect("valid");
    let model = Arc::new(pta_walker::bridge::load_model(&params).expect("model"));
    let log = CollectLog::new("/pta_walker");
    let mut c = WalkerController::new(model, params, log, "/pta_walker").expect("controller");
    let period = std::time::Duration::from_millis(5);
    // left sole: 12 N at (0.01, 0.005), right sole: 8 N at (-0.02, -0.005), sole frames (both
    // inside the sensor triangle (0.04, +-0.03), (-0.04, 0), where three sensors can show them)
    let spots = [(0.01, 0.005, 12.0), (-0.02, -0.005, 8.0)];
    let mut inputs = Inputs::default();
    let mut last = None;
    for k in 0..40u64 {
        let now = Time::from_nanos(1_000_000_000 + k as i64 * 5_000_000);
        for (slot, (x, y, fz)) in [&mut inputs.wrench_left, &mut inputs.wrench_right]
            .into_iter()
            .zip(spots)
        {
            slot.batch = vec![wrench_at(x, y, 0.02, [0.3, -0.2, fz])];
            slot.arrivals = vec![now];
            slot.new = 1;
        }
        if k == 20 {
            inputs.wrench_left.batch[0].wrench.torque.x = f64::NAN;
        }
        let out = c.tick(
            &TickInfo {
                index: k,
                now,
                period,
                missed: 0,
            },
            &inputs,
        );
        last = out.state;
    }
    let s = last.expect("state");
    assert!(s.sensors_live, "the wrench input makes the sensors live");
    let (l, r) = (s.left_foot_target, s.right_foot_target);
    let w = spots[0].2 + spots[1].2;
    let ex = ((l.x + spots[0].0) * spots[0].2 + (r.x + spots[1].0) * spots[1].2) / w;
    let ey = ((l.y + spots[0].1) * spots[0].2 + (r.y + spots[1].1) * spots[1].2) / w;
    let z = s.zmp_measured;
    assert!(
        (z.x - ex).abs() < 1e-9 && (z.y - ey).abs() < 1e-9,
        "measured ZMP ({}, {}) != expected ({ex}, {ey})",
        z.x,
        z.y
    );
    let diag = c.diagnostics(Time::ZERO);
    let get = |k: &str| {
        diag[0]
            .values
            .iter()
            .find(|kv| kv.key == k)
            .map(|kv| kv.value.clone())
    };
    assert_eq!(get("rejected_wrench").as_deref(), Some("1"));
    assert!(get("last_rejection").is_some_and(|r| r.contains("foot_wrench/left")));
}
