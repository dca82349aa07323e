//! The fixed-rate control loop around a [`Controller`]: it owns the node's topics (design.md
//! §5), drains the inputs each tick, calls the controller with the tick's time, publishes what
//! it returns, feeds parameter changes to it, publishes `/diagnostics` once a second, and stops
//! cleanly on SIGINT/SIGTERM.
//!
//! The controller never sees DDS, clocks or threads: `tick(now, inputs)` in, messages out.
//! The walking core plugs in here by implementing [`Controller`].

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::clock::{Ticker, TimeSource, Wait, WindowStats};
use super::error::NodeError;
use super::input_wake::InputWake;
use super::name_watch::NameWatch;
use super::node::{RosNode, TopicPublisher, TopicSubscription};
use super::qos;
use crate::bridge::param_table::ParamSpec;
use crate::bridge::{Controller, Inputs, Latest, TickInfo};
use crate::msgs::RosMessage;
use crate::msgs::{
    to_wire_bytes, Clock, DiagnosticArray, DiagnosticStatus, FootPressure, Header, Imu, JointState,
    JointTrajectory, KeyValue, MarkerArray, Odometry, PointStamped, StringMsg, TFMessage, Time,
    Twist, WalkState, WrenchStamped,
};
use ros_args::ParamValue;
use rosbag2_mcap::{BagWriter, RecordError, Recorder, RecorderStats, TopicId, TopicSpec};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// SIGINT, SIGTERM, SIGHUP (the terminal went away) and SIGQUIT. The first one asks the loop
/// to stop, which ends the node cleanly (summary line, a finished bag); a second of any of
/// them ends the process at once (exit status 1).
///
/// Why signal-hook's flags and not tokio's signal support on the `ros-executor` runtime: the
/// handler only stores to atomics (async-signal-safe, nothing to go wrong in signal context),
/// and the control thread that must stop reads the flag once a tick anyway. With tokio the
/// stop would be delivered by a task on the executor thread, so it would depend on that
/// runtime running and not being stuck (e.g. behind a DDS call), and would need a channel to
/// the control thread and a second-signal escape hatch outside the runtime; it would also add
/// tokio's signal driver (and its `signal`/`net` features) for nothing else.
#[derive(Debug, Clone)]
pub struct Shutdown {
    signal: Arc<AtomicUsize>,
    flag: Arc<AtomicBool>,
}

impl Shutdown {
    /// The signals that stop the node.
    pub const SIGNALS: [(i32, &'static str); 4] = [
        (signal_hook::consts::SIGINT, "SIGINT"),
        (signal_hook::consts::SIGTERM, "SIGTERM"),
        (signal_hook::consts::SIGHUP, "SIGHUP"),
        (signal_hook::consts::SIGQUIT, "SIGQUIT"),
    ];

    pub fn install() -> std::io::Result<Self> {
        let s = Shutdown {
            signal: Arc::new(AtomicUsize::new(0)),
            flag: Arc::new(AtomicBool::new(false)),
        };
        for (sig, _) in Self::SIGNALS {
            // Order matters: the conditional exit sees the flag before this signal sets it.
            signal_hook::flag::register_conditional_shutdown(sig, 1, Arc::clone(&s.flag))?;
            signal_hook::flag::register(sig, Arc::clone(&s.flag))?;
            signal_hook::flag::register_usize(sig, Arc::clone(&s.signal), sig as usize)?;
        }
        Ok(s)
    }

    /// A handle that no signal sets (tests, embedding).
    pub fn manual() -> Self {
        Shutdown {
            signal: Arc::new(AtomicUsize::new(0)),
            flag: Arc::new(AtomicBool::new(false)),
        }
    }

    pub fn request(&self) {
        self.flag.store(true, Ordering::SeqCst);
    }

    pub fn requested(&self) -> bool {
        self.flag.load(Ordering::SeqCst)
    }

    /// The signal's name (`SIGINT`, `SIGTERM`, `SIGHUP`, `SIGQUIT`), or `request` for a
    /// manual stop.
    pub fn reason(&self) -> &'static str {
        let got = self.signal.load(Ordering::SeqCst);
        Self::SIGNALS
            .iter()
            .find(|(sig, _)| *sig as usize == got)
            .map_or("request", |(_, name)| name)
    }
}

/// Topic names and loop settings.
#[derive(Debug, Clone)]
pub struct RuntimeConfig {
    /// The parameter holding the control rate in Hz (double; an integer is accepted too).
    pub rate_param: String,
    pub diagnostics_period: Duration,
    pub hardware_id: String,
    /// Most samples taken from one input per tick.
    pub max_samples_per_tick: usize,
    /// On sim time, how long (wall time) a tick may wait for the foot pressure stamped at the
    /// tick's time, once pressure is arriving: a simulator that publishes the sensors of an
    /// instant before advancing `/clock` to it then gets a deterministic lockstep even when DDS
    /// delivers the clock first.
    pub sim_input_wait: Duration,
    /// On sim time, how long the first tick waits for the soles' first samples (once). Longer
    /// than `sim_input_wait`: while DDS is still matching the simulator's writers the first
    /// sample can be lost, and a simulator re-publishing the instant (ours after 0.2 s) needs
    /// that long to get it through.
    pub sim_first_input_wait: Duration,
    /// The sole forces come as WrenchStamped on `foot_wrench/left|right` (else FootPressure on
    /// `foot_pressure/left|right`).
    pub wrench_input: bool,
    /// Publish `/tf` and `odom` (the legged odometry).
    pub odometry: bool,
    /// Publish `~/markers`.
    pub markers: bool,
    /// The URDF to publish on `robot_description` (latched), if any.
    pub robot_description: Option<String>,
}

