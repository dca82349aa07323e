//! `pta_walker replay BAG`: the recorded inputs of a bag fed through the walking core offline,
//! without DDS, and its outputs compared with the recorded ones, bit for bit.
//!
//! A bag recorded by the node (`--record DIR`, `-p record_path:=DIR`) holds, besides the
//! messages, the MCAP Metadata record `pta_walker` (the node's name, every parameter as a ROS 2
//! parameter file, the URDF text, the recorded topics' roles) and one record
//! `pta_walker.parameters.N` per accepted live parameter change. Log times are node times: a
//! tick's inputs and outputs are all logged at the tick's time, in the order the control
//! thread queued them (inputs, then `joint_trajectory`, `~/state`, `~/zmp`); a parameter change
//! sits in the file between the ticks it was applied between.
//!
//! Replay rebuilds the parameters and the robot from `pta_walker`, then for every recorded tick
//! (a `joint_trajectory` message) runs a fresh [`WalkerController`] — the node's own controller,
//! logging into a [`CollectLog`] — on the inputs logged at that time, and compares its
//! `JointTrajectory`, `WalkState` and `PointStamped` with the recorded ones field by field
//! (floats by their bits; NaN equals NaN).
//!
//! The bag is read front to back ([`BagStream`]), so a bag whose recorder was killed replays up
//! to its last complete chunk; its last tick, which may have lost its last messages with the
//! chunk that was being written, is not compared.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Serialize;

use crate::bridge::param_table::ParamSet;
use crate::bridge::{CollectLog, Controller, Inputs, Latest, Outputs, TickInfo, WalkerController};
use crate::msgs::{
    from_wire_bytes, to_wire_bytes, FootPressure, Imu, JointState, JointTrajectory, PointStamped,
    Time, Twist, WalkState, WrenchStamped,
};
use crate::ros::runtime::{
    RECORD_INPUT_ARRIVAL, RECORD_METADATA, RECORD_PARAM_CHANGE, RECORD_TOPIC_PREFIX,
};
use pta_core::RobotModel;
use pta_core::{Params, DESCRIPTORS};
use ros_args::{parse_params_yaml, parse_yaml_value, ParamValue};
use rosbag2_mcap::{BagRecord, BagStream, RecordError, StreamEnd, RECOVERED_METADATA};

/// Why a bag cannot be replayed (as opposed to replaying with mismatches).
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("{0}")]
    Read(#[from] RecordError),
    /// The bag lacks what replay needs, or holds something it cannot use.
    #[error("{path}: {reason}")]
    Bag { path: PathBuf, reason: String },
}

/// The topics of a recording, by role.
#[derive(Debug, Clone, Default, Serialize)]
pub struct TopicRoles {
    pub foot_left: String,
    pub foot_right: String,
    pub cmd_vel: String,
    pub clock: String,
    pub joint_trajectory: String,
    pub state: String,
    pub zmp: String,
    pub diagnostics: String,
    /// Topics of later recordings (absent from older bags: then neither fed nor compared).
    pub wrench_left: Option<String>,
    pub wrench_right: Option<String>,
    pub joint_states: Option<String>,
    pub imu: Option<String>,
    pub tf: Option<String>,
    pub odom: Option<String>,
    pub markers: Option<String>,
}

impl TopicRoles {
    fn from_metadata(map: &BTreeMap<String, String>) -> TopicRoles {
        let get = |role: &str, default: &str| {
            map.get(&format!("{RECORD_TOPIC_PREFIX}{role}"))
                .cloned()
                .unwrap_or_else(|| default.to_string())
        };
        let opt = |role: &str| map.get(&format!("{RECORD_TOPIC_PREFIX}{role}")).cloned();
        // Bags written before the roles were recorded: the default names of a node called
        // pta_walker in the root namespace.
        TopicRoles {
            foot_left: get("foot_left", "/foot_pressure/left"),
            foot_right: get("foot_right", "/foot_pressure/right"),
            cmd_vel: get("cmd_vel", "/cmd_vel"),
            clock: get("clock", "/clock"),
            joint_trajectory: get("joint_trajectory", "/joint_trajectory"),
            state: get("state", "/pta_walker/state"),
            zmp: get("zmp", "/pta_walker/zmp"),
            diagnostics: get("diagnostics", "/diagnostics"),
            wrench_left: opt("wrench_left"),
            wrench_right: opt("wrench_right"),
            joint_states: opt("joint_states"),
            imu: opt("imu"),
            tf: opt("tf"),
            odom: opt("odom"),
            markers: opt("markers"),
        }
    }
}

