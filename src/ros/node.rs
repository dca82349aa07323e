//! The DDS side of the node: participant (domain id, discovery range), ROS node with the name
//! and namespace from the command line, resolved and remapped topic names, publishers and
//! subscriptions with explicit QoS, `/rosout`, the parameter services, `/clock`, and the
//! background executor thread that runs ros2-client's spinner and the services.
//!
//! What ros2-client 0.12.1 does not do and this module does instead: read `ROS_DOMAIN_ID` and
//! `ROS_AUTOMATIC_DISCOVERY_RANGE`, parse `--ros-args`, resolve `~`/relative names and remaps,
//! subscribe `/clock` with the right type, serve parameters with descriptors and ranges, and
//! publish `/rosout` and `/parameter_events` with rcl's history depth.

use std::fmt;
use std::net::{IpAddr, Ipv4Addr};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

use futures::StreamExt;
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, Subscription,
};
use rustdds::DomainParticipantBuilder;
use serde::de::DeserializeOwned;
use serde::Serialize;

use super::clock::NodeClock;
use super::error::NodeError;
use super::logger::RosLogger;
use super::param_services::ParamServices;
use super::qos;
use crate::bridge::param_table::{ParamSpec, ParamTable, Validator};
use crate::msgs::{Clock, RosMessage, Time};
use ros_args::{LogSeverity, NodeIdentity, ParamValue, RosArgs};

fn err<E: fmt::Display>(what: &str) -> impl FnOnce(E) -> NodeError + '_ {
    move |e| NodeError(format!("{what}: {e}"))
}

/// `ROS_AUTOMATIC_DISCOVERY_RANGE`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// Default: every interface (multicast discovery on the LAN).
    Subnet,
    /// Loopback only: no multicast, unicast discovery to 127.0.0.1's well-known ports.
    Localhost,
    /// Loopback only, and no discovery announcements to other local processes either.
    Off,
    SystemDefault,
}

/// Reads `ROS_DOMAIN_ID` (unset or empty: 0). Fast DDS and RustDDS map domain ids to UDP
/// ports, which limits them to 0..=232.
pub fn domain_id_from(value: Option<&str>) -> Result<u16, String> {
    match value.map(str::trim) {
        None | Some("") => Ok(0),
        Some(v) => match v.parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(format!(
                "ROS_DOMAIN_ID='{v}' is not a domain id (an integer from 0 to 232)"
            )),
        },
    }
}

/// Reads `ROS_AUTOMATIC_DISCOVERY_RANGE` (and the deprecated `ROS_LOCALHOST_ONLY` when the
/// former is unset). Returns the range and notes for the log.
pub fn discovery_from(
    range: Option<&str>,
    localhost_only: Option<&str>,
    static_peers: Option<&str>,
) -> Result<(DiscoveryRange, Vec<String>), String> {
    let mut notes = Vec::new();
    let r = match range.map(str::trim) {
        None | Some("") => {
            if localhost_only.map(str::trim) == Some("1") {
                notes.push(
                    "ROS_LOCALHOST_ONLY is deprecated; use ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST"
                        .to_string(),
                );
                DiscoveryRange::Localhost
            } else {
                DiscoveryRange::Subnet
            }
        }
        Some("SUBNET") => DiscoveryRange::Subnet,
        Some("LOCALHOST") => DiscoveryRange::Localhost,
        Some("OFF") => DiscoveryRange::Off,
        Some("SYSTEM_DEFAULT") => DiscoveryRange::SystemDefault,
        Some(other) => {
            return Err(format!(
                "ROS_AUTOMATIC_DISCOVERY_RANGE='{other}' is not one of SUBNET, LOCALHOST, OFF, SYSTEM_DEFAULT"
            ))
        }
    };
    if static_peers.is_some_and(|p| !p.trim().is_empty()) {
        notes.push("ROS_STATIC_PEERS is ignored: RustDDS has no static peer list".to_string());
    }
    Ok((r, notes))
}