impl Default for RuntimeConfig {
    fn default() -> Self {
        RuntimeConfig {
            rate_param: "control.rate_hz".to_string(),
            diagnostics_period: Duration::from_secs(1),
            hardware_id: String::new(),
            max_samples_per_tick: 100,
            sim_input_wait: Duration::from_millis(50),
            sim_first_input_wait: Duration::from_millis(500),
            wrench_input: false,
            odometry: true,
            markers: true,
            robot_description: None,
        }
    }
}

impl RuntimeConfig {
    /// The loop's own parameters, to declare with the controller's.
    pub fn param_specs(&self) -> Vec<ParamSpec> {
        vec![ParamSpec::new(
            &self.rate_param,
            ParamValue::Double(200.0),
            "Control ticks per second; each tick publishes one JointTrajectory window.",
        )
        .double_range(10.0, 1000.0, 0.0)]
    }
}

/// What [`Runtime::run`] did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub reason: &'static str,
    pub ticks: u64,
    pub missed: u64,
    pub overruns: u64,
    pub max_lateness: Duration,
    /// Other nodes with this node's name seen in the graph (each appearance counts).
    pub duplicate_names: u64,
}

/// The node's topics and the loop.
pub struct Runtime {
    node: RosNode,
    cfg: RuntimeConfig,
    trajectory: TopicPublisher<JointTrajectory>,
    state: TopicPublisher<WalkState>,
    zmp: TopicPublisher<PointStamped>,
    diagnostics: TopicPublisher<DiagnosticArray>,
    tf: Option<TopicPublisher<TFMessage>>,
    odom: Option<TopicPublisher<Odometry>>,
    markers: Option<TopicPublisher<MarkerArray>>,
    /// Kept alive: its one latched sample is what late subscribers get.
    robot_description: Option<(TopicPublisher<StringMsg>, StringMsg)>,
    description_recorded: bool,
    /// FootPressure or WrenchStamped per sole, as `RuntimeConfig::wrench_input` says.
    foot_left: Option<TopicSubscription<FootPressure>>,
    foot_right: Option<TopicSubscription<FootPressure>>,
    wrench_left: Option<TopicSubscription<WrenchStamped>>,
    wrench_right: Option<TopicSubscription<WrenchStamped>>,
    cmd_vel: TopicSubscription<Twist>,
    joint_states: TopicSubscription<JointState>,
    imu: TopicSubscription<Imu>,
    inputs: Inputs,
    ticker: Ticker,
    last_window: WindowStats,
    recording: Option<Recording>,
    last_tick: Option<Time>,
    /// Another node with this node's name in the graph (None: the reader could not be made).
    name_watch: Option<NameWatch>,
    /// Wakes the control thread when foot pressure arrives between ticks (wall time; None if
    /// the poll could not be made: then inputs wait for the next tick).
    wake: Option<InputWake>,
    /// Inputs were taken since the last tick: the next take adds to them.
    batch_open: bool,
    /// On sim time, the first tick also waits for the soles' first samples (see
    /// `sync_sim_inputs`).
    sim_first_wait: bool,
    /// Ticks run out of the fixed-rate cycle, on a sample that changed the contact state.
    event_ticks: u64,
    last_index: u64,
}

/// A rosbag2 recording of every input and output topic, written off the control thread.
///
/// Log times are node times: an input at the tick that took it, an output at the tick that
/// published it, a `/clock` sample at its own time. So a bag replays exactly: each tick's
/// inputs are the messages logged at its time.
pub struct Recording {
    recorder: Recorder,
    topics: RecordTopics,
    clock_buf: Vec<Time>,
    param_changes: u64,
    /// The recorder's error (full disk, ...) has been logged.
    error_logged: bool,
}

struct RecordTopics {
    foot_left: Option<TopicId>,
    foot_right: Option<TopicId>,
    wrench_left: Option<TopicId>,
    wrench_right: Option<TopicId>,
    joint_states: Option<TopicId>,
    imu: Option<TopicId>,
    cmd_vel: Option<TopicId>,
    clock: Option<TopicId>,
    trajectory: Option<TopicId>,
    state: Option<TopicId>,
    zmp: Option<TopicId>,
    diagnostics: Option<TopicId>,
    tf: Option<TopicId>,
    odom: Option<TopicId>,
    markers: Option<TopicId>,
    robot_description: Option<TopicId>,
}

/// The MCAP Metadata record with the node's parameters and robot at the start of a recording.
pub const RECORD_METADATA: &str = "pta_walker";
/// Prefix of the keys of the `pta_walker` Metadata record naming each recorded topic's role
/// (`topic.foot_left`, `topic.joint_trajectory`, ...).
pub const RECORD_TOPIC_PREFIX: &str = "topic.";
/// Key of the `pta_walker` Metadata record saying where an input's arrival time is: its
/// value `publish_time` means the MCAP publish time of every input message is the node time
/// it arrived (bags without the key: the tick's time, the log time).
pub const RECORD_INPUT_ARRIVAL: &str = "input_arrival";
/// Most samples taken from one input in one go; what is left is taken at the next tick.
const DRAIN_CAP: usize = 10_000;
/// Prefix of the Metadata records of accepted parameter changes (`pta_walker.parameters.N`).
pub const RECORD_PARAM_CHANGE: &str = "pta_walker.parameters.";

