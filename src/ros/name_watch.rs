//! Watches the ROS graph for another node with this node's fully qualified name: reads
//! `ros_discovery_info` (every ROS 2 participant announces its nodes there, as
//! `rmw_dds_common/msg/ParticipantEntitiesInfo`) with a reader of its own, asks RustDDS's
//! discovery which participants are still there, and hands both to the DDS-free
//! [`NameClashWatch`], whose reports go to the log and whose status goes to `/diagnostics`.
//!
//! Polled from the control thread with the diagnostics (once a second): it takes what has
//! arrived without blocking. ros2-client's spinner keeps its own `ros_discovery_info` reader;
//! RustDDS gives every reader its own read position in the topic's cache, so the two do not
//! take samples from each other.

use std::collections::BTreeSet;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

use ros2_client::builtin_topics::ros_discovery;
use ros2_client::entities_info::ParticipantEntitiesInfo;
use rustdds::no_key::SimpleDataReader;
use rustdds::policy::{Durability, History, Reliability};
use rustdds::{CDRDeserializerAdapter, QosPolicyBuilder, RTPSEntity, TopicKind};

use super::error::NodeError;
use super::logger::RosLogger;
use super::node::RosNode;
use crate::bridge::name_clash::{NameClashWatch, ParticipantId, PeerDetail};
use crate::msgs::DiagnosticStatus;

/// How often an ongoing clash is logged again.
pub const REPEAT_EVERY: Duration = Duration::from_secs(5);
/// Most announcements taken per poll (the rest wait for the next one).
const MAX_PER_POLL: usize = 1000;
/// Polls between two clean-ups of departed participants when nothing clashes.
const PRUNE_EVERY: u32 = 30;

/// The DDS side of [`NameClashWatch`].
pub struct NameWatch {
    reader:
        SimpleDataReader<ParticipantEntitiesInfo, CDRDeserializerAdapter<ParticipantEntitiesInfo>>,
    participant: rustdds::DomainParticipant,
    own_prefix: [u8; 12],
    watch: NameClashWatch,
    start: Instant,
    polls: u32,
    undecodable: u64,
}

fn prefix_of(guid: &rustdds::GUID) -> [u8; 12] {
    let b = guid.to_bytes();
    let mut p = [0u8; 12];
    p.copy_from_slice(&b[..12]);
    p
}

impl NameWatch {
    /// A reader on `ros_discovery_info` of `node`'s participant, for the node's own name.
    pub fn new(node: &RosNode) -> Result<Self, NodeError> {
        let dp = node.context().domain_participant();
        fn err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> NodeError {
            move |e| NodeError(format!("ros_discovery_info {what}: {e:?}"))
        }
        let topic = dp
            .create_topic(
                ros_discovery::TOPIC_NAME.to_string(),
                ros_discovery::TYPE_NAME.to_string(),
                &ros_discovery::QOS_PUB,
                TopicKind::NoKey,
            )
            .map_err(err("topic"))?;
        // Transient local: the participants already there send their last announcement.
        let qos = QosPolicyBuilder::new()
            .durability(Durability::TransientLocal)
            .reliability(Reliability::Reliable {
                max_blocking_time: rustdds::Duration::ZERO,
            })
            .history(History::KeepAll)
            .build();
        let sub = dp.create_subscriber(&qos).map_err(err("subscriber"))?;
        let reader = sub
            .create_simple_datareader_no_key::<ParticipantEntitiesInfo, CDRDeserializerAdapter<_>>(
                &topic,
                Some(qos),
            )
            .map_err(err("reader"))?;
        let own = dp.guid().to_bytes();
        Ok(NameWatch {
            reader,
            own_prefix: prefix_of(&dp.guid()),
            participant: dp,
            watch: NameClashWatch::new(node.identity().fully_qualified_name(), own, REPEAT_EVERY),
            start: Instant::now(),
            polls: 0,
            undecodable: 0,
        })
    }

    /// Takes the announcements that arrived, forgets departed participants, logs what
    /// changed and returns the `<node>: node name` status.
    pub fn poll(&mut self, log: &RosLogger, hardware_id: &str) -> DiagnosticStatus {
        let now = self.start.elapsed();
        let started = Instant::now();
        self.polls = self.polls.wrapping_add(1);
        for _ in 0..MAX_PER_POLL {
            match self.reader.try_take_one() {
                Ok(Some(change)) => {
                    let info = change.into_value();
                    let id: ParticipantId = info.gid().to_bytes16();
                    self.watch
                        .announce(id, info.nodes().iter().map(|n| (n.namespace(), n.name())));
                }
                Ok(None) => break,
                Err(_) => self.undecodable += 1,
            }
        }
        let clashing = self.watch.clashing().next().is_some();
        if clashing || self.polls % PRUNE_EVERY == 0 {
            self.refresh_participants();
        }
        for report in self.watch.update(now) {
            let text = report.message(self.watch.fqn(), now);
            if report.is_error() {
                log.error(&text);
            } else {
                log.info(&text);
            }
        }
        let took = started.elapsed();
        let mut status = self.watch.status(now, hardware_id);
        // what this check cost the control thread (benches/name_watch.py reads it)
        status.values.push(crate::msgs::KeyValue::new(
            "check_ms",
            format!("{:.3}", took.as_secs_f64() * 1e3),
        ));
        if self.undecodable > 0 {
            status.values.push(crate::msgs::KeyValue::new(
                "ros_discovery_info_undecodable",
                self.undecodable,
            ));
        }
        status
    }

    /// Clashes begun since the start.
    pub fn seen(&self) -> u64 {
        self.watch.seen()
    }

    /// Which participants discovery still knows (by their endpoints) and their addresses.
    fn refresh_participants(&mut self) {
        let mut hosts: std::collections::BTreeMap<[u8; 12], BTreeSet<String>> =
            std::collections::BTreeMap::new();
        for w in self.participant.discovered_writers() {
            let prefix = prefix_of(&w.writer_proxy.remote_writer_guid);
            if prefix == self.own_prefix {
                continue;
            }
            let entry = hosts.entry(prefix).or_default();
            for loc in &w.writer_proxy.unicast_locator_list {
                if loc.is_udp() {
                    entry.insert(SocketAddr::from(*loc).ip().to_string());
                }
            }
        }
        let prefix = |id: &ParticipantId| {
            let mut p = [0u8; 12];
            p.copy_from_slice(&id[..12]);
            p
        };
        self.watch
            .retain_alive(|id| hosts.contains_key(&prefix(id)));
        let known: Vec<ParticipantId> = self.watch.clashing().copied().collect();
        for id in known {
            if let Some(h) = hosts.get(&prefix(&id)) {
                self.watch.set_detail(
                    id,
                    PeerDetail {
                        hosts: h.iter().cloned().collect(),
                    },
                );
            }
        }
    }
}
