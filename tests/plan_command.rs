//! The `plan` command on the bundled defaults, checked as issue "Done when" asks: swing-foot
//! speed at every lift-off and touchdown, velocity continuity of every Cartesian column, the
//! single-support ZMP margin, joint limits, and forward kinematics of the joint columns against
//! the foot columns. The FK and the limits come from the URDF read independently of the crate.

mod common;

use common::Urdf;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;

struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("column {name}"))
    }
    fn f(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.col(name)]
            .parse()
            .unwrap_or_else(|e| panic!("row {row} {name}: {e}"))
    }
    fn s(&self, row: usize, name: &str) -> &str {
        &self.rows[row][self.col(name)]
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn run_plan(args: &[&str], csv: &PathBuf) -> (Csv, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_pta_walker"))
        .arg("plan")
        .args(args)
        .arg("--out")
        .arg(csv)
        .output()
        .expect("run pta_walker plan");
    assert!(
        out.status.success(),
        "plan failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("plan prints a JSON summary");
    let text = std::fs::read_to_string(csv).expect("CSV written");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (Csv { header, rows }, summary)
}

const FEET: [(&str, &str); 2] = [("lfoot", "l_sole"), ("rfoot", "r_sole")];

#[test]
fn plan_on_bundled_defaults_meets_the_done_when_conditions() {
    let dir = out_dir("plan-defaults");
    let csv_path = dir.join("walk.csv");
    let (csv, summary) = run_plan(&["--steps", "10"], &csv_path);
    let urdf = Urdf::bundled();
    let n = csv.rows.len();
    assert!(n > 1000, "{n} rows");

    // Columns as the issue lists them, then the URDF's revolute joints.
    let fixed = "t,phase,support,hip_x,hip_y,hip_z,lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z,zmp_x,zmp_y,margin";
    assert_eq!(csv.header[..15].join(","), fixed);
    let joints: Vec<String> = csv.header[15..].to_vec();
    let revolute: Vec<&str> = urdf
        .robot
        .joints
        .iter()
        .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(joints.len(), 10);
    for j in &joints {
        assert!(
            revolute.contains(&j.as_str()),
            "{j} is not a URDF revolute joint"
        );
    }

    // Ten single supports, as the summary says.
    let mut single_phases = 0;
    for i in 1..n {
        if csv.s(i, "phase") == "single" && csv.s(i - 1, "phase") != "single" {
            single_phases += 1;
        }
    }
    assert_eq!(single_phases, 10);
    assert_eq!(summary["steps"], 10);

    let dt = csv.f(1, "t") - csv.f(0, "t");

    // Swing-foot speed at every lift-off and touchdown: over the first and the last control
    // interval of each single support, under 1 mm/s.
    let mut boundaries = 0;
    for i in 1..n {
        let (prev, cur) = (csv.s(i - 1, "phase"), csv.s(i, "phase"));
        let lift = cur == "single" && prev != "single";
        let land = prev == "single" && cur != "single";
        if !(lift || land) {
            continue;
        }
        let support = if lift {
            csv.s(i, "support")
        } else {
            csv.s(i - 1, "support")
        };
        let swing = if support == "left" { "rfoot" } else { "lfoot" };
        // Lift-off: the first interval of the single support; touchdown: its last interval.
        let (a, b) = if lift { (i, i + 1) } else { (i - 1, i) };
        let mut d2 = 0.0;
        for ax in ["x", "y", "z"] {
            let c = format!("{swing}_{ax}");
            d2 += (csv.f(b, &c) - csv.f(a, &c)).powi(2);
        }
        let speed = d2.sqrt() / ((b - a) as f64 * dt);
        assert!(
            speed < 1e-3,
            "swing speed {speed} m/s at t={} ({})",
            csv.f(i, "t"),
            if lift { "lift-off" } else { "touchdown" }
        );
        boundaries += 1;
    }
    assert_eq!(boundaries, 20);

    // No velocity jump: between consecutive intervals every Cartesian velocity changes by at
    // most what the largest planned acceleration allows in one control period.
    let planned_peak = planned_peak_acceleration();
    assert!(
        planned_peak > 0.0 && planned_peak < 5.0,
        "planned peak {planned_peak}"
    );
    for c in [
        "hip_x", "hip_y", "hip_z", "lfoot_x", "lfoot_y", "lfoot_z", "rfoot_x", "rfoot_y", "rfoot_z",
    ] {
        for i in 1..n - 1 {
            let d2 = csv.f(i + 1, c) - 2.0 * csv.f(i, c) + csv.f(i - 1, c);
            let jump = d2.abs() / dt; // change of velocity between consecutive intervals
            assert!(
                jump <= planned_peak * dt * 1.05 + 1e-9,
                "{c}: velocity changes by {jump} m/s at t={} (planned peak acceleration {planned_peak} m/s^2)",
                csv.f(i, "t")
            );
        }
    }

    // Model-ZMP margin at least 1 cm throughout single support.
    let mut min_margin = f64::INFINITY;
    for i in 0..n {
        if csv.s(i, "phase") == "single" {
            min_margin = min_margin.min(csv.f(i, "margin"));
        }
    }
    assert!(min_margin >= 0.01, "single-support margin {min_margin}");

    // Every joint inside the URDF's limits.
    for j in &joints {
        let lim = &urdf.joint(j).limit;
        for i in 0..n {
            let q = csv.f(i, j);
            assert!(q >= lim.lower && q <= lim.upper, "{j} = {q} at row {i}");
        }
    }

    // FK of the joint columns reproduces the foot columns within 0.1 mm.
    let mut worst: f64 = 0.0;
    for i in (0..n).step_by(7) {
        let base = Vector3::new(csv.f(i, "hip_x"), csv.f(i, "hip_y"), csv.f(i, "hip_z"));
        let q: HashMap<String, f64> = joints.iter().map(|j| (j.clone(), csv.f(i, j))).collect();
        for (col, frame) in FEET {
            let p = urdf.pose(base, &q, frame).translation.vector;
            let want = Vector3::new(
                csv.f(i, &format!("{col}_x")),
                csv.f(i, &format!("{col}_y")),
                csv.f(i, &format!("{col}_z")),
            );
            worst = worst.max((p - want).norm());
        }
    }
    assert!(
        worst < 1e-4,
        "FK differs from the foot columns by {worst} m"
    );

    // The summary agrees.
    assert!(
        summary["min_single_support_margin_m"]
            .as_f64()
            .expect("margin")
            >= 0.01
    );
    assert!(
        summary["max_swing_speed_liftoff_mps"]
            .as_f64()
            .expect("liftoff")
            < 1e-3
    );
    assert!(
        summary["max_swing_speed_touchdown_mps"]
            .as_f64()
            .expect("touchdown")
            < 1e-3
    );
    assert_eq!(summary["clamped_setpoints"], 0);
    assert_eq!(
        summary["step_designs"].as_array().map(|a| a.len()),
        Some(10)
    );
}

/// The largest |acceleration| of any Cartesian target over the bundled walk, from the library
/// (the CSV has no acceleration columns).
fn planned_peak_acceleration() -> f64 {
    use pta_core::StepCommand;
    let params = pta_walker::bridge::params::bundled().expect("params");
    let model = std::sync::Arc::new(pta_walker::bridge::load_model(&params).expect("model"));
    let cmd = StepCommand {
        length: params.gait.step_length,
        lateral: params.gait.lateral_step,
    };
    let mut w = pta_walker::Walker::new(model, params, 0.0).expect("walker");
    w.walk_steps(cmd, 10);
    let mut peak: f64 = 0.0;
    let mut t = 0.0;
    while t < 40.0 {
        let s = w.tick(t);
        for m in [s.targets.hip, s.targets.feet[0], s.targets.feet[1]] {
            peak = peak.max(m.a.coords.amax());
        }
        t += 0.001;
    }
    peak
}

#[test]
fn plan_reports_a_bad_parameter_file_and_writes_nothing() {
    let dir = out_dir("plan-bad");
    let params = dir.join("bad.yaml");
    std::fs::write(
        &params,
        "pta_walker:\n  ros__parameters:\n    gait:\n      single_support_duration: -1.0\n",
    )
    .expect("write");
    let csv = dir.join("walk.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_pta_walker"))
        .args(["plan", "--params"])
        .arg(&params)
        .arg("--out")
        .arg(&csv)
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.yaml")
            && err.contains("gait.single_support_duration")
            && err.contains("minimum"),
        "{err}"
    );
    assert!(!csv.exists());
}

#[test]
fn plan_reports_a_missing_urdf() {
    let dir = out_dir("plan-nourdf");
    let out = Command::new(env!("CARGO_BIN_EXE_pta_walker"))
        .args(["plan", "--urdf", "/nonexistent/robot.urdf", "--out"])
        .arg(dir.join("walk.csv"))
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/robot.urdf") && err.contains("cannot read"),
        "{err}"
    );
}