fn rate_of(v: Option<ParamValue>) -> f64 {
    match v {
        Some(ParamValue::Double(d)) if d > 0.0 => d,
        Some(ParamValue::Integer(i)) if i > 0 => i as f64,
        _ => 200.0,
    }
}

fn period_of(rate_hz: f64) -> Duration {
    Duration::from_secs_f64(1.0 / rate_hz.clamp(1e-3, 1e6))
}

impl Runtime {
    /// Creates the topics of design.md §5 on `node`.
    pub fn new(mut node: RosNode, cfg: RuntimeConfig) -> Result<Self, NodeError> {
        let trajectory = node.publisher("joint_trajectory", qos::JOINT_TRAJECTORY)?;
        let state = node.publisher("~/state", qos::STATE)?;
        let zmp = node.publisher("~/zmp", qos::ZMP)?;
        let diagnostics = node.publisher("/diagnostics", qos::DIAGNOSTICS)?;
        let tf = cfg
            .odometry
            .then(|| node.publisher("/tf", qos::TF))
            .transpose()?;
        let odom = cfg
            .odometry
            .then(|| node.publisher("odom", qos::ODOM))
            .transpose()?;
        let markers = cfg
            .markers
            .then(|| node.publisher("~/markers", qos::MARKERS))
            .transpose()?;
        let robot_description = match &cfg.robot_description {
            Some(urdf) => {
                let p: TopicPublisher<StringMsg> =
                    node.publisher("robot_description", qos::latched())?;
                let msg = StringMsg { data: urdf.clone() };
                p.publish(msg.clone());
                Some((p, msg))
            }
            None => None,
        };
        let (foot_left, foot_right, wrench_left, wrench_right) = if cfg.wrench_input {
            (
                None,
                None,
                Some(node.subscription("foot_wrench/left", qos::FOOT_WRENCH)?),
                Some(node.subscription("foot_wrench/right", qos::FOOT_WRENCH)?),
            )
        } else {
            (
                Some(node.subscription("foot_pressure/left", qos::FOOT_PRESSURE)?),
                Some(node.subscription("foot_pressure/right", qos::FOOT_PRESSURE)?),
                None,
                None,
            )
        };
        let cmd_vel = node.subscription("cmd_vel", qos::CMD_VEL)?;
        let joint_states = node.subscription("joint_states", qos::JOINT_STATES)?;
        let imu = node.subscription("imu", qos::IMU)?;
        let period = period_of(rate_of(node.param(&cfg.rate_param)));
        let name_watch = NameWatch::new(&node)
            .map_err(|e| {
                node.logger().warn(&format!(
                    "{e}: another node with this name in the graph will not be reported"
                ))
            })
            .ok();
        let source = if node.clock().use_sim_time() {
            TimeSource::Sim(node.clock().sim().clone())
        } else {
            TimeSource::Wall
        };
        let (mut foot_left, mut foot_right) = (foot_left, foot_right);
        let wake = InputWake::new()
            .and_then(|w| {
                for (i, sub) in [foot_left.as_mut(), foot_right.as_mut()]
                    .into_iter()
                    .enumerate()
                {
                    if let Some(sub) = sub {
                        sub.register(w.registry(), mio::Token(i))?;
                    }
                }
                Ok(w)
            })
            .map_err(|e| {
                node.logger().warn(&format!(
                    "{e}: foot pressure will wait for the next tick (no reaction between ticks)"
                ))
            })
            .ok();
        Ok(Runtime {
            ticker: Ticker::new(source, period),
            node,
            cfg,
            trajectory,
            state,
            zmp,
            diagnostics,
            tf,
            odom,
            markers,
            robot_description,
            description_recorded: false,
            foot_left,
            foot_right,
            wrench_left,
            wrench_right,
            cmd_vel,
            joint_states,
            imu,
            inputs: Inputs::default(),
            last_window: WindowStats::default(),
            recording: None,
            last_tick: None,
            name_watch,
            wake,
            batch_open: false,
            sim_first_wait: true,
            event_ticks: 0,
            last_index: 0,
        })
    }