/// What the `pta_walker` Metadata record of a bag says about the recording node.
#[derive(Debug, Clone)]
pub struct RecordedSetup {
    /// Fully qualified node name.
    pub node: String,
    pub params: Params,
    pub model: Arc<RobotModel>,
    pub topics: TopicRoles,
    pub use_sim_time: bool,
    /// Where the node had its URDF from.
    pub urdf_source: String,
}

impl RecordedSetup {
    /// Rebuilds the parameters and the robot model from the `pta_walker` record.
    pub fn from_metadata(
        map: &BTreeMap<String, String>,
        bag: &Path,
    ) -> Result<RecordedSetup, ReplayError> {
        let err = |reason: String| ReplayError::Bag {
            path: bag.to_path_buf(),
            reason,
        };
        let format = map.get("format").map(String::as_str).unwrap_or("");
        if format != "1" {
            return Err(err(format!(
                "metadata record {RECORD_METADATA}: format {format:?}, this version reads format \"1\""
            )));
        }
        let node = map
            .get("node")
            .cloned()
            .ok_or_else(|| err(format!("metadata record {RECORD_METADATA} has no `node`")))?;
        let yaml = map.get("parameters").ok_or_else(|| {
            err(format!(
                "metadata record {RECORD_METADATA} has no `parameters`"
            ))
        })?;
        let origin = format!("{} (metadata {RECORD_METADATA}.parameters)", bag.display());
        let entries = parse_params_yaml(yaml, &origin)
            .map_err(|e| err(format!("recorded parameters: {e}")))?
            .for_node(&node);
        if entries.is_empty() {
            return Err(err(format!(
                "recorded parameters have no section for {node}"
            )));
        }
        let mut params = crate::bridge::params::bundled()
            .map_err(|e| err(format!("bundled parameters: {e}")))?;
        crate::bridge::params::apply_all(&mut params, &entries, &origin)
            .map_err(|e| err(format!("recorded parameters: {e}")))?;
        let urdf_source = map.get("urdf_source").cloned().unwrap_or_default();
        let model = match map.get("urdf") {
            Some(text) => {
                let name = format!("{} (metadata {RECORD_METADATA}.urdf)", bag.display());
                RobotModel::from_urdf_str(text, &name, &params)
            }
            // Recorded without the URDF text (it could not be read then): try the file.
            None => crate::bridge::load_model(&params),
        }
        .map_err(|e| err(format!("robot model: {e}")))?;
        Ok(RecordedSetup {
            node,
            params,
            model: Arc::new(model),
            topics: TopicRoles::from_metadata(map),
            use_sim_time: map.get("use_sim_time").is_some_and(|v| v == "true"),
            urdf_source,
        })
    }

    /// The node's parameter set as the controller sees it.
    fn param_values(&self) -> BTreeMap<String, ParamValue> {
        DESCRIPTORS
            .iter()
            .filter_map(|d| {
                Some((
                    d.name.to_string(),
                    crate::bridge::params::get(&self.params, d.name)?,
                ))
            })
            .collect()
    }
}

/// One output that differs.
#[derive(Debug, Clone, Serialize)]
pub struct Mismatch {
    /// Index of the tick among the recorded ones (0 = first).
    pub tick: u64,
    /// The tick's time (ROS time, ns).
    pub tick_ns: i64,
    /// Seconds since the first recorded tick.
    pub t: f64,
    pub topic: String,
    /// The first differing field, e.g. `points[3].positions[7]`.
    pub field: String,
    pub recorded: String,
    pub replayed: String,
}

/// A log line of the replayed controller.
#[derive(Debug, Clone, Serialize)]
pub struct LogLine {
    pub tick: u64,
    pub t: f64,
    pub level: String,
    pub text: String,
}

/// What [`replay`] found.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayReport {
    pub bag: PathBuf,
    pub complete: bool,
    /// The bag was completed by `record::recover` after its recorder was killed.
    pub recovered: bool,
    /// `complete`, or where and why the file ends early.
    pub end: String,
    pub node: String,
    pub robot: String,
    /// Ticks in the bag (`joint_trajectory` messages read).
    pub ticks_in_bag: u64,
    pub ticks_compared: u64,
    /// The last tick of a truncated bag, not compared.
    pub ticks_skipped: u64,
    /// Messages compared per topic.
    pub compared: BTreeMap<String, u64>,
    pub mismatched_messages: u64,
    pub mismatched_ticks: u64,
    /// The first mismatches (at most [`ReplayOptions::max_listed`]).
    pub mismatches: Vec<Mismatch>,
    pub parameter_changes: u64,
    pub first_tick_ns: Option<i64>,
    pub last_tick_ns: Option<i64>,
    /// Things in the bag that do not fit a recording of the node (messages outside ticks, ...).
    pub anomalies: Vec<String>,
    /// Messages the recorder could not write (from the last `/diagnostics`), if recorded:
    /// with any, replay cannot be exact.
    pub recorder_dropped: Option<u64>,
    pub log: Vec<LogLine>,
}

