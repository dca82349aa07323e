//! The pta_walker node: the walking core ([`Walker`]) behind the ROS runtime.
//!
//! This file only translates: ROS messages and parameters in, the walker's status and setpoint
//! window out as `joint_trajectory`, `~/state`, `~/zmp`, `/diagnostics` and log lines. What to
//! do with them is the walker's business (`walker/`), how they travel is the runtime's
//! (`runtime.rs`, `node.rs`).

use std::path::Path;
use std::sync::{Arc, OnceLock};

use super::logger::RosLogger;
use super::node::{NodeSetup, RosNode};
use super::runtime::{RunSummary, Runtime, RuntimeConfig, Shutdown};
use crate::bridge::params::NODE_INT_PARAMS;
use crate::bridge::walker_controller::{
    param_specs, params_from_set, validator, WalkerController, WalkerLog, GROUPS,
};
use pta_core::RobotModel;
use pta_core::{ConfigError, Params, DESCRIPTORS};
use ros_args::{LogSeverity, ParamValue, RosArgs};

/// The node's name before `__node` remapping.
pub const NODE_NAME: &str = "pta_walker";

impl WalkerLog for RosLogger {
    fn log(&self, level: LogSeverity, msg: &str) {
        RosLogger::log(self, level, msg);
    }
    fn name(&self) -> &str {
        RosLogger::name(self)
    }
}

