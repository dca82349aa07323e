//! Prototype of the pta_walker node's ROS layer with a stand-in controller.
//!
//! Everything ROS is the library's (`pta_walker::ros`): the command line (`--ros-args`), the
//! node, its topics and QoS, parameters with descriptions, ranges and a validator served over
//! the standard services, `/clock`, `/diagnostics`, `/rosout`, and the fixed-rate loop. The
//! controller here only makes a smooth sine on every leg joint of the URDF, as a window of
//! `control.window_points` points per tick; the walking core replaces it.
//!
//! ```text
//! ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST cargo run --release --example ros_proto -- \
//!     --ros-args -r __ns:=/robot1 -p control.rate_hz:=200.0 -p demo.amplitude:=0.2
//! ```

use std::f64::consts::TAU;

use clap::Parser;
use pta_walker::ros::msgs::{
    DiagnosticStatus, Duration, Header, JointTrajectory, JointTrajectoryPoint, KeyValue, Point,
    PointStamped, Time, WalkState,
};
use pta_walker::ros::node::{NodeSetup, RosNode};
use pta_walker::ros::params::{ParamSet, ParamSpec};
use pta_walker::ros::runtime::{
    Controller, Inputs, Outputs, Runtime, RuntimeConfig, Shutdown, TickInfo,
};
use pta_walker::ros_args::{parse_args, ParamValue};

/// Arguments that are not ROS's (everything outside `--ros-args ... --`).
#[derive(Parser, Debug)]
#[command(name = "ros_proto", about = "pta_walker ROS-layer prototype")]
struct Cli {
    /// Stop after this many control ticks (0: run until SIGINT/SIGTERM).
    #[arg(long, default_value_t = 0)]
    max_ticks: u64,
}

const MAX_JOINT_SPEED: f64 = 3.0; // rad/s, a hobby servo's order of magnitude

fn specs() -> Vec<ParamSpec> {
    let default_urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/dany_walker.urdf");
    vec![
        ParamSpec::new(
            "robot.urdf_path",
            ParamValue::String(default_urdf.to_string()),
            "URDF of the robot; the leg joints are its revolute joints.",
        )
        .read_only(),
        ParamSpec::new(
            "control.window_points",
            ParamValue::Integer(20),
            "JointTrajectory points per tick, one control period apart.",
        )
        .int_range(1, 200, 1),
        ParamSpec::new(
            "demo.amplitude",
            ParamValue::Double(0.1),
            "Amplitude of the stand-in sine on every joint [rad].",
        )
        .double_range(0.0, 0.5, 0.0),
        ParamSpec::new(
            "demo.frequency_hz",
            ParamValue::Double(0.5),
            "Frequency of the stand-in sine [Hz].",
        )
        .double_range(0.0, 5.0, 0.0)
        .constraints("2 pi * amplitude * frequency must not exceed 3 rad/s"),
    ]
}

/// Cross-parameter rule, run on the whole candidate set.
fn validate(p: &ParamSet) -> Result<(), String> {
    let a = p.f64("demo.amplitude").unwrap_or(0.0);
    let f = p.f64("demo.frequency_hz").unwrap_or(0.0);
    let v = TAU * a * f;
    if v > MAX_JOINT_SPEED {
        return Err(format!(
            "peak joint speed 2*pi*{a}*{f} = {v:.3} rad/s exceeds {MAX_JOINT_SPEED} rad/s"
        ));
    }
    Ok(())
}

fn leg_joints(path: &str) -> Result<Vec<String>, String> {
    let robot = urdf_rs::read_file(path).map_err(|e| format!("cannot read URDF {path}: {e}"))?;
    Ok(robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
        .map(|j| j.name.clone())
        .collect())
}

struct Demo {
    joints: Vec<String>,
    window: usize,
    amplitude: f64,
    frequency: f64,
    max_ticks: u64,
    stop: Shutdown,
}

impl Demo {
    fn configure(&mut self, p: &ParamSet) {
        self.window = p.i64("control.window_points").unwrap_or(20).max(1) as usize;
        self.amplitude = p.f64("demo.amplitude").unwrap_or(0.0);
        self.frequency = p.f64("demo.frequency_hz").unwrap_or(0.0);
    }
}