impl ReplayReport {
    /// Every compared output equal, and at least one tick compared.
    pub fn ok(&self) -> bool {
        self.mismatched_messages == 0 && self.ticks_compared > 0
    }

    /// The human summary `pta_walker replay` prints.
    pub fn summary(&self) -> String {
        let mut s = format!("replay of {}\n", self.bag.display());
        s += &format!("  bag: {}\n", self.end);
        if self.recovered {
            s += "  (recovered after its recorder was killed; its last tick, possibly incomplete, was not compared)\n";
        }
        if !self.complete {
            s += "  (read with the streaming reader up to the last complete chunk";
            if self.ticks_skipped > 0 {
                s += "; its last tick, possibly incomplete, was not compared";
            }
            s += ")\n";
        }
        s += &format!("  node {}, robot '{}'\n", self.node, self.robot);
        if let (Some(a), Some(b)) = (self.first_tick_ns, self.last_tick_ns) {
            s += &format!(
                "  {} ticks over {:.3} s, {} parameter change(s) applied\n",
                self.ticks_in_bag,
                (b - a) as f64 * 1e-9,
                self.parameter_changes
            );
        }
        let compared: Vec<String> = self
            .compared
            .iter()
            .map(|(t, n)| format!("{n} {t}"))
            .collect();
        s += &format!(
            "  compared {} ticks: {}\n",
            self.ticks_compared,
            compared.join(", ")
        );
        if let Some(d) = self.recorder_dropped.filter(|d| *d > 0) {
            s += &format!(
                "  WARNING: the recorder dropped {d} message(s): the bag is not a complete record\n"
            );
        }
        for a in self.anomalies.iter().take(10) {
            s += &format!("  anomaly: {a}\n");
        }
        if self.anomalies.len() > 10 {
            s += &format!("  ... {} more anomalies\n", self.anomalies.len() - 10);
        }
        if self.mismatched_messages == 0 {
            if self.ticks_compared == 0 {
                s += "  FAILED: no tick to compare\n";
            } else {
                s += "  OK: every output reproduced bit for bit\n";
            }
        } else {
            s += &format!(
                "  FAILED: {} mismatched message(s) in {} tick(s)\n",
                self.mismatched_messages, self.mismatched_ticks
            );
            for m in &self.mismatches {
                s += &format!(
                    "    tick {} (t = {:.3} s, stamp {}): {} field {}: recorded {}, replayed {}\n",
                    m.tick, m.t, m.tick_ns, m.topic, m.field, m.recorded, m.replayed
                );
            }
            if self.mismatched_messages > self.mismatches.len() as u64 {
                s += &format!(
                    "    ... {} more\n",
                    self.mismatched_messages - self.mismatches.len() as u64
                );
            }
        }
        s
    }
}

/// Options of [`replay`].
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// How many mismatches to list.
    pub max_listed: usize,
    /// Keep the controller's log lines in the report.
    pub keep_log: bool,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions {
            max_listed: 10,
            keep_log: false,
        }
    }
}

// ---------------------------------------------------------------- field comparison

/// The first difference between two messages.
#[derive(Default)]
struct Diff {
    first: Option<(String, String, String)>,
}