/// Why the node could not start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error("{0}")]
    Args(String),
    #[error("{0}")]
    Node(String),
    #[error("{0}")]
    Model(#[from] pta_core::ModelError),
    #[error("parameter {0}")]
    Params(#[from] ConfigError),
    #[error("{0}")]
    Realtime(#[from] super::realtime::RealtimeError),
    /// A parameter problem, with where the offending value came from.
    #[error("{error} ({origin})")]
    From {
        error: Box<StartError>,
        origin: String,
    },
}

impl StartError {
    /// Says which `-p` rule or `--params-file` set the parameter this error is about; if it
    /// names none of the overrides, lists them all (the problem may come from their
    /// combination). Errors that are not about parameter values are returned as they are.
    pub fn with_origin(self, origins: &[(String, String)]) -> StartError {
        let about_params = match &self {
            StartError::Params(_) => true,
            StartError::Node(m) => m.starts_with("parameters"),
            _ => false,
        };
        if !about_params || origins.is_empty() {
            return self;
        }
        let text = self.to_string();
        let mentions = |name: &str| {
            text.match_indices(name).any(|(i, _)| {
                let before = text[..i].chars().next_back();
                let after = text[i + name.len()..].chars().next();
                let ident = |c: Option<char>| {
                    c.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
                };
                !ident(before) && !ident(after)
            })
        };
        let named = origins
            .iter()
            .filter(|(n, _)| mentions(n))
            .max_by_key(|(n, _)| n.len());
        let origin = match named {
            Some((_, o)) => format!("set by {o}"),
            None => format!(
                "overrides in effect: {}",
                origins
                    .iter()
                    .map(|(n, o)| format!("{n} from {o}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        StartError::From {
            error: Box::new(self),
            origin,
        }
    }
}

/// Overrides for undeclared names in this node's parameter groups are typos: refuse them.
fn check_unknown_overrides(ros: &RosArgs) -> Result<(), StartError> {
    let fqn = ros
        .node_identity(NODE_NAME, "/")
        .map_err(|e| StartError::Args(e.to_string()))?
        .fully_qualified_name();
    let cwd = std::env::current_dir().unwrap_or_else(|_| Path::new("/").to_path_buf());
    let overrides = ros
        .load_parameter_overrides(&cwd)
        .map_err(|e| StartError::Args(e.to_string()))?;
    // The walker's groups and the node's own `realtime` group.
    let known: Vec<&str> = DESCRIPTORS
        .iter()
        .map(|d| d.name)
        .chain(NODE_INT_PARAMS.iter().map(|p| p.0))
        .collect();
    let group = |n: &str| n.split('.').next().map(str::to_owned);
    for (name, _) in overrides.for_node(&fqn) {
        let ours = GROUPS
            .iter()
            .chain(["realtime"].iter())
            .any(|g| name.starts_with(&format!("{g}.")));
        if ours && !known.contains(&name.as_str()) {
            let close = known
                .iter()
                .filter(|k| group(k) == group(&name))
                .copied()
                .collect::<Vec<_>>()
                .join(", ");
            return Err(StartError::Params(ConfigError::new(
                name,
                format!("no such parameter (this group has: {close})"),
            )));
        }
    }
    Ok(())
}

/// Runs the node until SIGINT/SIGTERM. `ros` is the parsed `--ros-args`; `record` (the
/// `--record` flag) overrides the `record_path` parameter, `realtime` (the
/// `--realtime-priority` flag) the `realtime.priority` parameter. A start-up error about a
/// parameter says which `-p` or `--params-file` set it.
pub fn run(
    ros: RosArgs,
    stop: &Shutdown,
    record: Option<std::path::PathBuf>,
    realtime: Option<i32>,
) -> Result<RunSummary, StartError> {
    let origins = match ros.node_identity(NODE_NAME, "/") {
        Ok(id) => {
            let cwd = std::env::current_dir().unwrap_or_else(|_| Path::new("/").to_path_buf());
            ros.parameter_origins(&cwd, &id.fully_qualified_name())
        }
        Err(_) => Vec::new(),
    };
    start_and_run(ros, stop, record, realtime).map_err(|e| e.with_origin(&origins))
}

fn start_and_run(
    ros: RosArgs,
    stop: &Shutdown,
    record: Option<std::path::PathBuf>,
    realtime: Option<i32>,
) -> Result<RunSummary, StartError> {
    check_unknown_overrides(&ros)?;
    let defaults = crate::bridge::params::bundled().map_err(|e| StartError::Args(e.to_string()))?;
    let model_cell: Arc<OnceLock<Arc<RobotModel>>> = Arc::new(OnceLock::new());
    let gate = crate::bridge::generator_gate::GeneratorGate::default();
    let node = RosNode::new(NodeSetup {
        name: NODE_NAME.into(),
        namespace: "/".into(),
        ros_args: ros,
        params: param_specs(&defaults),
        validator: Some(validator(model_cell.clone(), gate.clone())),
    })
    .map_err(|e| StartError::Node(e.to_string()))?;
    let params = params_from_set(&node.params())?;
    let model = Arc::new(crate::bridge::load_model(&params)?);
    pta_core::check_params(&model, &params)?;
    // From here on every parameter change is checked against the robot.
    let _ = model_cell.set(model.clone());
    let log = node.logger().clone();
    let fqn = node.identity().fully_qualified_name();
    let mut controller = WalkerController::new(model.clone(), params.clone(), log.clone(), &fqn)?;
    controller.set_generator_gate(gate);
    let urdf = urdf_text(&params);
    if let Err(e) = &urdf {
        log.warn(&format!("robot_description not published: {e}"));
    }
    let cfg = RuntimeConfig {
        hardware_id: model.name.clone(),
        wrench_input: params.sensors.force_input == "wrench",
        odometry: params.odometry.enabled,
        markers: true,
        robot_description: urdf.ok(),
        ..RuntimeConfig::default()
    };
    let mut rt = Runtime::new(node, cfg).map_err(|e| StartError::Node(e.to_string()))?;
    // Before the recorder's thread starts (it stays on the normal scheduler) and the loop.
    if let Some(req) = realtime_request(&rt, realtime) {
        let granted = super::realtime::enter(&req)?;
        log.info(&granted.describe());
    }
    announce(&rt, &model, &params);
    let record_path = match rt.node().params().get("record_path") {
        Some(ParamValue::String(s)) => s.clone(),
        _ => String::new(),
    };
    let record = record.or_else(|| (!record_path.is_empty()).then(|| record_path.into()));
    if let Some(dir) = record {
        start_recording(&mut rt, &dir, &model, &params, &log);
    }
    let summary = rt.run(&mut controller, stop);
    match rt.finish_recording() {
        Some(Ok(b)) => log.info(&format!(
            "recording finished: {} ({} messages)",
            b.mcap_path.display(),
            b.info.message_count
        )),
        Some(Err(e)) => log.error(&format!("recording failed: {e}")),
        None => {}
    }
    Ok(summary)
}

/// The real-time request: the flag, else the `realtime.priority` parameter if not 0.
fn realtime_request(rt: &Runtime, flag: Option<i32>) -> Option<super::realtime::Request> {
    if let Some(p) = flag {
        return Some(super::realtime::Request {
            priority: p,
            origin: format!("--realtime-priority {p}"),
        });
    }
    match rt.node().params().get("realtime.priority") {
        Some(ParamValue::Integer(p)) if *p != 0 => Some(super::realtime::Request {
            priority: i32::try_from(*p).unwrap_or(i32::MAX),
            origin: format!("parameter realtime.priority = {p}"),
        }),
        _ => None,
    }
}

/// The URDF text the model was loaded from (`robot.urdf_path`, or the bundled one).
fn urdf_text(params: &Params) -> std::io::Result<String> {
    if params.robot.urdf_path.is_empty() {
        Ok(crate::bridge::BUNDLED_URDF.to_string())
    } else {
        std::fs::read_to_string(&params.robot.urdf_path)
    }
}

/// Starts recording; a path that cannot be written is reported, and the node walks on
/// without recording.
fn start_recording(
    rt: &mut Runtime,
    dir: &Path,
    model: &RobotModel,
    params: &Params,
    log: &RosLogger,
) {
    let fqn = rt.node().identity().fully_qualified_name();
    let urdf = urdf_text(params);
    let mut meta = std::collections::BTreeMap::new();
    meta.insert("format".to_string(), "1".to_string());
    meta.insert("node".to_string(), fqn.clone());
    meta.insert(
        "parameters".to_string(),
        crate::bridge::params::to_yaml(params, &fqn),
    );
    meta.insert("urdf_source".to_string(), model.source.clone());
    match urdf {
        Ok(text) => {
            meta.insert("urdf".to_string(), text);
        }
        Err(e) => log.warn(&format!("recording without the URDF text: {e}")),
    }
    meta.insert(
        "use_sim_time".to_string(),
        rt.node().clock().use_sim_time().to_string(),
    );
    match rt.start_recording(dir, meta) {
        Ok(path) => log.info(&format!("recording every topic to {}", path.display())),
        Err(e) => log.error(&format!(
            "not recording: {e}; walking on without a recording"
        )),
    }
}

/// The one start-up message: where the node publishes and what it waits for.
fn announce(rt: &Runtime, model: &RobotModel, p: &Params) {
    let node = rt.node();
    let id = node.identity();
    let resolve = |t: &str| {
        node.ros_args()
            .resolve_topic(id, t)
            .unwrap_or_else(|_| t.to_string())
    };
    let sim = node.clock().use_sim_time();
    let wrench = p.sensors.force_input == "wrench";
    let extra = format!(
            "{}{markers} (visualization_msgs/msg/MarkerArray, {mr} Hz), {desc} (std_msgs/msg/String, latched URDF)",
            if p.odometry.enabled {
                format!(
                    "/tf ({} -> {}, tf2_msgs/msg/TFMessage), {} (nav_msgs/msg/Odometry; joints from {} when it arrives), ",
                    p.odometry.odom_frame,
                    p.odometry.base_frame,
                    resolve("odom"),
                    resolve("joint_states")
                )
            } else {
                String::from("(odometry off) ")
            },
            markers = resolve("~/markers"),
            mr = p.markers.rate_hz,
            desc = resolve("robot_description"),
        );
    let msg = format!(
        "pta_walker: node {fqn} on ROS domain {domain} ({disc:?} discovery), robot '{robot}' from {src}\n\
         \x20 publishes {traj} (trajectory_msgs/msg/JointTrajectory: {n} joints, {pts} points {dt:.1} ms apart, every tick at {rate} Hz)\n\
         \x20          {state} (pta_walker_msgs/msg/WalkState), {zmp} (geometry_msgs/msg/PointStamped), /diagnostics\n\
         \x20          {extra}\n\
         \x20 waits for {fl} and {fr} ({forces}): open loop until they arrive\n\
         \x20           {cmd} (geometry_msgs/msg/Twist): linear.x, linear.y start walking; zero stops\n\
         \x20           {imu} (sensor_msgs/msg/Imu, optional): the base link's tilt predicts falls{fall}{clock}{walk}",
        fqn = id.fully_qualified_name(),
        domain = node.domain_id(),
        disc = node.discovery(),
        robot = model.name,
        src = model.source,
        traj = resolve("joint_trajectory"),
        n = model.joints.len(),
        pts = p.control.window_points,
        dt = 1e3 / p.control.rate_hz,
        rate = p.control.rate_hz,
        state = resolve("~/state"),
        zmp = resolve("~/zmp"),
        extra = extra,
        fl = resolve(if wrench { "foot_wrench/left" } else { "foot_pressure/left" }),
        fr = resolve(if wrench { "foot_wrench/right" } else { "foot_pressure/right" }),
        forces = if wrench {
            format!(
                "geometry_msgs/msg/WrenchStamped, the ground's wrench on the sole in a frame parallel to the sole frame {} m above it",
                p.sensors.wrench_height
            )
        } else {
            format!(
                "pta_walker_msgs/msg/FootPressure, forces in the order {:?} / {:?}",
                p.sensors.left_frames, p.sensors.right_frames
            )
        },
        cmd = resolve("cmd_vel"),
        imu = resolve("imu"),
        fall = if p.fall.enabled { "" } else { " (fall.enabled: false)" },
        clock = if sim { "\n  use_sim_time: ticks follow /clock (rosgraph_msgs/msg/Clock)" } else { "" },
        walk = if p.command.walk_on_start { "\n  command.walk_on_start: walking now" } else { "" },
    );
    println!("{msg}");
    node.logger().info(&format!(
        "ready: {} publishing on {}",
        id.fully_qualified_name(),
        resolve("joint_trajectory")
    ));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn origins() -> Vec<(String, String)> {
        vec![
            (
                "gait.step_length".into(),
                "--params-file /tmp/a.yaml".into(),
            ),
            ("gait.step".into(), "-p gait.step:=1.0".into()),
            (
                "gait.single_support_duration".into(),
                "-p gait.single_support_duration:=0.3".into(),
            ),
        ]
    }

    #[test]
    fn start_errors_name_the_source_of_the_value() {
        let e = StartError::Node("parameters: gait.step_length = 0.5 is outside its range".into());
        assert_eq!(
            e.with_origin(&origins()).to_string(),
            "parameters: gait.step_length = 0.5 is outside its range (set by --params-file /tmp/a.yaml)"
        );
        let e = StartError::Params(ConfigError::new("gait.step", "no such parameter"));
        assert_eq!(
            e.with_origin(&origins()).to_string(),
            "parameter gait.step: no such parameter (set by -p gait.step:=1.0)"
        );
    }

    #[test]
    fn start_errors_list_the_overrides_when_none_is_named() {
        let e = StartError::Params(ConfigError::new("command.max_step_length", "a walk fails"));
        let s = e.with_origin(&origins()).to_string();
        assert!(s.starts_with("parameter command.max_step_length: a walk fails (overrides in effect: gait.step_length from --params-file /tmp/a.yaml, "), "{s}");
        assert!(
            s.contains("gait.single_support_duration from -p gait.single_support_duration:=0.3")
        );
    }

    #[test]
    fn other_start_errors_are_left_alone() {
        let e = StartError::Args("cannot read parameter file x".into());
        assert_eq!(
            e.with_origin(&origins()).to_string(),
            "cannot read parameter file x"
        );
        let e = StartError::Node("cannot create the DDS participant: x".into());
        assert_eq!(
            e.with_origin(&origins()).to_string(),
            "cannot create the DDS participant: x"
        );
        let e = StartError::Params(ConfigError::new("gait.step_length", "bad"));
        assert_eq!(
            e.with_origin(&[]).to_string(),
            "parameter gait.step_length: bad"
        );
    }
}
