//! The pta_walker node: the walking core ([`Walker`]) behind the ROS runtime.
//!
//! This file only translates: ROS messages and parameters in, the walker's status and setpoint
//! window out as `joint_trajectory`, `~/state`, `~/zmp`, `/diagnostics` and log lines. What to
//! do with them is the walker's business (`walker/`), how they travel is the runtime's
//! (`runtime.rs`, `node.rs`).

use std::path::Path;
use std::sync::{Arc, OnceLock};

use super::msgs::{
    DiagnosticStatus, Duration as RosDuration, Header, JointTrajectory, JointTrajectoryPoint,
    KeyValue, Point, PointStamped, Time, Vector3, WalkState,
};
use super::node::{NodeSetup, RosLogger, RosNode};
use super::params::{ParamSet, ParamSpec, Validator};
use super::runtime::{
    Controller, Inputs, Outputs, RunSummary, Runtime, RuntimeConfig, Shutdown, TickInfo,
};
use crate::frames::{Side, Support};
use crate::gait::trajectory::PhaseKind;
use crate::params::{ParamError, ParamKind, Params, DESCRIPTORS};
use crate::robot::RobotModel;
use crate::ros_args::{LogSeverity, ParamValue, RosArgs};
use crate::walker::{Event, PressureReject, Touchdown, Walker};

/// The node's name before `__node` remapping.
pub const NODE_NAME: &str = "pta_walker";

/// The parameter groups this node owns: an override in one of them that names no parameter
/// is a typo and stops start-up (rclcpp would only warn).
const GROUPS: [&str; 8] = [
    "robot", "sensors", "control", "gait", "contact", "feedback", "servo", "command",
];

/// The declared parameters, from the descriptor table, with the bundled values as defaults.
pub fn param_specs(defaults: &Params) -> Vec<ParamSpec> {
    DESCRIPTORS
        .iter()
        .filter_map(|d| {
            let default = defaults.get(d.name)?;
            let mut s = ParamSpec::new(d.name, default, d.description);
            if d.read_only {
                s = s.read_only();
            }
            match (d.kind, d.range) {
                (ParamKind::Double, Some((lo, hi))) => s = s.double_range(lo, hi, 0.0),
                (ParamKind::Integer, Some((lo, hi))) => s = s.int_range(lo as i64, hi as i64, 1),
                _ => {}
            }
            if d.name == "gait.first_support" {
                s = s.constraints("left or right");
            }
            Some(s)
        })
        .collect()
}

/// The typed parameters of a complete parameter set (every descriptor present).
pub fn params_from_set(set: &ParamSet) -> Result<Params, ParamError> {
    let mut p =
        Params::bundled().map_err(|e| ParamError::new("bundled parameters", e.to_string()))?;
    for d in DESCRIPTORS {
        if let Some(v) = set.get(d.name) {
            p.set(d.name, v)?;
        }
    }
    p.validate()?;
    Ok(p)
}