fn same_f64(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

impl Diff {
    fn note(&mut self, path: impl FnOnce() -> String, rec: String, rep: String) {
        if self.first.is_none() {
            self.first = Some((path(), rec, rep));
        }
    }
    fn f64(&mut self, path: &str, rec: f64, rep: f64) {
        if !same_f64(rec, rep) {
            self.note(|| path.to_string(), format!("{rec:?}"), format!("{rep:?}"));
        }
    }
    fn eq<T: PartialEq + std::fmt::Debug>(&mut self, path: &str, rec: &T, rep: &T) {
        if rec != rep {
            self.note(|| path.to_string(), format!("{rec:?}"), format!("{rep:?}"));
        }
    }
    fn f64s(&mut self, path: &str, rec: &[f64], rep: &[f64]) {
        if rec.len() != rep.len() {
            self.note(
                || format!("{path}.len"),
                rec.len().to_string(),
                rep.len().to_string(),
            );
            return;
        }
        for (i, (a, b)) in rec.iter().zip(rep).enumerate() {
            if !same_f64(*a, *b) {
                self.note(
                    || format!("{path}[{i}]"),
                    format!("{a:?}"),
                    format!("{b:?}"),
                );
                return;
            }
        }
    }
    fn point(&mut self, path: &str, rec: [f64; 3], rep: [f64; 3]) {
        for (axis, (a, b)) in ["x", "y", "z"].iter().zip(rec.iter().zip(rep.iter())) {
            self.f64(&format!("{path}.{axis}"), *a, *b);
        }
    }
    fn header(&mut self, rec: &crate::msgs::Header, rep: &crate::msgs::Header) {
        self.eq("header.stamp", &rec.stamp, &rep.stamp);
        self.eq("header.frame_id", &rec.frame_id, &rep.frame_id);
    }
}

fn xyz(p: &crate::msgs::Point) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn diff_trajectory(rec: &JointTrajectory, rep: &JointTrajectory) -> Diff {
    let mut d = Diff::default();
    d.header(&rec.header, &rep.header);
    d.eq("joint_names", &rec.joint_names, &rep.joint_names);
    if rec.points.len() != rep.points.len() {
        d.note(
            || "points.len".into(),
            rec.points.len().to_string(),
            rep.points.len().to_string(),
        );
    }
    for (i, (a, b)) in rec.points.iter().zip(&rep.points).enumerate() {
        d.f64s(
            &format!("points[{i}].positions"),
            &a.positions,
            &b.positions,
        );
        d.f64s(
            &format!("points[{i}].velocities"),
            &a.velocities,
            &b.velocities,
        );
        d.f64s(
            &format!("points[{i}].accelerations"),
            &a.accelerations,
            &b.accelerations,
        );
        d.f64s(&format!("points[{i}].effort"), &a.effort, &b.effort);
        d.eq(
            &format!("points[{i}].time_from_start"),
            &a.time_from_start,
            &b.time_from_start,
        );
        if d.first.is_some() {
            break;
        }
    }
    d
}

fn diff_state(rec: &WalkState, rep: &WalkState) -> Diff {
    let mut d = Diff::default();
    d.header(&rec.header, &rep.header);
    d.eq("phase", &rec.phase, &rep.phase);
    d.eq("phase_name", &rec.phase_name, &rep.phase_name);
    d.eq("support", &rec.support, &rep.support);
    d.eq("step_index", &rec.step_index, &rep.step_index);
    d.f64("time_in_phase", rec.time_in_phase, rep.time_in_phase);
    d.f64("phase_duration", rec.phase_duration, rep.phase_duration);
    d.eq("sensors_live", &rec.sensors_live, &rep.sensors_live);
    d.eq("swing_contact", &rec.swing_contact, &rep.swing_contact);
    d.point(
        "zmp_measured",
        xyz(&rec.zmp_measured),
        xyz(&rep.zmp_measured),
    );
    d.point("zmp_model", xyz(&rec.zmp_model), xyz(&rep.zmp_model));
    d.f64(
        "stability_margin",
        rec.stability_margin,
        rep.stability_margin,
    );
    d.f64("model_margin", rec.model_margin, rep.model_margin);
    d.point("hip_target", xyz(&rec.hip_target), xyz(&rep.hip_target));
    d.point(
        "left_foot_target",
        xyz(&rec.left_foot_target),
        xyz(&rep.left_foot_target),
    );
    d.point(
        "right_foot_target",
        xyz(&rec.right_foot_target),
        xyz(&rep.right_foot_target),
    );
    let v = |v: &crate::msgs::Vector3| [v.x, v.y, v.z];
    d.point(
        "hip_feedback_offset",
        v(&rec.hip_feedback_offset),
        v(&rep.hip_feedback_offset),
    );
    d
}

fn diff_point_stamped(rec: &PointStamped, rep: &PointStamped) -> Diff {
    let mut d = Diff::default();
    d.header(&rec.header, &rep.header);
    d.point("point", xyz(&rec.point), xyz(&rep.point));
    d
}

// ---------------------------------------------------------------- the replay loop

/// The messages of one recorded tick.
#[derive(Default)]
struct Group {
    t: u64,
    /// Inputs with their arrival times (ns).
    left: Vec<(FootPressure, u64)>,
    right: Vec<(FootPressure, u64)>,
    cmd: Vec<(Twist, u64)>,
    wrench_left: Vec<(WrenchStamped, u64)>,
    wrench_right: Vec<(WrenchStamped, u64)>,
    joint_states: Vec<(JointState, u64)>,
    imu: Vec<(Imu, u64)>,
    trajectory: Option<Vec<u8>>,
    state: Option<Vec<u8>>,
    zmp: Option<Vec<u8>>,
    /// The later outputs, compared as bytes (the replayed message encoded as the node does).
    tf: Option<Vec<u8>>,
    odom: Option<Vec<u8>>,
    markers: Option<Vec<u8>>,
    /// Inputs that could not be decoded (counted as mismatches: the node decoded them).
    bad_inputs: Vec<String>,
}

impl Group {
    fn has_outputs(&self) -> bool {
        self.trajectory.is_some()
    }
    fn is_empty(&self) -> bool {
        self.left.is_empty()
            && self.right.is_empty()
            && self.cmd.is_empty()
            && self.wrench_left.is_empty()
            && self.wrench_right.is_empty()
            && self.joint_states.is_empty()
            && self.imu.is_empty()
            && self.trajectory.is_none()
            && self.bad_inputs.is_empty()
    }
}

struct Replayer {
    /// Inputs' MCAP publish time is their arrival (else their log time, the tick's).
    arrival_in_publish_time: bool,
    bag: PathBuf,
    opts: ReplayOptions,
    controller: WalkerController,
    log: CollectLog,
    period: std::time::Duration,
    values: BTreeMap<String, ParamValue>,
    pending_changes: Vec<(String, BTreeMap<String, String>)>,
    inputs: Inputs,
    topics: TopicRoles,
    report: ReplayReport,
    last_tick: Option<u64>,
}

/// The tick's inputs as the node's runtime gave them to the controller: the recorded samples
/// with their recorded arrival times.
fn feed<T: Clone>(slot: &mut Latest<T>, batch: Vec<(T, u64)>) {
    slot.new = batch.len();
    slot.total += batch.len() as u64;
    slot.batch.clear();
    slot.arrivals.clear();
    for (m, at) in batch {
        slot.batch.push(m);
        slot.arrivals.push(Time::from_nanos(at as i64));
    }
    if let Some(last) = slot.batch.last() {
        slot.msg = Some(last.clone());
        slot.received_at = slot.arrivals.last().copied();
    }
}

impl Replayer {
    fn apply_changes(&mut self) -> Result<(), ReplayError> {
        for (name, map) in std::mem::take(&mut self.pending_changes) {
            let mut changed = Vec::new();
            for (k, v) in &map {
                if k == "after_tick_ns" {
                    let expected = self.last_tick.map_or(0, |t| t as i64);
                    if v.parse::<i64>().ok() != Some(expected) {
                        self.report.anomalies.push(format!(
                            "{name}: after_tick_ns {v}, but it follows the tick at {expected} ns in the file"
                        ));
                    }
                    continue;
                }
                let origin = format!("{} (metadata {name}.{k})", self.bag.display());
                let value = parse_yaml_value(v, &origin).map_err(|e| ReplayError::Bag {
                    path: self.bag.clone(),
                    reason: format!("parameter change {name}: {e}"),
                })?;
                changed.push((k.clone(), value));
            }
            for (k, v) in &changed {
                self.values.insert(k.clone(), v.clone());
            }
            let all: ParamSet = self.values.clone().into_iter().collect();
            self.controller.parameters_changed(&changed, &all);
            self.report.parameter_changes += 1;
        }
        Ok(())
    }

    fn mismatch(&mut self, tick: u64, t_ns: u64, topic: &str, diff: Diff) -> bool {
        let Some((field, recorded, replayed)) = diff.first else {
            return false;
        };
        self.report.mismatched_messages += 1;
        if self.report.mismatches.len() < self.opts.max_listed {
            let first = self.report.first_tick_ns.unwrap_or(t_ns as i64);
            self.report.mismatches.push(Mismatch {
                tick,
                tick_ns: t_ns as i64,
                t: (t_ns as i64 - first) as f64 * 1e-9,
                topic: topic.to_string(),
                field,
                recorded,
                replayed,
            });
        }
        true
    }

    /// Compares one output; returns whether it differed.
    fn compare<M: for<'de> serde::Deserialize<'de>>(
        &mut self,
        tick: u64,
        t: u64,
        topic: String,
        recorded: Option<Vec<u8>>,
        replayed: Option<M>,
        diff: fn(&M, &M) -> Diff,
    ) -> bool {
        let mut d = Diff::default();
        match (recorded, replayed) {
            (None, None) => return false,
            (Some(bytes), Some(rep)) => match from_wire_bytes::<M>(&bytes) {
                Ok(rec) => d = diff(&rec, &rep),
                Err(e) => d.note(
                    || "(message)".into(),
                    format!("undecodable: {e}"),
                    "a message".into(),
                ),
            },
            (Some(_), None) => d.note(|| "(message)".into(), "a message".into(), "none".into()),
            (None, Some(_)) => d.note(|| "(message)".into(), "none".into(), "a message".into()),
        }
        *self.report.compared.entry(topic.clone()).or_default() += 1;
        self.mismatch(tick, t, &topic, d)
    }

    /// Compares one output as bytes: the replayed message encoded as the node's publisher
    /// encodes it against the recorded sample; returns whether they differed.
    fn compare_bytes<M: serde::Serialize>(
        &mut self,
        tick: u64,
        t: u64,
        topic: String,
        recorded: Option<Vec<u8>>,
        replayed: Option<&M>,
    ) -> bool {
        let mut d = Diff::default();
        let replayed = replayed.map(|m| to_wire_bytes(m).unwrap_or_default());
        match (recorded, replayed) {
            (None, None) => return false,
            (Some(a), Some(b)) => {
                if a != b {
                    let at = a.iter().zip(&b).position(|(x, y)| x != y);
                    let at = at.unwrap_or(a.len().min(b.len()));
                    d.note(
                        || format!("(bytes from {at})"),
                        format!("{} bytes", a.len()),
                        format!("{} bytes", b.len()),
                    );
                }
            }
            (Some(_), None) => d.note(|| "(message)".into(), "a message".into(), "none".into()),
            (None, Some(_)) => d.note(|| "(message)".into(), "none".into(), "a message".into()),
        }
        *self.report.compared.entry(topic.clone()).or_default() += 1;
        self.mismatch(tick, t, &topic, d)
    }

    fn run_tick(&mut self, g: Group, compare: bool) -> Result<(), ReplayError> {
        self.apply_changes()?;
        let tick = self.report.ticks_in_bag;
        self.report.ticks_in_bag += 1;
        let now = Time::from_nanos(g.t as i64);
        self.report.first_tick_ns.get_or_insert(g.t as i64);
        self.report.last_tick_ns = Some(g.t as i64);
        feed(&mut self.inputs.foot_left, g.left);
        feed(&mut self.inputs.foot_right, g.right);
        feed(&mut self.inputs.cmd_vel, g.cmd);
        feed(&mut self.inputs.wrench_left, g.wrench_left);
        feed(&mut self.inputs.wrench_right, g.wrench_right);
        feed(&mut self.inputs.joint_states, g.joint_states);
        feed(&mut self.inputs.imu, g.imu);
        let info = TickInfo {
            index: tick,
            now,
            period: self.period,
            missed: 0,
        };
        let out: Outputs = self.controller.tick(&info, &self.inputs);
        self.last_tick = Some(g.t);
        let first = self.report.first_tick_ns.unwrap_or(0);
        let t_rel = (g.t as i64 - first) as f64 * 1e-9;
        for (level, text) in self.log.take() {
            if self.opts.keep_log {
                self.report.log.push(LogLine {
                    tick,
                    t: t_rel,
                    level: format!("{level:?}").to_uppercase(),
                    text,
                });
            }
        }
        if !compare {
            self.report.ticks_skipped += 1;
            return Ok(());
        }
        self.report.ticks_compared += 1;
        let mut bad = false;
        for what in g.bad_inputs {
            let mut d = Diff::default();
            d.note(|| "(input)".into(), what, "".into());
            bad |= self.mismatch(tick, g.t, "input", d);
        }
        let topics = self.topics.clone();
        bad |= self.compare(
            tick,
            g.t,
            topics.joint_trajectory,
            g.trajectory,
            out.trajectory,
            diff_trajectory,
        );
        bad |= self.compare(tick, g.t, topics.state, g.state, out.state, diff_state);
        bad |= self.compare(tick, g.t, topics.zmp, g.zmp, out.zmp, diff_point_stamped);
        if let Some(topic) = topics.tf {
            bad |= self.compare_bytes(tick, g.t, topic, g.tf, out.tf.as_ref());
        }
        if let Some(topic) = topics.odom {
            bad |= self.compare_bytes(tick, g.t, topic, g.odom, out.odom.as_ref());
        }
        if let Some(topic) = topics.markers {
            bad |= self.compare_bytes(tick, g.t, topic, g.markers, out.markers.as_ref());
        }
        if bad {
            self.report.mismatched_ticks += 1;
        }
        Ok(())
    }
}

fn decode_input<M: for<'de> serde::Deserialize<'de>>(
    bytes: &[u8],
    topic: &str,
    t: u64,
    arrived: u64,
    out: &mut Vec<(M, u64)>,
    bad: &mut Vec<String>,
) {
    match from_wire_bytes::<M>(bytes) {
        Ok(m) => out.push((m, arrived)),
        Err(e) => bad.push(format!("{topic} at {t} ns: undecodable: {e}")),
    }
}

/// Runs the tick of a complete group (and empties it).
fn finish_group(r: &mut Replayer, group: &mut Group) -> Result<(), ReplayError> {
    let g = std::mem::take(group);
    if g.has_outputs() {
        r.run_tick(g, true)
    } else {
        if !g.is_empty() {
            r.report.anomalies.push(format!(
                "inputs logged at {} ns with no tick output: not fed",
                g.t
            ));
        }
        Ok(())
    }
}

/// Replays the bag at `path` (a bag directory or its `.mcap` file).
pub fn replay(path: &Path, opts: &ReplayOptions) -> Result<ReplayReport, ReplayError> {
    let mut stream = BagStream::open(path)?;
    let bag = path.to_path_buf();
    let mut rp: Option<Replayer> = None;
    let mut group = Group::default();
    let mut recorder_dropped = None;
    let mut early_changes = Vec::new();
    let mut recovered = false;
    let bag_err = |reason: String| ReplayError::Bag {
        path: bag.clone(),
        reason,
    };
    while let Some(rec) = stream.next_record()? {
        match rec {
            BagRecord::Channel { .. } => {}
            BagRecord::Metadata { name, map } => {
                if name == RECORD_METADATA {
                    if rp.is_some() {
                        return Err(bag_err(format!("two {RECORD_METADATA} metadata records")));
                    }
                    let setup = RecordedSetup::from_metadata(&map, &bag)?;
                    let log = CollectLog::new(setup.node.clone());
                    let controller = WalkerController::new(
                        setup.model.clone(),
                        setup.params.clone(),
                        log.clone(),
                        &setup.node,
                    )
                    .map_err(|e| bag_err(format!("recorded parameters: {e}")))?;
                    let values = setup.param_values();
                    // Bags recorded before arrival times: inputs arrived at their tick.
                    let arrival_in_publish_time =
                        match map.get(RECORD_INPUT_ARRIVAL).map(String::as_str) {
                            None => false,
                            Some("publish_time") => true,
                            Some(other) => {
                                return Err(bag_err(format!(
                                    "metadata record {RECORD_METADATA}: {RECORD_INPUT_ARRIVAL} = {other:?}, this version reads \"publish_time\""
                                )))
                            }
                        };
                    rp = Some(Replayer {
                        arrival_in_publish_time,
                        bag: bag.clone(),
                        opts: opts.clone(),
                        controller,
                        log,
                        period: std::time::Duration::from_secs_f64(setup.params.control_period()),
                        values,
                        pending_changes: std::mem::take(&mut early_changes),
                        inputs: Inputs::default(),
                        topics: setup.topics.clone(),
                        report: ReplayReport {
                            bag: bag.clone(),
                            complete: false,
                            recovered: false,
                            end: String::new(),
                            node: setup.node.clone(),
                            robot: setup.model.name.clone(),
                            ticks_in_bag: 0,
                            ticks_compared: 0,
                            ticks_skipped: 0,
                            compared: BTreeMap::new(),
                            mismatched_messages: 0,
                            mismatched_ticks: 0,
                            mismatches: Vec::new(),
                            parameter_changes: 0,
                            first_tick_ns: None,
                            last_tick_ns: None,
                            anomalies: Vec::new(),
                            recorder_dropped: None,
                            log: Vec::new(),
                        },
                        last_tick: None,
                    });
                } else if name == RECOVERED_METADATA {
                    recovered = true;
                } else if name.starts_with(RECORD_PARAM_CHANGE) {
                    match rp.as_mut() {
                        Some(r) => {
                            // Applied after the tick just read, before the next one.
                            finish_group(r, &mut group)?;
                            r.pending_changes.push((name, map));
                        }
                        None => early_changes.push((name, map)),
                    }
                }
            }
            BagRecord::Message {
                topic,
                log_time,
                publish_time,
                data,
                ..
            } => {
                let Some(r) = rp.as_mut() else {
                    return Err(bag_err(format!(
                        "a message ({topic}) before the {RECORD_METADATA} metadata record: \
                         not a bag recorded by pta_walker (record with `pta_walker --record DIR`)"
                    )));
                };
                let topic = &*topic;
                let tp = &r.topics;
                let is = |o: &Option<String>| o.as_deref() == Some(topic);
                let is_input = topic == tp.foot_left
                    || topic == tp.foot_right
                    || topic == tp.cmd_vel
                    || is(&tp.wrench_left)
                    || is(&tp.wrench_right)
                    || is(&tp.joint_states)
                    || is(&tp.imu);
                let is_output = topic == tp.joint_trajectory
                    || topic == tp.state
                    || topic == tp.zmp
                    || is(&tp.tf)
                    || is(&tp.odom)
                    || is(&tp.markers);
                if topic == tp.diagnostics {
                    if let Ok(d) = from_wire_bytes::<crate::msgs::DiagnosticArray>(&data) {
                        for s in d.status.iter().filter(|s| s.name.ends_with(": recording")) {
                            let get = |k: &str| {
                                s.values
                                    .iter()
                                    .find(|kv| kv.key == k)
                                    .and_then(|kv| kv.value.parse::<u64>().ok())
                                    .unwrap_or(0)
                            };
                            recorder_dropped =
                                Some(get("dropped_queue_full") + get("dropped_after_error"));
                        }
                    }
                    continue;
                }
                if !is_input && !is_output {
                    continue; // /clock, other topics
                }
                let starts_tick = topic == tp.joint_trajectory;
                // A new tick begins with its inputs, or with its trajectory if it had none.
                let new_group = !group.is_empty()
                    && (group.t != log_time
                        || (starts_tick && group.has_outputs())
                        || (is_input && group.has_outputs()));
                if new_group {
                    finish_group(r, &mut group)?;
                }
                if group.is_empty() {
                    group.t = log_time;
                }
                let tp = r.topics.clone();
                let is = |o: &Option<String>| o.as_deref() == Some(topic);
                let arrived = if r.arrival_in_publish_time {
                    publish_time
                } else {
                    log_time
                };
                if is(&tp.wrench_left) {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        arrived,
                        &mut group.wrench_left,
                        &mut group.bad_inputs,
                    );
                } else if is(&tp.wrench_right) {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        arrived,
                        &mut group.wrench_right,
                        &mut group.bad_inputs,
                    );
                } else if is(&tp.joint_states) {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        arrived,
                        &mut group.joint_states,
                        &mut group.bad_inputs,
                    );
                } else if is(&tp.imu) {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        arrived,
                        &mut group.imu,
                        &mut group.bad_inputs,
                    );
                } else if topic == tp.foot_left {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        if r.arrival_in_publish_time {
                            publish_time
                        } else {
                            log_time
                        },
                        &mut group.left,
                        &mut group.bad_inputs,
                    );
                } else if topic == tp.foot_right {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        if r.arrival_in_publish_time {
                            publish_time
                        } else {
                            log_time
                        },
                        &mut group.right,
                        &mut group.bad_inputs,
                    );
                } else if topic == tp.cmd_vel {
                    decode_input(
                        &data,
                        topic,
                        log_time,
                        if r.arrival_in_publish_time {
                            publish_time
                        } else {
                            log_time
                        },
                        &mut group.cmd,
                        &mut group.bad_inputs,
                    );
                } else if starts_tick {
                    group.trajectory = Some(data);
                } else if !group.has_outputs() {
                    r.report.anomalies.push(format!(
                        "{topic} at {log_time} ns without a joint_trajectory at that time: not compared"
                    ));
                } else if topic == tp.state {
                    if group.state.replace(data).is_some() {
                        r.report
                            .anomalies
                            .push(format!("two {topic} messages at {log_time} ns"));
                    }
                } else if is(&tp.tf) || is(&tp.odom) || is(&tp.markers) {
                    let slot = if is(&tp.tf) {
                        &mut group.tf
                    } else if is(&tp.odom) {
                        &mut group.odom
                    } else {
                        &mut group.markers
                    };
                    if slot.replace(data).is_some() {
                        r.report
                            .anomalies
                            .push(format!("two {topic} messages at {log_time} ns"));
                    }
                } else if group.zmp.replace(data).is_some() {
                    r.report
                        .anomalies
                        .push(format!("two {topic} messages at {log_time} ns"));
                }
            }
        }
    }
    let end = stream.end().clone();
    let Some(mut r) = rp else {
        return Err(bag_err(format!(
            "no {RECORD_METADATA} metadata record ({}): not a bag recorded by pta_walker",
            end.describe()
        )));
    };
    let complete = end == StreamEnd::Complete;
    if group.has_outputs() {
        // In a truncated (or recovered) bag the last tick may have lost its last messages
        // with the chunk being written when the recorder stopped: fed, not compared.
        r.run_tick(group, complete && !recovered)?;
    } else if !group.is_empty() && complete {
        r.report.anomalies.push(format!(
            "inputs logged at {} ns after the last tick",
            group.t
        ));
    }
    if stream.undeclared_messages() > 0 {
        r.report.anomalies.push(format!(
            "{} message(s) on undeclared channels skipped",
            stream.undeclared_messages()
        ));
    }
    r.report.complete = complete;
    r.report.recovered = recovered;
    r.report.end = end.describe();
    r.report.recorder_dropped = recorder_dropped;
    Ok(r.report)
}