impl Controller for Demo {
    fn tick(&mut self, tick: &TickInfo, inputs: &Inputs) -> Outputs {
        if self.max_ticks > 0 && tick.index + 1 >= self.max_ticks {
            self.stop.request();
        }
        let dt = tick.period.as_secs_f64();
        let t0 = tick.now.as_secs_f64();
        let w = TAU * self.frequency;
        let a = self.amplitude;
        let points = (1..=self.window)
            .map(|k| {
                let t = t0 + k as f64 * dt;
                let phase = |j: usize| w * t + j as f64 * 0.3;
                let n = self.joints.len();
                JointTrajectoryPoint {
                    positions: (0..n).map(|j| a * phase(j).sin()).collect(),
                    velocities: (0..n).map(|j| a * w * phase(j).cos()).collect(),
                    accelerations: (0..n).map(|j| -a * w * w * phase(j).sin()).collect(),
                    effort: vec![],
                    time_from_start: Duration::from_secs_f64(k as f64 * dt),
                }
            })
            .collect();
        let live = inputs.foot_left.age(tick.now).is_some_and(|age| age < 0.1);
        let header = |frame: &str| Header {
            stamp: tick.now,
            frame_id: frame.to_string(),
        };
        Outputs {
            trajectory: Some(JointTrajectory {
                header: header(""),
                joint_names: self.joints.clone(),
                points,
            }),
            state: Some(WalkState {
                header: header("odom"),
                phase: WalkState::PHASE_STAND,
                phase_name: "stand".into(),
                support: WalkState::SUPPORT_BOTH,
                sensors_live: live,
                zmp_measured: Point {
                    x: f64::NAN,
                    y: f64::NAN,
                    z: f64::NAN,
                },
                ..WalkState::default()
            }),
            zmp: Some(PointStamped {
                header: header("odom"),
                point: Point::default(),
            }),
        }
    }

    fn parameters_changed(&mut self, _changed: &[(String, ParamValue)], all: &ParamSet) {
        self.configure(all);
    }

    fn diagnostics(&self, _now: Time) -> Vec<DiagnosticStatus> {
        vec![DiagnosticStatus {
            level: DiagnosticStatus::OK,
            name: "ros_proto: demo controller".into(),
            message: "sine stand-in for the walking core".into(),
            hardware_id: String::new(),
            values: vec![
                KeyValue::new("joints", self.joints.len()),
                KeyValue::new("window_points", self.window),
            ],
        }]
    }
}

fn run() -> Result<(), String> {
    let (ros, rest) = parse_args(std::env::args()).map_err(|e| e.to_string())?;
    let cli = Cli::parse_from(rest);
    let stop = Shutdown::install().map_err(|e| format!("cannot install signal handlers: {e}"))?;
    let cfg = RuntimeConfig {
        hardware_id: "dany_walker".into(),
        ..RuntimeConfig::default()
    };
    let mut params = cfg.param_specs();
    params.extend(specs());
    let node = RosNode::new(NodeSetup {
        name: "pta_walker".into(),
        namespace: "/".into(),
        ros_args: ros,
        params,
        validator: Some(Box::new(validate)),
    })
    .map_err(|e| e.to_string())?;
    let urdf = match node.param("robot.urdf_path") {
        Some(ParamValue::String(s)) => s,
        _ => return Err("robot.urdf_path is not a string".into()),
    };
    let joints = leg_joints(&urdf)?;
    node.logger().info(&format!(
        "node {} on domain {} ({:?} discovery), {} joints from {urdf}",
        node.identity().fully_qualified_name(),
        node.domain_id(),
        node.discovery(),
        joints.len()
    ));
    let mut demo = Demo {
        joints,
        window: 20,
        amplitude: 0.0,
        frequency: 0.0,
        max_ticks: cli.max_ticks,
        stop: stop.clone(),
    };
    demo.configure(&node.params());
    let mut rt = Runtime::new(node, cfg).map_err(|e| e.to_string())?;
    rt.run(&mut demo, &stop);
    Ok(())
}

fn main() {
    match run() {
        Ok(()) => std::process::exit(0),
        Err(e) => {
            eprintln!("ros_proto: {e}");
            std::process::exit(1);
        }
    }
}