/// Builds the DDS participant for a domain and discovery range.
pub fn make_context(domain_id: u16, range: DiscoveryRange) -> Result<Context, NodeError> {
    let mut b = DomainParticipantBuilder::new(domain_id);
    match range {
        DiscoveryRange::Subnet | DiscoveryRange::SystemDefault => {}
        DiscoveryRange::Localhost => {
            b = b
                .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
                .same_host_loopback(true);
        }
        DiscoveryRange::Off => {
            b = b
                .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
                .same_host_loopback(false);
        }
    }
    let dp = b
        .build()
        .map_err(err("cannot create the DDS participant"))?;
    Context::from_domain_participant(dp).map_err(err("cannot create the ROS context"))
}

/// A publisher on a resolved topic that never blocks and counts what it could not send.
pub struct TopicPublisher<M: Serialize> {
    inner: Publisher<M>,
    topic: String,
    refused: AtomicU64,
}

impl<M: Serialize> TopicPublisher<M> {
    /// Publishes; a refused sample (reliable window full) is counted and dropped.
    pub fn publish(&self, msg: M) -> bool {
        match self.inner.publish(msg) {
            Ok(()) => true,
            Err(_) => {
                self.refused.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// The fully qualified topic name after remapping.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    pub fn refused(&self) -> u64 {
        self.refused.load(Ordering::Relaxed)
    }

    /// Matched subscriptions (the node must be the one that created this publisher).
    pub fn subscribers(&self, node: &RosNode) -> usize {
        self.inner.get_subscription_count(&node.node)
    }
}

/// A subscription on a resolved topic, read without blocking.
pub struct TopicSubscription<M> {
    inner: Subscription<M>,
    topic: String,
    received: u64,
    bad: u64,
}

impl<M: 'static + DeserializeOwned> TopicSubscription<M> {
    /// Takes up to `max` waiting samples. Samples that do not decode are counted and skipped.
    pub fn drain(&mut self, max: usize, out: &mut Vec<M>) {
        for _ in 0..max {
            match self.inner.take() {
                Ok(Some((m, _info))) => {
                    self.received += 1;
                    out.push(m);
                }
                Ok(None) => break,
                Err(_) => self.bad += 1,
            }
        }
    }

    /// Takes every waiting sample (at most `cap`), oldest first, with the system time at
    /// which RustDDS's event-loop thread took each off the socket (its receive timestamp;
    /// `None` where RustDDS gave none). Undecodable samples are counted and skipped.
    pub fn drain_arrivals(&mut self, cap: usize, out: &mut Vec<(M, Option<Time>)>) {
        for _ in 0..cap {
            match self.inner.take() {
                Ok(Some((m, info))) => {
                    self.received += 1;
                    let arrived = info
                        .received_timestamp()
                        .map(|t| Time::from_nanos(t.to_nanos()));
                    out.push((m, arrived));
                }
                Ok(None) => break,
                Err(_) => self.bad += 1,
            }
        }
    }

    /// Registers the subscription with `registry`: its poll reports `token` readable when a
    /// sample arrives.
    pub fn register(&mut self, registry: &mio::Registry, token: mio::Token) -> std::io::Result<()> {
        registry.register(&mut self.inner, token, mio::Interest::READABLE)
    }

    /// The newest waiting sample, if any (older ones are consumed).
    pub fn latest(&mut self, max: usize) -> Option<M> {
        let mut v = Vec::new();
        self.drain(max, &mut v);
        v.pop()
    }

    pub fn topic(&self) -> &str {
        &self.topic
    }

    pub fn received(&self) -> u64 {
        self.received
    }

    pub fn undecodable(&self) -> u64 {
        self.bad
    }

    pub fn publishers(&self, node: &RosNode) -> usize {
        self.inner.get_publisher_count(&node.node)
    }

    fn into_inner(self) -> Subscription<M> {
        self.inner
    }
}

/// What the node needs to start.
pub struct NodeSetup {
    /// Node name and namespace before `__node` / `__ns` remapping.
    pub name: String,
    pub namespace: String,
    pub ros_args: RosArgs,
    /// Declared parameters (`use_sim_time` is added if missing).
    pub params: Vec<ParamSpec>,
    pub validator: Option<Validator>,
}

/// The running ROS node.
pub struct RosNode {
    // Field order is drop order: the node before the context.
    node: Node,
    identity: NodeIdentity,
    args: RosArgs,
    domain_id: u16,
    discovery: DiscoveryRange,
    params: Arc<Mutex<ParamTable>>,
    param_changes: mpsc::Receiver<Vec<(String, ParamValue)>>,
    logger: RosLogger,
    clock: NodeClock,
    /// Spawns onto the `ros-executor` thread's runtime.
    executor: tokio::runtime::Handle,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<JoinHandle<()>>,
    clock_subscribed: bool,
    /// `/clock` samples as received, kept while a recording wants them (bounded).
    clock_log: ClockLog,
    context: Context,
}

/// `/clock` samples received since the last take, for the recorder.
#[derive(Clone, Default)]
pub struct ClockLog {
    on: Arc<std::sync::atomic::AtomicBool>,
    samples: Arc<Mutex<Vec<Time>>>,
}

impl ClockLog {
    /// Most samples kept between two takes (a stalled loop drops the oldest).
    const CAPACITY: usize = 10_000;