/// Checks a whole candidate set: types and ranges of the descriptor table, the cross-checks,
/// and — once the robot model is loaded — a planned walk within the URDF's limits.
pub fn validator(model: Arc<OnceLock<Arc<RobotModel>>>) -> Validator {
    Box::new(move |set: &ParamSet| {
        let p = params_from_set(set).map_err(|e| e.to_string())?;
        if let Some(m) = model.get() {
            crate::walker::check_params(m, &p).map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// Where the controller's log lines go: `/rosout` and stderr in the node ([`RosLogger`]), a
/// collection in `pta_walker replay` ([`CollectLog`]). Only the text goes through it: what the
/// controller publishes never depends on the logger.
pub trait WalkerLog {
    fn log(&self, level: LogSeverity, msg: &str);
    /// The logger's name (the node's fully qualified name), used in diagnostics.
    fn name(&self) -> &str;

    fn debug(&self, msg: &str) {
        self.log(LogSeverity::Debug, msg);
    }
    fn info(&self, msg: &str) {
        self.log(LogSeverity::Info, msg);
    }
    fn warn(&self, msg: &str) {
        self.log(LogSeverity::Warn, msg);
    }
    fn error(&self, msg: &str) {
        self.log(LogSeverity::Error, msg);
    }
}

impl WalkerLog for RosLogger {
    fn log(&self, level: LogSeverity, msg: &str) {
        RosLogger::log(self, level, msg);
    }
    fn name(&self) -> &str {
        RosLogger::name(self)
    }
}

/// A [`WalkerLog`] that keeps the lines (shared between clones), for offline runs.
#[derive(Clone, Debug, Default)]
pub struct CollectLog {
    name: String,
    lines: Arc<std::sync::Mutex<Vec<(LogSeverity, String)>>>,
}

impl CollectLog {
    pub fn new(name: impl Into<String>) -> Self {
        CollectLog {
            name: name.into(),
            lines: Arc::default(),
        }
    }

    /// The lines logged since the last call, oldest first.
    pub fn take(&self) -> Vec<(LogSeverity, String)> {
        match self.lines.lock() {
            Ok(mut g) => std::mem::take(&mut *g),
            Err(p) => std::mem::take(&mut *p.into_inner()),
        }
    }
}

impl WalkerLog for CollectLog {
    fn log(&self, level: LogSeverity, msg: &str) {
        let mut g = match self.lines.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        g.push((level, msg.to_string()));
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// The walker as a [`Controller`] of the runtime.
pub struct WalkerController {
    walker: Walker,
    joint_names: Vec<String>,
    /// ROS time of the walker's time zero (the first tick).
    epoch: Option<i64>,
    last_tick: Option<i64>,
    log: Box<dyn WalkerLog>,
    /// Fully qualified node name: the prefix of the diagnostic status names, as the runtime's.
    fqn: String,
    warned_turn: bool,
    /// A valid cmd_vel has arrived: from then on it, not command.walk_on_start, drives the walk.
    cmd_vel_seen: bool,
    rejected_cmd_vel: u64,
    last_rejection: Option<String>,
    rejections_logged: u64,
}

impl WalkerController {
    /// The controller of `model` with `params`, logging through `log` (a [`RosLogger`] in the
    /// node, a [`CollectLog`] offline); `fqn` is the node's fully qualified name.
    pub fn new(
        model: Arc<RobotModel>,
        params: Params,
        log: impl WalkerLog + 'static,
        fqn: &str,
    ) -> Result<Self, ParamError> {
        let joint_names = model.joint_names().map(String::from).collect();
        Ok(WalkerController {
            walker: Walker::new(model, params, 0.0)?,
            joint_names,
            epoch: None,
            last_tick: None,
            log: Box::new(log),
            fqn: fqn.to_string(),
            warned_turn: false,
            cmd_vel_seen: false,
            rejected_cmd_vel: 0,
            last_rejection: None,
            rejections_logged: 0,
        })
    }

    pub fn walker(&self) -> &Walker {
        &self.walker
    }

    /// Seconds on the walker's time base; a clock that jumps back (a restarted simulation)
    /// restarts the walker standing.
    fn time(&mut self, now: Time) -> f64 {
        let ns = now.to_nanos();
        if let Some(last) = self.last_tick {
            if ns < last {
                self.log.warn(&format!(
                    "the clock went back from {:.3} s to {:.3} s: restarting standing",
                    last as f64 * 1e-9,
                    ns as f64 * 1e-9
                ));
                let model = self.walker.model().clone();
                let params = self.walker.requested_params().clone();
                if let Ok(w) = Walker::new(model, params, 0.0) {
                    self.walker = w;
                }
                self.epoch = None;
            }
        }
        self.last_tick = Some(ns);
        let epoch = *self.epoch.get_or_insert(ns);
        (ns - epoch) as f64 * 1e-9
    }

    fn reject(&mut self, what: String) {
        // The first few in full, then one line per thousand: a flood of bad messages must not
        // become a flood of log lines.
        if self.rejections_logged < 5 || self.rejections_logged % 1000 == 0 {
            self.log.warn(&format!("dropped {what}"));
        }
        self.rejections_logged += 1;
        self.last_rejection = Some(what);
    }

    fn take_inputs(&mut self, t: f64, inputs: &Inputs) {
        for (side, input) in [
            (Side::Left, &inputs.foot_left),
            (Side::Right, &inputs.foot_right),
        ] {
            for m in &input.batch {
                if let Err(e) = self.walker.accept_pressure(side, t, &m.forces) {
                    let reason = match e {
                        PressureReject::WrongLength { .. } => e.to_string(),
                        _ => format!("{e}: {:?}", m.forces),
                    };
                    self.reject(format!("foot_pressure/{side}: {reason}"));
                }
            }
        }
        for tw in &inputs.cmd_vel.batch {
            let (vx, vy, wz) = (tw.linear.x, tw.linear.y, tw.angular.z);
            if !(vx.is_finite() && vy.is_finite() && wz.is_finite()) {
                self.rejected_cmd_vel += 1;
                self.reject(format!("cmd_vel: not a finite velocity ({vx}, {vy}, {wz})"));
                continue;
            }
            if wz != 0.0 && !self.warned_turn {
                self.warned_turn = true;
                self.log.warn(
                    "cmd_vel angular.z ignored: the robot has no yaw joint, it walks straight and sideways only",
                );
            }
            self.cmd_vel_seen = true;
            self.walker.set_command(vx, vy);
        }
    }

    /// Walking on start (no cmd_vel yet): the walk follows gait.step_length / lateral_step and
    /// command.walk_on_start as they are now. The walker reads them only when it is created,
    /// so a live change of them is applied here: a new step length from the next step
    /// boundary on (like every gait change), walk_on_start true starts walking, false stops
    /// at the end of the step.
    fn follow_walk_on_start(&mut self, old: &Params, new: &Params) {
        if self.cmd_vel_seen {
            return;
        }
        let (og, ng) = (&old.gait, &new.gait);
        let (oc, nc) = (&old.command, &new.command);
        let toggled = oc.walk_on_start != nc.walk_on_start;
        let retarget = nc.walk_on_start
            && (og.step_length != ng.step_length
                || og.lateral_step != ng.lateral_step
                || old.step_period() != new.step_period());
        let cmd = crate::gait::planner::StepCommand {
            length: ng.step_length,
            lateral: ng.lateral_step,
        };
        if toggled && !nc.walk_on_start {
            self.walker.set_command(0.0, 0.0);
        } else if toggled && nc.steps > 0 {
            self.walker.walk_steps(cmd, nc.steps);
        } else if (toggled || retarget) && nc.steps == 0 {
            let period = new.step_period();
            self.walker
                .set_command(cmd.length / period, cmd.lateral / period);
        } else if retarget {
            // A bounded walk (command.steps > 0) keeps its step length: the walker does not
            // say how many of its steps are left, so the walk cannot be re-commanded here.
            self.log.warn(
                "gait.step_length / lateral_step changed during a walk of command.steps steps: \
                 it applies to the next walk",
            );
        }
    }

    fn log_events(&self) {
        for e in self.walker.events() {
            match *e {
                Event::PhaseStarted {
                    kind,
                    support,
                    step,
                } => match kind {
                    PhaseKind::Start => self.log.info("starting to walk"),
                    PhaseKind::Stop => self.log.info(&format!("stopping after step {step}")),
                    PhaseKind::Stand => self.log.info("standing"),
                    PhaseKind::Single => self.log.debug(&format!(
                        "step {step}: single support on the {}",
                        support.name()
                    )),
                    PhaseKind::Double => self.log.debug(&format!("step {step}: double support")),
                },
                Event::Touchdown { side, kind, at } => match kind {
                    Touchdown::Early => self.log.info(&format!(
                        "{side} foot touched down early, {at:.3} s into the swing: higher ground"
                    )),
                    Touchdown::LateSearch => self.log.info(&format!(
                        "{side} foot found no ground at the planned height: descending"
                    )),
                    Touchdown::Late => self.log.info(&format!(
                        "{side} foot touched down late, {at:.3} s into the swing: lower ground"
                    )),
                    Touchdown::NoContact => self.log.warn(&format!(
                        "{side} foot found no ground within contact.late_descent_max: stopping here (a new cmd_vel walks on)"
                    )),
                    Touchdown::OnTime | Touchdown::Timed => {}
                },
                Event::SensorsLive(true) => self.log.info("foot pressure live: closed loop"),
                Event::SensorsLive(false) => self.log.warn(&format!(
                    "no fresh foot pressure for {} s: walking open loop",
                    self.walker.params().sensors.timeout
                )),
                Event::ParamsApplied => self
                    .log
                    .info("new gait parameters in effect from this step"),
            }
        }
    }

    fn outputs(&self, now: Time, t: f64) -> Outputs {
        let s = self.walker.status();
        let header = |frame: &str| Header {
            stamp: now,
            frame_id: frame.to_string(),
        };
        let points = self
            .walker
            .window()
            .iter()
            .map(|sp| JointTrajectoryPoint {
                positions: sp.joints.q.to_vec(),
                velocities: sp.joints.qd.to_vec(),
                accelerations: sp.joints.qdd.to_vec(),
                effort: Vec::new(),
                time_from_start: RosDuration::from_nanos(((sp.time - t) * 1e9).round() as i64),
            })
            .collect();
        let point = |p: crate::frames::Point3<crate::frames::Odom>| Point {
            x: p.x(),
            y: p.y(),
            z: p.z(),
        };
        let xy = |z: Option<crate::frames::Point2<crate::frames::Odom>>, height: f64| match z {
            Some(p) => Point {
                x: p.x(),
                y: p.y(),
                z: height,
            },
            None => Point {
                x: f64::NAN,
                y: f64::NAN,
                z: f64::NAN,
            },
        };
        let ground = match s.support {
            Support::Single(side) => s.targets.feet[side.index()].p.z(),
            Support::Both => 0.5 * (s.targets.feet[0].p.z() + s.targets.feet[1].p.z()),
        };
        let zmp_in_use = s.zmp_measured.or(s.zmp_model);
        Outputs {
            trajectory: Some(JointTrajectory {
                header: header(""),
                joint_names: self.joint_names.clone(),
                points,
            }),
            state: Some(WalkState {
                header: header("odom"),
                phase: s.phase.code(),
                phase_name: s.phase.name().to_string(),
                support: match s.support {
                    Support::Both => WalkState::SUPPORT_BOTH,
                    Support::Single(Side::Left) => WalkState::SUPPORT_LEFT,
                    Support::Single(Side::Right) => WalkState::SUPPORT_RIGHT,
                },
                step_index: s.step,
                time_in_phase: s.time_in_phase,
                phase_duration: s.phase_duration,
                sensors_live: s.sensors_live,
                swing_contact: s.swing_contact,
                zmp_measured: xy(s.zmp_measured, ground),
                zmp_model: xy(s.zmp_model, ground),
                stability_margin: s.margin,
                model_margin: s.model_margin,
                hip_target: point(s.targets.hip.p),
                left_foot_target: point(s.targets.feet[0].p),
                right_foot_target: point(s.targets.feet[1].p),
                hip_feedback_offset: Vector3 {
                    x: s.feedback_offset.x(),
                    y: s.feedback_offset.y(),
                    z: 0.0,
                },
            }),
            zmp: zmp_in_use.map(|z| PointStamped {
                header: header("odom"),
                point: xy(Some(z), ground),
            }),
        }
    }
}

impl Controller for WalkerController {
    fn tick(&mut self, tick: &TickInfo, inputs: &Inputs) -> Outputs {
        let t = self.time(tick.now);
        self.take_inputs(t, inputs);
        self.walker.tick(t);
        self.log_events();
        self.outputs(tick.now, t)
    }

    fn parameters_changed(&mut self, changed: &[(String, ParamValue)], all: &ParamSet) {
        // The validator accepted this set (with the robot model) before it was applied.
        match params_from_set(all) {
            Ok(p) => {
                let names: Vec<&str> = changed.iter().map(|(n, _)| n.as_str()).collect();
                let standing = self.walker.status().phase == PhaseKind::Stand;
                let old = self.walker.requested_params().clone();
                self.walker.set_params_checked(p.clone());
                self.follow_walk_on_start(&old, &p);
                self.log.info(&format!(
                    "parameters set: {}{}",
                    names.join(", "),
                    if standing {
                        ""
                    } else {
                        " (gait changes apply at the next step)"
                    }
                ));
            }
            Err(e) => self
                .log
                .error(&format!("accepted parameters do not convert: {e}")),
        }
    }

    fn diagnostics(&self, _now: Time) -> Vec<DiagnosticStatus> {
        let w = &self.walker;
        let s = w.status();
        let c = w.counters();
        let age = w.sensor_age(s.time);
        let (level, message) = if s.sensors_live {
            (
                DiagnosticStatus::OK,
                format!("{}: closed loop", s.phase.name()),
            )
        } else if age.is_finite() {
            (
                DiagnosticStatus::WARN,
                format!(
                    "{}: open loop, foot pressure {age:.2} s old",
                    s.phase.name()
                ),
            )
        } else {
            (
                DiagnosticStatus::WARN,
                format!("{}: open loop, no foot pressure received", s.phase.name()),
            )
        };
        let f = |v: f64| format!("{v:.4}");
        let mut values = vec![
            KeyValue::new("phase", s.phase.name()),
            KeyValue::new("support", s.support.name()),
            KeyValue::new("step", s.step),
            KeyValue::new("sensors_live", s.sensors_live),
            KeyValue::new(
                "sensor_age_s",
                if age.is_finite() {
                    f(age)
                } else {
                    "never".into()
                },
            ),
            KeyValue::new("stability_margin_m", f(s.margin)),
            KeyValue::new("model_margin_m", f(s.model_margin)),
            KeyValue::new("steps_total", c.steps),
            KeyValue::new("early_touchdowns", c.early_touchdowns),
            KeyValue::new("late_touchdowns", c.late_touchdowns),
            KeyValue::new("landings_without_contact", c.landings_without_contact),
            KeyValue::new("rejected_wrong_length", c.rejected_wrong_length),
            KeyValue::new("rejected_not_finite", c.rejected_not_finite),
            KeyValue::new("rejected_negative_force", c.rejected_negative),
            KeyValue::new("rejected_cmd_vel", self.rejected_cmd_vel),
            KeyValue::new("accepted_pressure", c.accepted_pressure),
            KeyValue::new("clamped_setpoints", c.clamped_setpoints),
            KeyValue::new("unreachable_setpoints", c.unreachable_setpoints),
            KeyValue::new("synchronous_searches", c.synchronous_searches),
        ];
        if let Some(r) = &self.last_rejection {
            values.push(KeyValue::new("last_rejection", r));
        }
        if let Some(e) = &s.last_fault {
            values.push(KeyValue::new("last_setpoint_fault", e));
        }
        if let Some(r) = w.last_step_report() {
            values.push(KeyValue::new("design.step", r.step));
            values.push(KeyValue::new(
                "design.hip_offset_x_m",
                f(r.design.hip_offset_x),
            ));
            values.push(KeyValue::new("design.x_h1_ratio", f(r.design.x_h1_ratio)));
            values.push(KeyValue::new(
                "design.lateral_shift_m",
                f(r.design.lateral_shift),
            ));
            values.push(KeyValue::new(
                "design.lateral_sway_m",
                f(r.design.lateral_sway),
            ));
            values.push(KeyValue::new(
                "design.model_margin_m",
                f(r.evaluation.ss_margin),
            ));
        }
        vec![DiagnosticStatus {
            level,
            name: format!("{}: walker", self.fqn),
            message,
            hardware_id: w.model().name.clone(),
            values,
        }]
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
    Model(#[from] crate::robot::ModelError),
    #[error("parameter {0}")]
    Params(#[from] ParamError),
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
    for (name, _) in overrides.for_node(&fqn) {
        let ours = GROUPS.iter().any(|g| name.starts_with(&format!("{g}.")));
        if ours && !DESCRIPTORS.iter().any(|d| d.name == name) {
            let close = DESCRIPTORS
                .iter()
                .filter(|d| d.name.split('.').next() == name.split('.').next())
                .map(|d| d.name)
                .collect::<Vec<_>>()
                .join(", ");
            return Err(StartError::Params(ParamError::new(
                name,
                format!("no such parameter (this group has: {close})"),
            )));
        }
    }
    Ok(())
}

/// Runs the node until SIGINT/SIGTERM. `ros` is the parsed `--ros-args`; `record` (the
/// `--record` flag) overrides the `record_path` parameter. A start-up error about a parameter
/// says which `-p` or `--params-file` set it.
pub fn run(
    ros: RosArgs,
    stop: &Shutdown,
    record: Option<std::path::PathBuf>,
) -> Result<RunSummary, StartError> {
    let origins = match ros.node_identity(NODE_NAME, "/") {
        Ok(id) => {
            let cwd = std::env::current_dir().unwrap_or_else(|_| Path::new("/").to_path_buf());
            ros.parameter_origins(&cwd, &id.fully_qualified_name())
        }
        Err(_) => Vec::new(),
    };
    start_and_run(ros, stop, record).map_err(|e| e.with_origin(&origins))
}

fn start_and_run(
    ros: RosArgs,
    stop: &Shutdown,
    record: Option<std::path::PathBuf>,
) -> Result<RunSummary, StartError> {
    check_unknown_overrides(&ros)?;
    let defaults = Params::bundled().map_err(|e| StartError::Args(e.to_string()))?;
    let model_cell: Arc<OnceLock<Arc<RobotModel>>> = Arc::new(OnceLock::new());
    let node = RosNode::new(NodeSetup {
        name: NODE_NAME.into(),
        namespace: "/".into(),
        ros_args: ros,
        params: param_specs(&defaults),
        validator: Some(validator(model_cell.clone())),
    })
    .map_err(|e| StartError::Node(e.to_string()))?;
    let params = params_from_set(&node.params())?;
    let model = Arc::new(RobotModel::from_params(&params)?);
    crate::walker::check_params(&model, &params)?;
    // From here on every parameter change is checked against the robot.
    let _ = model_cell.set(model.clone());
    let log = node.logger().clone();
    let fqn = node.identity().fully_qualified_name();
    let mut controller = WalkerController::new(model.clone(), params.clone(), log.clone(), &fqn)?;
    let cfg = RuntimeConfig {
        hardware_id: model.name.clone(),
        ..RuntimeConfig::default()
    };
    let mut rt = Runtime::new(node, cfg).map_err(|e| StartError::Node(e.to_string()))?;
    announce(&rt, &model, &params);
    let record = record
        .or_else(|| (!params.record_path.is_empty()).then(|| params.record_path.clone().into()));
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
    let urdf = if params.robot.urdf_path.is_empty() {
        Ok(crate::robot::BUNDLED_URDF.to_string())
    } else {
        std::fs::read_to_string(&params.robot.urdf_path)
    };
    let mut meta = std::collections::BTreeMap::new();
    meta.insert("format".to_string(), "1".to_string());
    meta.insert("node".to_string(), fqn.clone());
    meta.insert("parameters".to_string(), params.to_yaml(&fqn));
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
    let msg = format!(
        "pta_walker: node {fqn} on ROS domain {domain} ({disc:?} discovery), robot '{robot}' from {src}\n\
         \x20 publishes {traj} (trajectory_msgs/msg/JointTrajectory: {n} joints, {pts} points {dt:.1} ms apart, every tick at {rate} Hz)\n\
         \x20          {state} (pta_walker_msgs/msg/WalkState), {zmp} (geometry_msgs/msg/PointStamped), /diagnostics\n\
         \x20 waits for {fl} and {fr} (pta_walker_msgs/msg/FootPressure, forces in the order {lf:?} / {rf:?}): open loop until they arrive\n\
         \x20           {cmd} (geometry_msgs/msg/Twist): linear.x, linear.y start walking; zero stops{clock}{walk}",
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
        fl = resolve("foot_pressure/left"),
        fr = resolve("foot_pressure/right"),
        lf = p.sensors.left_frames,
        rf = p.sensors.right_frames,
        cmd = resolve("cmd_vel"),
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
        let e = StartError::Params(ParamError::new("gait.step", "no such parameter"));
        assert_eq!(
            e.with_origin(&origins()).to_string(),
            "parameter gait.step: no such parameter (set by -p gait.step:=1.0)"
        );
    }

    #[test]
    fn start_errors_list_the_overrides_when_none_is_named() {
        let e = StartError::Params(ParamError::new("command.max_step_length", "a walk fails"));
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
        let e = StartError::Params(ParamError::new("gait.step_length", "bad"));
        assert_eq!(
            e.with_origin(&[]).to_string(),
            "parameter gait.step_length: bad"
        );
    }
}