    /// Starts recording every input and output topic into a new rosbag2 bag directory `dir`,
    /// with `metadata` (parameters, robot) as the `pta_walker` Metadata record.
    pub fn start_recording(
        &mut self,
        dir: &std::path::Path,
        metadata: BTreeMap<String, String>,
    ) -> Result<PathBuf, RecordError> {
        use rosbag2_mcap::{Durability, QosProfile as Q};
        let mut bag = BagWriter::create(dir, crate::msgs::bag_options())?;
        let reliable = |d: u32| Q::reliable(d).with_durability(Durability::Volatile);
        let mut roles: Vec<(&'static str, String)> = Vec::new();
        let mut add = |role: &'static str, topic: Option<&str>, ty: String, qos: Q| match topic {
            Some(t) => {
                roles.push((role, t.to_string()));
                bag.add_topic(TopicSpec::new(t, &ty, qos)).map(Some)
            }
            None => Ok(None),
        };
        let topic_of =
            |s: &Option<TopicSubscription<FootPressure>>| s.as_ref().map(|s| s.topic().to_string());
        let (fl, fr) = (topic_of(&self.foot_left), topic_of(&self.foot_right));
        let wl = self.wrench_left.as_ref().map(|s| s.topic().to_string());
        let wr = self.wrench_right.as_ref().map(|s| s.topic().to_string());
        let tf = self.tf.as_ref().map(|p| p.topic().to_string());
        let odom = self.odom.as_ref().map(|p| p.topic().to_string());
        let markers = self.markers.as_ref().map(|p| p.topic().to_string());
        let desc = self
            .robot_description
            .as_ref()
            .map(|(p, _)| p.topic().to_string());
        let latched = Q::reliable(1).with_durability(Durability::TransientLocal);
        let topics = RecordTopics {
            foot_left: add(
                "foot_left",
                fl.as_deref(),
                FootPressure::ros_type(),
                Q::best_effort(5),
            )?,
            foot_right: add(
                "foot_right",
                fr.as_deref(),
                FootPressure::ros_type(),
                Q::best_effort(5),
            )?,
            wrench_left: add(
                "wrench_left",
                wl.as_deref(),
                WrenchStamped::ros_type(),
                Q::best_effort(5),
            )?,
            wrench_right: add(
                "wrench_right",
                wr.as_deref(),
                WrenchStamped::ros_type(),
                Q::best_effort(5),
            )?,
            joint_states: add(
                "joint_states",
                Some(self.joint_states.topic()),
                JointState::ros_type(),
                Q::best_effort(10),
            )?,
            imu: add(
                "imu",
                Some(self.imu.topic()),
                Imu::ros_type(),
                Q::best_effort(10),
            )?,
            cmd_vel: add(
                "cmd_vel",
                Some(self.cmd_vel.topic()),
                Twist::ros_type(),
                reliable(10),
            )?,
            clock: add(
                "clock",
                Some("/clock"),
                Clock::ros_type(),
                Q::best_effort(1),
            )?,
            trajectory: add(
                "joint_trajectory",
                Some(self.trajectory.topic()),
                JointTrajectory::ros_type(),
                reliable(10),
            )?,
            state: add(
                "state",
                Some(self.state.topic()),
                WalkState::ros_type(),
                reliable(10),
            )?,
            zmp: add(
                "zmp",
                Some(self.zmp.topic()),
                PointStamped::ros_type(),
                reliable(10),
            )?,
            diagnostics: add(
                "diagnostics",
                Some("/diagnostics"),
                DiagnosticArray::ros_type(),
                reliable(10),
            )?,
            tf: add("tf", tf.as_deref(), TFMessage::ros_type(), reliable(100))?,
            odom: add("odom", odom.as_deref(), Odometry::ros_type(), reliable(10))?,
            markers: add(
                "markers",
                markers.as_deref(),
                MarkerArray::ros_type(),
                reliable(10),
            )?,
            robot_description: add(
                "robot_description",
                desc.as_deref(),
                StringMsg::ros_type(),
                latched,
            )?,
        };
        // Which recorded topic plays which part (names are resolved: namespaces and remaps).
        let mut metadata = metadata;
        for (role, topic) in roles {
            metadata.insert(format!("{RECORD_TOPIC_PREFIX}{role}"), topic);
        }
        metadata.insert(RECORD_INPUT_ARRIVAL.to_string(), "publish_time".to_string());
        bag.write_metadata(RECORD_METADATA, metadata)?;
        let path = bag.mcap_path().to_path_buf();
        let recorder = Recorder::spawn(bag, 8192)?;
        self.node.clock_log().enable();
        self.recording = Some(Recording {
            recorder,
            topics,
            clock_buf: Vec::with_capacity(64),
            param_changes: 0,
            error_logged: false,
        });
        Ok(path)
    }

    /// The recorder's counters, if recording.
    pub fn recording_stats(&self) -> Option<RecorderStats> {
        self.recording.as_ref().map(|r| r.recorder.stats())
    }

    /// Finishes the recording (summary, `metadata.yaml`); call on shutdown.
    pub fn finish_recording(&mut self) -> Option<Result<rosbag2_mcap::BagSummary, RecordError>> {
        self.recording.take().map(|r| r.recorder.finish())
    }

    fn record<M: serde::Serialize>(
        &self,
        pick: fn(&RecordTopics) -> Option<TopicId>,
        log: Time,
        publish: Time,
        msg: &M,
    ) {
        let Some(r) = &self.recording else { return };
        let Some(topic) = pick(&r.topics) else { return };
        if let Ok(bytes) = to_wire_bytes(msg) {
            let ns = |t: Time| u64::try_from(t.to_nanos()).unwrap_or(0);
            r.recorder.record(topic, ns(log), ns(publish), bytes);
        }
    }

