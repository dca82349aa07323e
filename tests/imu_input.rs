//! The optional `imu` input through the node's controller: malformed samples are dropped and
//! counted with a reason, a tilting pelvis halts the walk (WalkState PHASE_HALT, /diagnostics
//! ERROR with the cause, an error in the log), a cmd_vel stream does not walk the halted robot
//! on, and a zero command re-arms it.

use std::sync::Arc;

use pta_walker::bridge::{CollectLog, Controller, Inputs, TickInfo, WalkerController};
use pta_walker::msgs::{
    DiagnosticStatus, Header, Imu, Quaternion, Time, Twist, Vector3, WalkState,
};

fn imu(frame: &str, q: [f64; 4], gyro_y: f64) -> Imu {
    Imu {
        header: Header {
            stamp: Time::ZERO,
            frame_id: frame.into(),
        },
        orientation: Quaternion {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        },
        angular_velocity: Vector3 {
            x: 0.0,
            y: gyro_y,
            z: 0.0,
        },
        ..Imu::default()
    }
}

fn pitched(a: f64) -> [f64; 4] {
    [0.0, (0.5 * a).sin(), 0.0, (0.5 * a).cos()]
}

fn twist(vx: f64) -> Twist {
    Twist {
        linear: Vector3 {
            x: vx,
            y: 0.0,
            z: 0.0,
        },
        ..Twist::default()
    }
}

struct Rig {
    c: WalkerController,
    log: CollectLog,
    inputs: Inputs,
    k: u64,
}

impl Rig {
    fn new() -> Rig {
        let params = pta_walker::bridge::params::bundled().expect("params");
        let model = Arc::new(pta_walker::bridge::load_model(&params).expect("model"));
        let log = CollectLog::new("/pta_walker");
        let c = WalkerController::new(model, params, log.clone(), "/pta_walker").expect("c");
        Rig {
            c,
            log,
            inputs: Inputs::default(),
            k: 0,
        }
    }

    fn now(&self) -> Time {
        Time::from_nanos(1_000_000_000 + self.k as i64 * 5_000_000)
    }

    /// One tick (open loop: no foot pressure) with these IMU samples and commands.
    fn tick(&mut self, imu: Vec<Imu>, cmd: Vec<Twist>) -> WalkState {
        let now = self.now();
        for (slot_new, n) in [
            (&mut self.inputs.imu.new, imu.len()),
            (&mut self.inputs.cmd_vel.new, cmd.len()),
        ] {
            *slot_new = n;
        }
        self.inputs.imu.arrivals = vec![now; imu.len()];
        self.inputs.imu.batch = imu;
        self.inputs.cmd_vel.arrivals = vec![now; cmd.len()];
        self.inputs.cmd_vel.batch = cmd;
        let out = self.c.tick(
            &TickInfo {
                index: self.k,
                now,
                period: std::time::Duration::from_millis(5),
                missed: 0,
            },
            &self.inputs,
        );
        self.k += 1;
        out.state.expect("a state every tick")
    }

    fn walker_diag(&self) -> DiagnosticStatus {
        self.c
            .diagnostics(self.now())
            .into_iter()
            .find(|d| d.name.ends_with(": walker"))
            .expect("walker status")
    }
}

fn value(d: &DiagnosticStatus, key: &str) -> String {
    d.values
        .iter()
        .find(|kv| kv.key == key)
        .map(|kv| kv.value.clone())
        .unwrap_or_else(|| panic!("no {key} in {:?}", d.values))
}

#[test]
fn bad_imu_samples_are_dropped_and_counted_with_a_reason() {
    let mut r = Rig::new();
    let mut no_orientation = imu("base_link", pitched(0.0), 0.0);
    no_orientation.orientation_covariance[0] = -1.0;
    let bad = vec![
        imu("imu_link", pitched(0.0), 0.0),
        imu("base_link", [0.0, 0.0, 0.0, 3.0], 0.0),
        imu("base_link", pitched(0.0), f64::NAN),
        no_orientation,
    ];
    r.tick(bad, vec![]);
    let d = r.walker_diag();
    assert_eq!(value(&d, "rejected_imu"), "4");
    assert_eq!(value(&d, "accepted_imu"), "0");
    assert_eq!(value(&d, "trunk_tilt_deg"), "no imu");
    let lines: Vec<String> = r.log.take().into_iter().map(|(_, l)| l).collect();
    let all = lines.join("\n");
    for reason in [
        "is not the base link",
        "unit length",
        "not finite",
        "no orientation",
    ] {
        assert!(all.contains(reason), "{reason}: {all}");
    }
    // Good ones (and an unnamed frame) count and show the tilt.
    r.tick(
        vec![
            imu("", pitched(0.1), 0.0),
            imu("base_link", pitched(0.1), 0.0),
        ],
        vec![],
    );
    let d = r.walker_diag();
    assert_eq!(value(&d, "accepted_imu"), "2");
    // Two samples a tick apart, both still: no bias learnt yet (it takes 50 ms of them).
    assert_eq!(value(&d, "imu_gyro_bias_radps"), "0.000 0.000 0.000");
    assert_eq!(
        value(&d, "trunk_tilt_deg"),
        format!("{:.2}", 0.1f64.to_degrees())
    );
}