    pub fn enable(&self) {
        self.on.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    fn push(&self, t: Time) {
        if !self.on.load(std::sync::atomic::Ordering::Relaxed) {
            return;
        }
        let mut g = self.samples.lock().unwrap_or_else(|e| e.into_inner());
        if g.len() >= Self::CAPACITY {
            g.remove(0);
        }
        g.push(t);
    }

    /// Moves the samples received so far into `out`.
    pub fn take(&self, out: &mut Vec<Time>) {
        let mut g = self.samples.lock().unwrap_or_else(|e| e.into_inner());
        out.append(&mut g);
    }
}

impl RosNode {
    /// Reads the environment (`ROS_DOMAIN_ID`, `ROS_AUTOMATIC_DISCOVERY_RANGE`), resolves the
    /// node's name, loads parameter overrides, creates the participant and the node, and
    /// starts the background thread (spinner, parameter services, `/clock`).
    pub fn new(setup: NodeSetup) -> Result<RosNode, NodeError> {
        let env = |k: &str| std::env::var(k).ok();
        let domain_id = domain_id_from(env("ROS_DOMAIN_ID").as_deref()).map_err(NodeError)?;
        let (discovery, mut notes) = discovery_from(
            env("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
            env("ROS_LOCALHOST_ONLY").as_deref(),
            env("ROS_STATIC_PEERS").as_deref(),
        )
        .map_err(NodeError)?;
        let cwd = std::env::current_dir().unwrap_or_else(|_| Path::new("/").to_path_buf());
        Self::with(setup, domain_id, discovery, &cwd, &mut notes)
    }

    fn with(
        setup: NodeSetup,
        domain_id: u16,
        discovery: DiscoveryRange,
        base_dir: &Path,
        notes: &mut Vec<String>,
    ) -> Result<RosNode, NodeError> {
        let args = setup.ros_args;
        notes.extend(args.notes.iter().cloned());
        let identity = args
            .node_identity(&setup.name, &setup.namespace)
            .map_err(err("bad node name"))?;
        let fqn = identity.fully_qualified_name();

        let mut specs = setup.params;
        if !specs.iter().any(|s| s.name == "use_sim_time") {
            specs.push(ParamSpec::new(
                "use_sim_time",
                ParamValue::Bool(false),
                "Use /clock (rosgraph_msgs/Clock) as the node's time instead of the system clock.",
            ));
        }
        let overrides = args
            .load_parameter_overrides(base_dir)
            .map_err(err("parameters"))?;
        let mut table = ParamTable::new(specs, setup.validator);
        let warnings = table
            .start(&overrides.for_node(&fqn))
            .map_err(err("parameters"))?;
        notes.extend(warnings);
        let use_sim = table.values().bool("use_sim_time").unwrap_or(false);

        let context = make_context(domain_id, discovery)?;
        let node_name =
            NodeName::new(&identity.namespace, &identity.name).map_err(err("bad node name"))?;
        // ros2-client's own parameter services describe nothing and its rosout writer keeps
        // one sample: both are replaced (see param_services.rs and qos::rosout).
        let options = NodeOptions::new()
            .enable_rosout(false)
            .start_parameter_services(false);
        let mut node = context
            .new_node(node_name, options)
            .map_err(err("cannot create the node"))?;

        let clock = NodeClock::new(use_sim);
        let rosout_on = args.rosout_logs != Some(false);
        let rosout = if rosout_on {
            let topic = node
                .create_topic(
                    &Name::new("/", "rosout").map_err(err("rosout"))?,
                    MessageTypeName::new("rcl_interfaces", "Log"),
                    &qos::rosout(),
                )
                .map_err(err("rosout"))?;
            Some(
                node.create_publisher::<ros2_client::Log>(&topic, Some(qos::rosout()))
                    .map_err(err("rosout"))?,
            )
        } else {
            None
        };
        let logger = RosLogger::new(
            rosout,
            identity.logger_name(),
            args.level_for(&identity.logger_name())
                .unwrap_or(LogSeverity::Info),
            args.stdout_logs != Some(false),
            clock.clone(),
        );

        let params = Arc::new(Mutex::new(table));
        let (tx, rx) = mpsc::channel();
        let services = ParamServices::create(
            &mut node,
            &args,
            &identity,
            Arc::clone(&params),
            tx,
            logger.clone(),
            clock.clone(),
        )?;
        let spinner = node.spinner().map_err(err("cannot create the spinner"))?;

        // A current-thread tokio runtime, driven by the one `ros-executor` thread below. What
        // runs on it is light: the spinner (graph events), the six parameter services and
        // `/clock`. All their wake-ups come from RustDDS's own event-loop thread (std Wakers),
        // so tokio needs neither its I/O driver nor timers. One thread, as with smol before: a
        // multi-thread runtime's workers would have nothing to parallelise and would only
        // compete for the 2 cores with the control thread (`runtime.rs`) and RustDDS.
        let rt = tokio::runtime::Builder::new_current_thread()
            .build()
            .map_err(err("cannot create the tokio runtime"))?;
        let executor = rt.handle().clone();
        let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
        executor.spawn(async move {
            let _ = spinner.spin().await;
        });
        executor.spawn(services.serve());
        let thread = std::thread::Builder::new()
            .name("ros-executor".into())
            .spawn(move || {
                // Runs the spawned tasks until `shutdown`; dropping the runtime then drops
                // (cancels) them, with their DDS readers and servers.
                rt.block_on(async move {
                    let _ = stop_rx.await;
                });
                drop(rt);
            })
            .map_err(err("cannot start the executor thread"))?;

        let mut me = RosNode {
            node,
            identity,
            args,
            domain_id,
            discovery,
            params,
            param_changes: rx,
            logger,
            clock,
            executor,
            stop: Some(stop_tx),
            thread: Some(thread),
            clock_subscribed: false,
            clock_log: ClockLog::default(),
            context,
        };
        super::logging::attach(&me.logger);
        for n in notes.iter() {
            me.logger.warn(n);
        }
        if use_sim {
            me.subscribe_clock()?;
        }
        Ok(me)
    }

    /// Subscribes `/clock` (once) and feeds the node's sim clock from it.
    pub fn subscribe_clock(&mut self) -> Result<(), NodeError> {
        if self.clock_subscribed {
            return Ok(());
        }
        let sub: TopicSubscription<Clock> = self.subscription("/clock", qos::CLOCK)?;
        let sim = self.clock.sim().clone();
        let log = self.clock_log.clone();
        let inner = sub.into_inner();
        self.executor.spawn(async move {
            let stream = inner.async_stream();
            futures::pin_mut!(stream);
            while let Some(item) = stream.next().await {
                if let Ok((c, _)) = item {
                    sim.update(c.clock);
                    log.push(c.clock);
                }
            }
        });
        self.clock_subscribed = true;
        Ok(())
    }

    /// The DDS topic of `name` (remaps applied) for messages `M`, and its resolved name.
    fn topic<M: RosMessage>(
        &mut self,
        name: &str,
        qos: &ros2_client::QosProfile,
    ) -> Result<(String, rustdds::Topic), NodeError> {
        let fq = self
            .args
            .resolve_topic(&self.identity, name)
            .map_err(err("bad topic name"))?;
        let n = Name::parse(&fq).map_err(|e| NodeError(format!("topic '{fq}': {e}")))?;
        let topic = self
            .node
            .create_topic(&n, M::message_type_name(), qos)
            .map_err(err(&format!("topic {fq}")))?;
        Ok((fq, topic))
    }

    /// A publisher on `name` (relative, `~/...` or absolute; remaps applied).
    pub fn publisher<M: RosMessage>(
        &mut self,
        name: &str,
        qos: ros2_client::QosProfile,
    ) -> Result<TopicPublisher<M>, NodeError> {
        let (fq, topic) = self.topic::<M>(name, &qos)?;
        let inner = self
            .node
            .create_publisher(&topic, Some(qos))
            .map_err(err(&format!("publisher {fq}")))?;
        Ok(TopicPublisher {
            inner,
            topic: fq,
            refused: AtomicU64::new(0),
        })
    }

    /// A subscription on `name` (relative, `~/...` or absolute; remaps applied). RustDDS
    /// keeps one sample cache per topic per process: subscribe each topic once.
    pub fn subscription<M: RosMessage + 'static>(
        &mut self,
        name: &str,
        qos: ros2_client::QosProfile,
    ) -> Result<TopicSubscription<M>, NodeError> {
        let (fq, topic) = self.topic::<M>(name, &qos)?;
        let inner = self
            .node
            .create_subscription(&topic, Some(qos))
            .map_err(err(&format!("subscription {fq}")))?;
        Ok(TopicSubscription {
            inner,
            topic: fq,
            received: 0,
            bad: 0,
        })
    }