    fn record_inputs(&mut self, now: Time) {
        if self.recording.is_none() {
            return;
        }
        let inputs = &self.inputs;
        for (i, m) in inputs.foot_left.batch.iter().enumerate() {
            self.record(|t| t.foot_left, now, inputs.foot_left.arrival(i, now), m);
        }
        for (i, m) in inputs.foot_right.batch.iter().enumerate() {
            self.record(|t| t.foot_right, now, inputs.foot_right.arrival(i, now), m);
        }
        for (i, m) in inputs.cmd_vel.batch.iter().enumerate() {
            self.record(|t| t.cmd_vel, now, inputs.cmd_vel.arrival(i, now), m);
        }
        for (i, m) in inputs.wrench_left.batch.iter().enumerate() {
            self.record(
                |t| t.wrench_left,
                now,
                inputs.wrench_left.arrival(i, now),
                m,
            );
        }
        for (i, m) in inputs.wrench_right.batch.iter().enumerate() {
            self.record(
                |t| t.wrench_right,
                now,
                inputs.wrench_right.arrival(i, now),
                m,
            );
        }
        for (i, m) in inputs.joint_states.batch.iter().enumerate() {
            self.record(
                |t| t.joint_states,
                now,
                inputs.joint_states.arrival(i, now),
                m,
            );
        }
        for (i, m) in inputs.imu.batch.iter().enumerate() {
            self.record(|t| t.imu, now, inputs.imu.arrival(i, now), m);
        }
        if !self.description_recorded {
            if let Some((_, m)) = &self.robot_description {
                self.record(|t| t.robot_description, now, now, m);
            }
            self.description_recorded = true;
        }
        let mut buf = match self.recording.as_mut() {
            Some(r) => std::mem::take(&mut r.clock_buf),
            None => return,
        };
        self.node.clock_log().take(&mut buf);
        for t in buf.drain(..) {
            self.record(|x| x.clock, t, t, &Clock { clock: t });
        }
        if let Some(r) = self.recording.as_mut() {
            r.clock_buf = buf;
        }
    }

    pub fn node(&self) -> &RosNode {
        &self.node
    }

    pub fn node_mut(&mut self) -> &mut RosNode {
        &mut self.node
    }