#[test]
fn a_tipping_pelvis_halts_the_walk_and_only_a_zero_command_re_arms_it() {
    let mut r = Rig::new();
    let mut s = r.tick(upright(), vec![twist(0.03)]);
    let mut walked = 0;
    while walked < 800 {
        s = r.tick(upright(), vec![]);
        walked += 1;
        if s.phase == WalkState::PHASE_SINGLE_SUPPORT {
            break;
        }
    }
    assert_eq!(
        s.phase,
        WalkState::PHASE_SINGLE_SUPPORT,
        "it never lifted a foot"
    );
    let s = r.tick(vec![imu("base_link", pitched(0.45), 1.5)], vec![]);
    assert_eq!(
        (s.phase, s.phase_name.as_str()),
        (WalkState::PHASE_HALT, "halt")
    );
    let d = r.walker_diag();
    assert_eq!(d.level, DiagnosticStatus::ERROR);
    assert!(d.message.contains("fall predicted"), "{}", d.message);
    assert_eq!(value(&d, "falls_predicted"), "1");
    let logged = r.log.take();
    assert!(
        logged
            .iter()
            .any(|(_, l)| l.starts_with("fall predicted: pelvis tilted 25.8 deg")),
        "{logged:?}"
    );
    // A stream of walk commands (as teleop sends) does not walk it on.
    let mut s = s;
    for _ in 0..600 {
        s = r.tick(upright(), vec![twist(0.03)]);
    }
    assert_eq!(s.phase, WalkState::PHASE_STAND);
    assert!(r.walker_diag().message.contains("halted"));
    // Zero, then a walk again.
    r.tick(upright(), vec![twist(0.0)]);
    r.tick(upright(), vec![twist(0.03)]);
    let mut lifted = false;
    for _ in 0..800 {
        if r.tick(upright(), vec![]).phase == WalkState::PHASE_SINGLE_SUPPORT {
            lifted = true;
            break;
        }
    }
    assert!(lifted, "it did not walk again after a zero command");
    let d = r.walker_diag();
    assert_ne!(d.level, DiagnosticStatus::ERROR, "{}", d.message);
    assert!(!d.message.contains("halted") && value(&d, "halted") == "no");
}

fn upright() -> Vec<Imu> {
    vec![imu("base_link", pitched(0.0), 0.0)]
}

/// Walks, the IMU upright, until well into a single support (the swing foot in the air).
fn walk_into_single_support(r: &mut Rig) {
    r.tick(upright(), vec![twist(0.03)]);
    let mut single = 0;
    for _ in 0..2000 {
        if r.tick(upright(), vec![]).phase == WalkState::PHASE_SINGLE_SUPPORT {
            single += 1;
            if single > 100 {
                break;
            }
        } else {
            single = 0;
        }
    }
    assert!(single > 100, "no single support");
    r.log.take();
}

#[test]
fn a_pelvis_tipping_slowly_is_said_to_be_tipping_not_a_push() {
    let mut r = Rig::new();
    walk_into_single_support(&mut r);
    // Leaning at 0.3 / s for 0.1 s (beyond a quarter of push.lean_rate: not calm), then at
    // 3.5 / s: the rate rose over more than push.rise_time.
    for _ in 0..20 {
        r.tick(vec![imu("base_link", pitched(0.02), 0.3)], vec![]);
    }
    let s = r.tick(vec![imu("base_link", pitched(0.05), 3.5)], vec![]);
    assert_eq!(s.phase, WalkState::PHASE_CATCH);
    let d = r.walker_diag();
    assert!(
        d.message
            .contains("catching the pelvis tipping over the stance sole's support, not a push"),
        "{}",
        d.message
    );
    assert_eq!(value(&d, "pushes_recognised"), "0");
    assert_eq!(value(&d, "tippings_recognised"), "1");
    assert_eq!(value(&d, "last_push"), "none");
    assert!(value(&d, "last_tipping").contains("s from calm"));
    let logged = r.log.take();
    assert!(
        logged
            .iter()
            .any(|(_, l)| l.starts_with("tipping recognised (not a push")),
        "{logged:?}"
    );
}

#[test]
fn a_push_in_single_support_is_caught_and_said_so_in_state_diagnostics_and_the_log() {
    let mut r = Rig::new();
    walk_into_single_support(&mut r);
    // Tipping forward at 3.5 / s: the capture point beyond the stance sole's toe.
    let s = r.tick(vec![imu("base_link", pitched(0.05), 3.5)], vec![]);
    assert_eq!(
        (s.phase, s.phase_name.as_str()),
        (WalkState::PHASE_CATCH, "catch")
    );
    let d = r.walker_diag();
    assert_eq!(d.level, DiagnosticStatus::WARN, "{}", d.message);
    assert!(
        d.message
            .contains("catching a push (pelvis tipping forward"),
        "{}",
        d.message
    );
    assert_eq!(value(&d, "pushes_recognised"), "1");
    assert_eq!(value(&d, "catch_steps"), "1");
    assert!(value(&d, "last_push").contains("forward"));
    let logged = r.log.take();
    for line in [
        "push recognised: pelvis tipping forward at 3.50 / s",
        "catch step: the capture point",
    ] {
        assert!(
            logged.iter().any(|(_, l)| l.starts_with(line)),
            "{line}: {logged:?}"
        );
    }
    // The catch ends in a stand, no halt, and the walk goes on.
    let mut walked = false;
    for _ in 0..1000 {
        if r.tick(upright(), vec![]).phase == WalkState::PHASE_SINGLE_SUPPORT {
            walked = true;
            break;
        }
    }
    assert!(walked, "the walk did not go on after the catch");
    assert_eq!(value(&r.walker_diag(), "halted"), "no");
}