    /// The `/clock` samples the node receives, for recording.
    pub fn clock_log(&self) -> &ClockLog {
        &self.clock_log
    }

    pub fn identity(&self) -> &NodeIdentity {
        &self.identity
    }

    pub fn logger(&self) -> &RosLogger {
        &self.logger
    }

    pub fn clock(&self) -> &NodeClock {
        &self.clock
    }

    pub fn domain_id(&self) -> u16 {
        self.domain_id
    }

    pub fn discovery(&self) -> DiscoveryRange {
        self.discovery
    }

    pub fn ros_args(&self) -> &RosArgs {
        &self.args
    }

    /// Current parameter values.
    pub fn param(&self, name: &str) -> Option<ParamValue> {
        self.params
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(name)
            .cloned()
    }

    /// All values, for the controller's start-up configuration.
    pub fn params(&self) -> crate::bridge::param_table::ParamSet {
        self.params
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .values()
            .clone()
    }

    /// Parameter changes accepted since the last call, in order.
    pub fn take_param_changes(&mut self) -> Vec<(String, ParamValue)> {
        let mut out = Vec::new();
        while let Ok(batch) = self.param_changes.try_recv() {
            out.extend(batch);
        }
        out
    }

    /// Stops the background thread and leaves the graph.
    pub fn shutdown(&mut self) {
        super::logging::detach(&self.logger);
        self.clock.sim().interrupt();
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        self.node.stop_spinner();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }

    /// The underlying ros2-client node (graph queries).
    pub fn raw(&self) -> &Node {
        &self.node
    }

    pub fn context(&self) -> &Context {
        &self.context
    }
}

impl Drop for RosNode {
    fn drop(&mut self) {
        self.shutdown();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domain_ids() {
        assert_eq!(domain_id_from(None), Ok(0));
        assert_eq!(domain_id_from(Some("")), Ok(0));
        assert_eq!(domain_id_from(Some(" 42 ")), Ok(42));
        assert_eq!(domain_id_from(Some("232")), Ok(232));
        assert!(domain_id_from(Some("233")).is_err());
        assert!(domain_id_from(Some("-1")).is_err());
        assert!(domain_id_from(Some("abc")).is_err());
    }

    #[test]
    fn discovery_ranges() {
        assert_eq!(
            discovery_from(None, None, None).unwrap().0,
            DiscoveryRange::Subnet
        );
        assert_eq!(
            discovery_from(Some("LOCALHOST"), None, None).unwrap().0,
            DiscoveryRange::Localhost
        );
        assert_eq!(
            discovery_from(Some("OFF"), None, None).unwrap().0,
            DiscoveryRange::Off
        );
        let (r, notes) = discovery_from(None, Some("1"), Some("10.0.0.1")).unwrap();
        assert_eq!(r, DiscoveryRange::Localhost);
        assert_eq!(notes.len(), 2);
        assert!(discovery_from(Some("lan"), None, None).is_err());
    }
}