    /// Takes everything that has arrived; `fresh` starts this tick's batches, otherwise new
    /// samples are added to them. Of more than `max_samples_per_tick` the newest are kept and
    /// the rest counted as superseded: a flood never leaves the newest sample in the queue
    /// behind older ones, and each sample keeps its arrival time (see [`Latest`]).
    ///
    /// On system time `since_deadline` is how long ago the tick was due. A sample's age is
    /// measured against the system clock when it is taken (RustDDS stamps it on that clock)
    /// and carried over to the tick's time base, so a step of the system clock (NTP) between
    /// the node's start and now does not make every sample look old or new.
    ///
    /// Between ticks (`all` false) only the foot pressure is taken: the other inputs' batches
    /// are started (emptied, if `fresh`) but not filled, so a tick out of the cycle sees no
    /// new sample of them (nor records one twice) and the next tick takes what came since.
    fn take_inputs(&mut self, now: Time, since_deadline: Duration, fresh: bool, all: bool) {
        let max = self.cfg.max_samples_per_tick;
        let wall = matches!(self.ticker.source(), TimeSource::Wall);
        let since = i64::try_from(since_deadline.as_nanos()).unwrap_or(i64::MAX);
        #[allow(clippy::too_many_arguments)]
        fn take<T: 'static + Clone + serde::de::DeserializeOwned>(
            sub: &mut TopicSubscription<T>,
            slot: &mut Latest<T>,
            max: usize,
            now: Time,
            since_deadline: i64,
            wall: bool,
            fresh: bool,
            drain: bool,
        ) {
            if fresh {
                slot.batch.clear();
                slot.arrivals.clear();
            }
            if !drain {
                slot.new = slot.batch.len();
                return;
            }
            let mut got = Vec::new();
            sub.drain_arrivals(DRAIN_CAP, &mut got);
            slot.new = slot.batch.len();
            if got.is_empty() {
                return;
            }
            slot.total += got.len() as u64;
            let sys_now = Time::now_system().to_nanos();
            for (m, arrived) in got {
                let at = match arrived {
                    Some(a) if wall => {
                        // how long before the tick's deadline it came; 0 if after it
                        let before_tick = (sys_now - a.to_nanos()) - since_deadline;
                        Time::from_nanos(now.to_nanos() - before_tick.max(0))
                    }
                    _ => now,
                };
                slot.batch.push(m);
                slot.arrivals.push(at);
            }
            if slot.batch.len() > max {
                let extra = slot.batch.len() - max;
                slot.batch.drain(..extra);
                slot.arrivals.drain(..extra);
                slot.superseded += extra as u64;
            }
            slot.new = slot.batch.len();
            slot.msg = slot.batch.last().cloned();
            slot.received_at = slot.arrivals.last().copied();
        }
        if let Some(sub) = self.foot_left.as_mut() {
            take(
                sub,
                &mut self.inputs.foot_left,
                max,
                now,
                since,
                wall,
                fresh,
                true,
            );
        }
        if let Some(sub) = self.foot_right.as_mut() {
            take(
                sub,
                &mut self.inputs.foot_right,
                max,
                now,
                since,
                wall,
                fresh,
                true,
            );
        }
        if let Some(sub) = self.wrench_left.as_mut() {
            take(
                sub,
                &mut self.inputs.wrench_left,
                max,
                now,
                since,
                wall,
                fresh,
                all,
            );
        }
        if let Some(sub) = self.wrench_right.as_mut() {
            take(
                sub,
                &mut self.inputs.wrench_right,
                max,
                now,
                since,
                wall,
                fresh,
                all,
            );
        }
        take(
            &mut self.joint_states,
            &mut self.inputs.joint_states,
            max,
            now,
            since,
            wall,
            fresh,
            all,
        );
        take(
            &mut self.imu,
            &mut self.inputs.imu,
            max,
            now,
            since,
            wall,
            fresh,
            all,
        );
        take(
            &mut self.cmd_vel,
            &mut self.inputs.cmd_vel,
            max,
            now,
            since,
            wall,
            fresh,
            all,
        );
    }

    /// On sim time, waits (bounded) until both soles' newest pressure (or wrench) and the
    /// newest joint_states are stamped at `now` or later, if they are arriving at all.
    fn sync_sim_inputs(&mut self, now: Time) {
        if !matches!(self.ticker.source(), TimeSource::Sim(_)) || self.cfg.sim_input_wait.is_zero()
        {
            return;
        }
        // The soles', and joint_states and the IMU's too once they arrive: the odometry of a
        // tick then always uses the joints measured at that tick (a deterministic lockstep),
        // never the tick before's, and the fall prediction the IMU's.
        let behind = |l: Option<&Header>| l.is_some_and(|h| h.stamp.to_nanos() < now.to_nanos());
        // The first tick on sim time also waits for the soles' first samples: a simulator
        // that publishes them just before its first `/clock` would otherwise see that tick
        // run open loop whenever DDS delivers the clock first (once, bounded by the wait).
        let first = std::mem::take(&mut self.sim_first_wait);
        let wrench = self.cfg.wrench_input;
        let unseen = |i: &Inputs| {
            first
                && if wrench {
                    i.wrench_left.msg.is_none() || i.wrench_right.msg.is_none()
                } else {
                    i.foot_left.msg.is_none() || i.foot_right.msg.is_none()
                }
        };
        let waiting = |i: &Inputs| {
            unseen(i)
                || behind(i.foot_left.msg.as_ref().map(|m| &m.header))
                || behind(i.foot_right.msg.as_ref().map(|m| &m.header))
                || behind(i.wrench_left.msg.as_ref().map(|m| &m.header))
                || behind(i.wrench_right.msg.as_ref().map(|m| &m.header))
                || behind(i.joint_states.msg.as_ref().map(|m| &m.header))
                || behind(i.imu.msg.as_ref().map(|m| &m.header))
        };
        let wait = if unseen(&self.inputs) {
            self.cfg.sim_first_input_wait.max(self.cfg.sim_input_wait)
        } else {
            self.cfg.sim_input_wait
        };
        let deadline = Instant::now() + wait;
        while waiting(&self.inputs) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_micros(100));
            self.take_inputs(now, Duration::ZERO, false, true);
        }
    }

    fn apply_param_changes(&mut self, controller: &mut dyn Controller) {
        let changed = self.node.take_param_changes();
        if changed.is_empty() {
            return;
        }
        for (name, value) in &changed {
            if name == &self.cfg.rate_param {
                self.ticker
                    .set_period(period_of(rate_of(Some(value.clone()))));
            } else if name == "use_sim_time" {
                let on = matches!(value, ParamValue::Bool(true));
                self.node.clock().set_use_sim_time(on);
                if on {
                    self.sim_first_wait = true;
                    if let Err(e) = self.node.subscribe_clock() {
                        self.node
                            .logger()
                            .error(&format!("cannot use sim time: {e}"));
                    }
                    self.ticker
                        .set_source(TimeSource::Sim(self.node.clock().sim().clone()));
                } else {
                    self.ticker.set_source(TimeSource::Wall);
                }
            }
        }
        let all = self.node.params();
        controller.parameters_changed(&changed, &all);
        if let Some(r) = self.recording.as_mut() {
            // Applied after the tick at `after_tick_ns` and before the next one.
            let mut map: BTreeMap<String, String> = changed
                .iter()
                .map(|(n, v)| (n.clone(), ros_args::value_to_yaml(v)))
                .collect();
            let last = self.last_tick.map_or(0, |t| t.to_nanos());
            map.insert("after_tick_ns".into(), last.to_string());
            r.recorder
                .sender()
                .record_metadata(&format!("{RECORD_PARAM_CHANGE}{}", r.param_changes), map);
            r.param_changes += 1;
        }
    }

    fn publish_diagnostics(&mut self, controller: &dyn Controller) {
        let now = self.node.clock().now();
        let w = self.ticker.stats.take_window();
        let target = 1.0 / self.ticker.period().as_secs_f64();
        let st = &self.ticker.stats;
        let sim = matches!(self.ticker.source(), TimeSource::Sim(_));
        let ms = |d: Duration| format!("{:.3}", d.as_secs_f64() * 1e3);
        let (level, message) = if w.ticks == 0 {
            if sim && self.node.clock().sim().now().is_none() {
                (DiagnosticStatus::WARN, "waiting for /clock".to_string())
            } else if sim {
                (
                    DiagnosticStatus::WARN,
                    "simulation time is not advancing".to_string(),
                )
            } else {
                (DiagnosticStatus::ERROR, "no control ticks".to_string())
            }
        } else if w.missed > 0 || w.overruns > 0 {
            (
                DiagnosticStatus::WARN,
                format!(
                    "{} missed ticks, {} overruns in {:.1} s",
                    w.missed, w.overruns, w.seconds
                ),
            )
        } else if !sim && (w.rate_hz - target).abs() > 0.05 * target {
            (
                DiagnosticStatus::WARN,
                format!("rate {:.1} Hz, target {target:.1} Hz", w.rate_hz),
            )
        } else {
            (DiagnosticStatus::OK, format!("{:.1} Hz", w.rate_hz))
        };
        let fqn = self.node.identity().fully_qualified_name();
        let mut status = vec![DiagnosticStatus {
            level,
            name: format!("{fqn}: control loop"),
            message,
            hardware_id: self.cfg.hardware_id.clone(),
            values: vec![
                KeyValue::new("time_source", if sim { "sim (/clock)" } else { "wall" }),
                KeyValue::new("scheduling", super::realtime::current_thread_policy()),
                KeyValue::new("rate_target_hz", format!("{target:.3}")),
                KeyValue::new("rate_achieved_hz", format!("{:.3}", w.rate_hz)),
                KeyValue::new("window_s", format!("{:.3}", w.seconds)),
                KeyValue::new("window_ticks", w.ticks),
                KeyValue::new("window_missed", w.missed),
                KeyValue::new("window_overruns", w.overruns),
                KeyValue::new("lateness_mean_ms", ms(w.mean_lateness)),
                KeyValue::new("lateness_p50_ms", ms(w.p50_lateness)),
                KeyValue::new("lateness_p99_ms", ms(w.p99_lateness)),
                KeyValue::new("lateness_max_ms", ms(w.max_lateness)),
                KeyValue::new("work_p99_ms", ms(w.p99_work)),
                KeyValue::new("work_max_ms", ms(w.max_work)),
                KeyValue::new("ticks_total", st.ticks),
                KeyValue::new("missed_total", st.missed),
                KeyValue::new("overruns_total", st.overruns),
                KeyValue::new("clock_resets", st.clock_resets),
                KeyValue::new("event_ticks_total", self.event_ticks),
                KeyValue::new("trajectory_topic", self.trajectory.topic()),
                KeyValue::new(
                    "trajectory_subscribers",
                    self.trajectory.subscribers(&self.node),
                ),
                KeyValue::new("trajectory_refused", self.trajectory.refused()),
                KeyValue::new("rosout_dropped", self.node.logger().dropped()),
            ],
        }];
        let input = |name: &str,
                     sub_pubs: usize,
                     l_total: u64,
                     superseded: u64,
                     bad: u64,
                     age: Option<f64>| {
            [
                KeyValue::new(format!("{name}.publishers"), sub_pubs),
                KeyValue::new(format!("{name}.received"), l_total),
                KeyValue::new(format!("{name}.superseded"), superseded),
                KeyValue::new(format!("{name}.undecodable"), bad),
                KeyValue::new(
                    format!("{name}.age_s"),
                    age.map(|a| format!("{a:.3}"))
                        .unwrap_or_else(|| "never".into()),
                ),
            ]
        };
        let mut values = Vec::new();
        let i = &self.inputs;
        if let Some(sub) = &self.foot_left {
            values.extend(input(
                sub.topic(),
                sub.publishers(&self.node),
                i.foot_left.total,
                i.foot_left.superseded,
                sub.undecodable(),
                i.foot_left.age(now),
            ));
        }
        if let Some(sub) = &self.foot_right {
            values.extend(input(
                sub.topic(),
                sub.publishers(&self.node),
                i.foot_right.total,
                i.foot_right.superseded,
                sub.undecodable(),
                i.foot_right.age(now),
            ));
        }
        if let Some(sub) = &self.wrench_left {
            values.extend(input(
                sub.topic(),
                sub.publishers(&self.node),
                i.wrench_left.total,
                i.wrench_left.superseded,
                sub.undecodable(),
                i.wrench_left.age(now),
            ));
        }
        if let Some(sub) = &self.wrench_right {
            values.extend(input(
                sub.topic(),
                sub.publishers(&self.node),
                i.wrench_right.total,
                i.wrench_right.superseded,
                sub.undecodable(),
                i.wrench_right.age(now),
            ));
        }
        values.extend(input(
            self.cmd_vel.topic(),
            self.cmd_vel.publishers(&self.node),
            i.cmd_vel.total,
            i.cmd_vel.superseded,
            self.cmd_vel.undecodable(),
            i.cmd_vel.age(now),
        ));
        values.extend(input(
            self.joint_states.topic(),
            self.joint_states.publishers(&self.node),
            i.joint_states.total,
            i.joint_states.superseded,
            self.joint_states.undecodable(),
            i.joint_states.age(now),
        ));
        values.extend(input(
            self.imu.topic(),
            self.imu.publishers(&self.node),
            i.imu.total,
            i.imu.superseded,
            self.imu.undecodable(),
            i.imu.age(now),
        ));
        status.push(DiagnosticStatus {
            level: DiagnosticStatus::OK,
            name: format!("{fqn}: inputs"),
            message: String::new(),
            hardware_id: self.cfg.hardware_id.clone(),
            values,
        });
        status.extend(controller.diagnostics(now));
        if let Some(st) = self.recording_stats() {
            if let (Some(e), Some(r)) = (&st.error, self.recording.as_mut()) {
                if !r.error_logged {
                    r.error_logged = true;
                    self.node.logger().error(&format!(
                        "recording stopped: {e}; walking on without recording"
                    ));
                }
            }
            let level = if st.error.is_some() {
                DiagnosticStatus::ERROR
            } else if st.dropped() > 0 {
                DiagnosticStatus::WARN
            } else {
                DiagnosticStatus::OK
            };
            let mut values = vec![
                KeyValue::new("accepted", st.accepted),
                KeyValue::new("written", st.written),
                KeyValue::new("dropped_queue_full", st.dropped_queue_full),
                KeyValue::new("dropped_after_error", st.dropped_after_error),
            ];
            if let Some(e) = &st.error {
                values.push(KeyValue::new("error", e));
            }
            status.push(DiagnosticStatus {
                level,
                name: format!("{fqn}: recording"),
                message: match &st.error {
                    Some(e) => format!("stopped: {e}"),
                    None => format!("{} messages written", st.written),
                },
                hardware_id: self.cfg.hardware_id.clone(),
                values,
            });
        }
        if let Some(w) = self.name_watch.as_mut() {
            status.push(w.poll(self.node.logger(), &self.cfg.hardware_id));
        }
        let diag = DiagnosticArray {
            header: Header {
                stamp: now,
                frame_id: String::new(),
            },
            status,
        };
        self.record(|x| x.diagnostics, now, now, &diag);
        self.diagnostics.publish(diag);
        self.last_window = w;
    }

    /// The statistics window last published on `/diagnostics`.
    pub fn last_window(&self) -> &WindowStats {
        &self.last_window
    }

    /// One tick at `info.now` on the inputs taken: recorded, passed to the controller, its
    /// outputs recorded and published.
    fn run_tick(
        &mut self,
        controller: &mut dyn Controller,
        info: &TickInfo,
        started: Instant,
        in_cycle: bool,
    ) {
        let now = info.now;
        self.record_inputs(now);
        let out = if in_cycle {
            controller.tick(info, &self.inputs)
        } else {
            controller.tick_now(info, &self.inputs)
        };
        self.last_tick = Some(now);
        if let Some(m) = out.trajectory {
            self.record(|x| x.trajectory, now, now, &m);
            self.trajectory.publish(m);
        }
        if let Some(m) = out.state {
            self.record(|x| x.state, now, now, &m);
            self.state.publish(m);
        }
        if let Some(m) = out.zmp {
            self.record(|x| x.zmp, now, now, &m);
            self.zmp.publish(m);
        }
        if let (Some(m), Some(p)) = (out.tf, &self.tf) {
            self.record(|x| x.tf, now, now, &m);
            p.publish(m);
        }
        if let (Some(m), Some(p)) = (out.odom, &self.odom) {
            self.record(|x| x.odom, now, now, &m);
            p.publish(m);
        }
        if let (Some(m), Some(p)) = (out.markers, &self.markers) {
            self.record(|x| x.markers, now, now, &m);
            p.publish(m);
        }
        let period = self.ticker.period();
        self.ticker.stats.record_work(started.elapsed(), period);
    }

    /// Runs until `stop` is requested.
    pub fn run(&mut self, controller: &mut dyn Controller, stop: &Shutdown) -> RunSummary {
        let log = self.node.logger().clone();
        log.info(&format!(
            "running at {:.1} Hz on {} time; joint_trajectory -> {}",
            1.0 / self.ticker.period().as_secs_f64(),
            if self.node.clock().use_sim_time() {
                "sim"
            } else {
                "wall"
            },
            self.trajectory.topic()
        ));
        let mut next_diag = Instant::now() + self.cfg.diagnostics_period;
        while !stop.requested() {
            self.apply_param_changes(controller);
            // With a batch open the diagnostics wait for the next tick, which comes first.
            let budget = if self.batch_open {
                Duration::from_millis(50)
            } else {
                next_diag
                    .saturating_duration_since(Instant::now())
                    .min(Duration::from_millis(50))
            };
            match self.ticker.wait_or_input(budget, self.wake.as_mut()) {
                Wait::Tick(t) => {
                    let fresh = !std::mem::take(&mut self.batch_open);
                    self.take_inputs(t.stamp, t.lateness + t.started.elapsed(), fresh, true);
                    self.sync_sim_inputs(t.stamp);
                    self.last_index = t.index;
                    let info = TickInfo {
                        index: t.index,
                        now: t.stamp,
                        period: self.ticker.period(),
                        missed: t.missed,
                    };
                    self.run_tick(controller, &info, t.started, true);
                }
                Wait::Input(stamp, woke) => {
                    // Taken now, for this tick or the next one on the grid.
                    self.take_inputs(stamp, woke.elapsed(), !self.batch_open, false);
                    self.batch_open = true;
                    if controller.wants_tick_now(&self.inputs) {
                        self.batch_open = false;
                        self.event_ticks += 1;
                        let info = TickInfo {
                            index: self.last_index,
                            now: stamp,
                            period: self.ticker.period(),
                            missed: 0,
                        };
                        self.run_tick(controller, &info, woke, false);
                    }
                }
                Wait::Idle => {}
            }
            let now = Instant::now();
            // Not while samples taken between ticks wait for the next one: the counts would
            // include inputs no tick has seen (nor recorded) yet.
            if now >= next_diag && !self.batch_open {
                self.publish_diagnostics(controller);
                next_diag += self.cfg.diagnostics_period;
                if next_diag < now {
                    next_diag = now + self.cfg.diagnostics_period;
                }
            }
        }
        let st = &self.ticker.stats;
        let summary = RunSummary {
            reason: stop.reason(),
            ticks: st.ticks,
            missed: st.missed,
            overruns: st.overruns,
            max_lateness: st.max_lateness,
            duplicate_names: self.name_watch.as_ref().map_or(0, NameWatch::seen),
        };
        log.info(&format!(
            "shutting down on {}: {} ticks, {} missed, {} overruns, max lateness {:.3} ms, {} other nodes with this name seen",
            summary.reason,
            summary.ticks,
            summary.missed,
            summary.overruns,
            summary.max_lateness.as_secs_f64() * 1e3,
            summary.duplicate_names
        ));
        summary
    }
}
