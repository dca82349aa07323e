//! Another node with this node's fully qualified name in the ROS graph: which participant,
//! since when, what to log (at a bounded rate) and the `/diagnostics` status. Pure, no DDS:
//! `ros/name_watch.rs` feeds it what the participants announce on `ros_discovery_info`
//! (`rmw_dds_common/msg/ParticipantEntitiesInfo`: the participant's id and its nodes'
//! namespaces and names) and which participants are still alive; time comes in as an
//! argument.
//!
//! Two nodes with one name are legal in DDS and silent in ROS 2 — each publishes on the same
//! relative topics, so two walkers would both drive `joint_trajectory`. The node does not stop
//! (the operator decides which one goes); it says so loudly while it lasts.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Duration;

use crate::msgs::{DiagnosticStatus, KeyValue};

/// A DDS participant's GUID (12-byte prefix + entity id), as in `ros_discovery_info`.
pub type ParticipantId = [u8; 16];

/// The fully qualified name of a node: `/` + name in the root namespace, `ns/name` otherwise
/// (rcl's rule; a trailing `/` of the namespace is not doubled).
pub fn fully_qualified_name(namespace: &str, name: &str) -> String {
    let ns = namespace.trim_end_matches('/');
    format!("{ns}/{name}")
}

/// The participant's GUID prefix, as Fast DDS prints it (`01.0f.5c.7a...`, 12 bytes).
pub fn guid_prefix(id: &ParticipantId) -> String {
    let mut s = String::with_capacity(35);
    for (i, b) in id[..12].iter().enumerate() {
        if i > 0 {
            s.push('.');
        }
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// The DDS implementation that made the participant's GUID, when its vendor id is at the
/// head of the prefix (Fast DDS, RustDDS and Cyclone DDS put it there).
pub fn vendor(id: &ParticipantId) -> Option<&'static str> {
    match (id[0], id[1]) {
        (0x01, 0x01) => Some("RTI Connext DDS"),
        (0x01, 0x0f) => Some("eProsima Fast DDS"),
        (0x01, 0x10) => Some("Eclipse Cyclone DDS"),
        (0x01, 0x12) => Some("RustDDS"),
        _ => None,
    }
}

/// The low 16 bits of the process id, which Fast DDS writes into bytes 4..6 of its GUID
/// prefixes (little endian; 3.x fills bytes 6..8 with random bits, so the rest of the pid is
/// not there). Other implementations' prefixes say nothing about the process.
pub fn fast_dds_pid_low16(id: &ParticipantId) -> Option<u16> {
    (vendor(id) == Some("eProsima Fast DDS")).then(|| u16::from_le_bytes([id[4], id[5]]))
}

/// What is known of a participant besides its announcement.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PeerDetail {
    /// Addresses from its endpoints' locators (`127.0.0.1`, `192.168.1.7`), deduplicated.
    pub hosts: Vec<String>,
}

/// Another participant with a node of this node's name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Clash {
    pub participant: ParticipantId,
    pub detail: PeerDetail,
    /// When it was first seen (the watch's time).
    pub since: Duration,
    last_report: Duration,
}

impl Clash {
    /// `DDS participant 01.0f.. (eProsima Fast DDS, host 127.0.0.1)`.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(v) = vendor(&self.participant) {
            parts.push(v.to_string());
        }
        if !self.detail.hosts.is_empty() {
            parts.push(format!("host {}", self.detail.hosts.join(", ")));
        }
        let mut s = format!("DDS participant {}", guid_prefix(&self.participant));
        if !parts.is_empty() {
            let _ = write!(s, " ({})", parts.join(", "));
        }
        s
    }
}

/// A line for the log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Report {
    /// An ERROR: another node with this name appeared (`repeat` false) or is still there.
    Present { clash: Clash, repeat: bool },
    /// An INFO: it left (no longer announced, or its participant is gone).
    Left { clash: Clash, lasted: Duration },
}

impl Report {
    pub fn is_error(&self) -> bool {
        matches!(self, Report::Present { .. })
    }

    /// The log text, naming this node's name and the other participant.
    pub fn message(&self, fqn: &str, now: Duration) -> String {
        match self {
            Report::Present { clash, repeat } => {
                let still = if *repeat {
                    format!(
                        " (still there after {:.0} s)",
                        now.saturating_sub(clash.since).as_secs_f64()
                    )
                } else {
                    String::new()
                };
                format!(
                    "another node named {fqn} is in the ROS graph{still}: {}; both use the same \
                     topics (two walkers both drive joint_trajectory). Stop one of them, or start \
                     it with another name or namespace (--ros-args -r __node:=NAME, -r __ns:=/NS)",
                    clash.describe()
                )
            }
            Report::Left { clash, lasted } => format!(
                "the other node named {fqn} has left the ROS graph: {} (it was there {:.1} s)",
                clash.describe(),
                lasted.as_secs_f64()
            ),
        }
    }
}

/// The state of the graph as far as this node's name is concerned.
#[derive(Debug, Clone)]
pub struct NameClashWatch {
    fqn: String,
    own: ParticipantId,
    repeat_every: Duration,
    /// Each other participant's announced nodes (fully qualified names).
    announced: BTreeMap<ParticipantId, Vec<String>>,
    details: BTreeMap<ParticipantId, PeerDetail>,
    active: BTreeMap<ParticipantId, Clash>,
    /// Clashes that began since the start (a participant that leaves and comes back counts
    /// twice).
    seen: u64,
}

impl NameClashWatch {
    /// For the node `fqn` on the participant `own`; an ongoing clash is logged again every
    /// `repeat_every`.
    pub fn new(fqn: impl Into<String>, own: ParticipantId, repeat_every: Duration) -> Self {
        NameClashWatch {
            fqn: fqn.into(),
            own,
            repeat_every,
            announced: BTreeMap::new(),
            details: BTreeMap::new(),
            active: BTreeMap::new(),
            seen: 0,
        }
    }

    pub fn fqn(&self) -> &str {
        &self.fqn
    }

    /// A participant's announcement: the (namespace, name) of every node it has now. It
    /// replaces the previous one; an empty list means it has no nodes left. The node's own
    /// participant is ignored.
    pub fn announce<'a>(
        &mut self,
        participant: ParticipantId,
        nodes: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) {
        if participant == self.own {
            return;
        }
        let names: Vec<String> = nodes
            .into_iter()
            .map(|(ns, n)| fully_qualified_name(ns, n))
            .collect();
        if names.is_empty() {
            self.announced.remove(&participant);
            self.details.remove(&participant);
        } else {
            self.announced.insert(participant, names);
        }
    }

    /// Participants whose announcement names this node (candidates for a clash).
    pub fn clashing(&self) -> impl Iterator<Item = &ParticipantId> + '_ {
        self.announced
            .iter()
            .filter(|(_, names)| names.contains(&self.fqn))
            .map(|(id, _)| id)
    }

    /// Every participant with an announcement on record.
    pub fn known(&self) -> impl Iterator<Item = &ParticipantId> + '_ {
        self.announced.keys()
    }

    /// What else is known of a participant (its addresses).
    pub fn set_detail(&mut self, participant: ParticipantId, detail: PeerDetail) {
        if self.announced.contains_key(&participant) {
            if let Some(c) = self.active.get_mut(&participant) {
                c.detail = detail.clone();
            }
            self.details.insert(participant, detail);
        }
    }

    /// Forgets the participants that are gone (DDS discovery lost them; a killed process
    /// announces nothing).
    pub fn retain_alive(&mut self, mut alive: impl FnMut(&ParticipantId) -> bool) {
        self.announced.retain(|id, _| alive(id));
        let announced = &self.announced;
        self.details.retain(|id, _| announced.contains_key(id));
    }

    /// Compares the announcements with the clashes reported so far, at `now`: a new clash is
    /// an ERROR at once, an ongoing one again every `repeat_every`, one that ended an INFO.
    pub fn update(&mut self, now: Duration) -> Vec<Report> {
        let mut out = Vec::new();
        let current: Vec<ParticipantId> = self.clashing().copied().collect();
        let gone: Vec<ParticipantId> = self
            .active
            .keys()
            .filter(|id| !current.contains(id))
            .copied()
            .collect();
        for id in gone {
            if let Some(clash) = self.active.remove(&id) {
                let lasted = now.saturating_sub(clash.since);
                out.push(Report::Left { clash, lasted });
            }
        }
        for id in current {
            let detail = self.details.get(&id).cloned().unwrap_or_default();
            match self.active.get_mut(&id) {
                Some(c) => {
                    if now.saturating_sub(c.last_report) >= self.repeat_every {
                        c.last_report = now;
                        out.push(Report::Present {
                            clash: c.clone(),
                            repeat: true,
                        });
                    }
                }
                None => {
                    let c = Clash {
                        participant: id,
                        detail,
                        since: now,
                        last_report: now,
                    };
                    self.seen += 1;
                    self.active.insert(id, c.clone());
                    out.push(Report::Present {
                        clash: c,
                        repeat: false,
                    });
                }
            }
        }
        out
    }

    /// The clashes going on, by participant id.
    pub fn active(&self) -> impl Iterator<Item = &Clash> + '_ {
        self.active.values()
    }

    /// Nodes the other participants announce (any name).
    pub fn other_nodes(&self) -> usize {
        self.announced.values().map(Vec::len).sum()
    }

    /// Clashes begun since the start.
    pub fn seen(&self) -> u64 {
        self.seen
    }

    /// The `<node>: node name` status: ERROR while another node has this name, with each
    /// other participant's identity; OK otherwise.
    pub fn status(&self, now: Duration, hardware_id: &str) -> DiagnosticStatus {
        let n = self.active.len();
        let (level, message) = match self.active.values().next() {
            None => (
                DiagnosticStatus::OK,
                format!("no other node named {}", self.fqn),
            ),
            Some(c) if n == 1 => (
                DiagnosticStatus::ERROR,
                format!("another node named {}: {}", self.fqn, c.describe()),
            ),
            Some(_) => (
                DiagnosticStatus::ERROR,
                format!("{n} other nodes named {}", self.fqn),
            ),
        };
        let mut values = vec![
            KeyValue::new("other_nodes_in_graph", self.other_nodes()),
            KeyValue::new("duplicates", n),
            KeyValue::new("duplicates_seen_total", self.seen),
        ];
        for (i, c) in self.active.values().enumerate() {
            let k = |f: &str| format!("duplicate.{i}.{f}");
            values.push(KeyValue::new(k("participant"), guid_prefix(&c.participant)));
            values.push(KeyValue::new(
                k("vendor"),
                vendor(&c.participant).unwrap_or("unknown"),
            ));
            if let Some(pid) = fast_dds_pid_low16(&c.participant) {
                values.push(KeyValue::new(k("pid_low16"), pid));
            }
            values.push(KeyValue::new(
                k("host"),
                if c.detail.hosts.is_empty() {
                    "unknown".to_string()
                } else {
                    c.detail.hosts.join(", ")
                },
            ));
            values.push(KeyValue::new(
                k("for_s"),
                format!("{:.1}", now.saturating_sub(c.since).as_secs_f64()),
            ));
        }
        DiagnosticStatus {
            level,
            name: format!("{}: node name", self.fqn),
            message,
            hardware_id: hardware_id.to_string(),
            values,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OWN: ParticipantId = [0x01, 0x12, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 0, 0, 1, 0xc1];
    // A Fast DDS participant of a process whose pid ends in 0x1092 = 4242.
    const FAST: ParticipantId = [
        0x01, 0x0f, 0xaa, 0xbb, 0x92, 0x10, 0xd4, 0xec, 1, 0, 0, 0, 0, 0, 1, 0xc1,
    ];
    const RUST: ParticipantId = [0x01, 0x12, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 0, 0, 1, 0xc1];

    fn s(secs: f64) -> Duration {
        Duration::from_secs_f64(secs)
    }

    fn watch() -> NameClashWatch {
        NameClashWatch::new("/pta_walker", OWN, s(5.0))
    }

    #[test]
    fn fully_qualified_names_follow_rcl() {
        assert_eq!(fully_qualified_name("/", "pta_walker"), "/pta_walker");
        assert_eq!(fully_qualified_name("", "pta_walker"), "/pta_walker");
        assert_eq!(
            fully_qualified_name("/robot1", "pta_walker"),
            "/robot1/pta_walker"
        );
        assert_eq!(fully_qualified_name("/a/b/", "n"), "/a/b/n");
    }

    #[test]
    fn participant_identity_from_the_guid_prefix() {
        assert_eq!(guid_prefix(&FAST), "01.0f.aa.bb.92.10.d4.ec.01.00.00.00");
        assert_eq!(vendor(&FAST), Some("eProsima Fast DDS"));
        assert_eq!(fast_dds_pid_low16(&FAST), Some(4242));
        assert_eq!(vendor(&RUST), Some("RustDDS"));
        assert_eq!(fast_dds_pid_low16(&RUST), None);
        assert_eq!(vendor(&[0u8; 16]), None);
    }

    #[test]
    fn the_same_name_elsewhere_is_a_clash_other_names_are_not() {
        let mut w = watch();
        w.announce(RUST, [("/", "other"), ("/robot1", "pta_walker")]);
        assert!(w.update(s(0.0)).is_empty());
        let st = w.status(s(0.0), "hw");
        assert_eq!(st.level, DiagnosticStatus::OK);
        assert!(st
            .values
            .iter()
            .any(|v| v.key == "other_nodes_in_graph" && v.value == "2"));
        w.announce(FAST, [("/", "talker"), ("/", "pta_walker")]);
        let r = w.update(s(1.0));
        assert_eq!(r.len(), 1);
        assert!(r[0].is_error());
        let m = r[0].message("/pta_walker", s(1.0));
        assert!(m.starts_with("another node named /pta_walker is in the ROS graph: DDS participant 01.0f.aa.bb.92.10.d4.ec.01.00.00.00 (eProsima Fast DDS)"), "{m}");
        assert!(m.contains("-r __node:=NAME"), "{m}");
        assert_eq!(w.clashing().collect::<Vec<_>>(), vec![&FAST]);
    }

    #[test]
    fn the_own_participant_is_never_a_clash() {
        let mut w = watch();
        w.announce(OWN, [("/", "pta_walker")]);
        assert!(w.update(s(0.0)).is_empty());
        assert_eq!(w.known().count(), 0);
        assert_eq!(w.status(s(0.0), "hw").level, DiagnosticStatus::OK);
    }

    #[test]
    fn repeated_at_the_bounded_rate_while_it_lasts_then_info_when_it_leaves() {
        let mut w = watch();
        w.announce(FAST, [("/", "pta_walker")]);
        let mut errors = Vec::new();
        // polled ten times a second for 12 s: an ERROR at 0, 5 and 10 s
        for i in 0..=120 {
            let now = s(i as f64 * 0.1);
            for r in w.update(now) {
                assert!(r.is_error());
                errors.push((now, r));
            }
        }
        let times: Vec<f64> = errors.iter().map(|(t, _)| t.as_secs_f64()).collect();
        assert_eq!(times.len(), 3, "{times:?}");
        assert!(
            (times[1] - 5.0).abs() < 0.11 && (times[2] - 10.0).abs() < 0.11,
            "{times:?}"
        );
        assert!(matches!(errors[0].1, Report::Present { repeat: false, .. }));
        assert!(matches!(errors[1].1, Report::Present { repeat: true, .. }));
        assert!(errors[1]
            .1
            .message("/pta_walker", s(5.0))
            .contains("(still there after 5 s)"));
        let st = w.status(s(12.0), "dany_walker");
        assert_eq!(st.level, DiagnosticStatus::ERROR);
        assert_eq!(st.name, "/pta_walker: node name");
        assert_eq!(st.hardware_id, "dany_walker");
        let kv = |k: &str| {
            st.values
                .iter()
                .find(|v| v.key == k)
                .map(|v| v.value.clone())
        };
        assert_eq!(kv("duplicates").as_deref(), Some("1"));
        assert_eq!(
            kv("duplicate.0.participant").as_deref(),
            Some("01.0f.aa.bb.92.10.d4.ec.01.00.00.00")
        );
        assert_eq!(kv("duplicate.0.pid_low16").as_deref(), Some("4242"));
        assert_eq!(kv("duplicate.0.for_s").as_deref(), Some("12.0"));

        // it renames itself: the next announcement has no /pta_walker
        w.announce(FAST, [("/", "pta_walker_2")]);
        let r = w.update(s(12.5));
        assert_eq!(r.len(), 1);
        assert!(!r[0].is_error());
        let m = r[0].message("/pta_walker", s(12.5));
        assert!(m.starts_with("the other node named /pta_walker has left the ROS graph: DDS participant 01.0f.aa.bb"), "{m}");
        assert!(m.ends_with("(it was there 12.5 s)"), "{m}");
        assert!(w.update(s(20.0)).is_empty());
        let st = w.status(s(20.0), "hw");
        assert_eq!(st.level, DiagnosticStatus::OK);
        assert_eq!(st.message, "no other node named /pta_walker");
        assert_eq!(w.seen(), 1);
    }

    #[test]
    fn an_empty_announcement_or_a_lost_participant_ends_it() {
        let mut w = watch();
        w.announce(FAST, [("/", "pta_walker")]);
        w.announce(RUST, [("/", "pta_walker")]);
        assert_eq!(w.update(s(0.0)).len(), 2);
        assert!(w
            .status(s(0.0), "hw")
            .message
            .starts_with("2 other nodes named /pta_walker"));
        w.announce(FAST, std::iter::empty());
        let r = w.update(s(1.0));
        assert!(matches!(&r[..], [Report::Left { clash, .. }] if clash.participant == FAST));
        w.retain_alive(|id| *id != RUST);
        let r = w.update(s(2.0));
        assert!(matches!(&r[..], [Report::Left { clash, .. }] if clash.participant == RUST));
        assert_eq!(w.known().count(), 0);
        // back again: a second clash
        w.announce(RUST, [("/", "pta_walker")]);
        assert!(matches!(
            &w.update(s(3.0))[..],
            [Report::Present { repeat: false, .. }]
        ));
        assert_eq!(w.seen(), 3);
    }

    #[test]
    fn hosts_are_reported_when_known() {
        let mut w = watch();
        w.announce(RUST, [("/", "pta_walker")]);
        w.set_detail(
            RUST,
            PeerDetail {
                hosts: vec!["127.0.0.1".into()],
            },
        );
        let r = w.update(s(0.0));
        assert!(r[0]
            .message("/pta_walker", s(0.0))
            .contains("(RustDDS, host 127.0.0.1)"));
        let st = w.status(s(0.0), "hw");
        assert!(st
            .values
            .iter()
            .any(|v| v.key == "duplicate.0.host" && v.value == "127.0.0.1"));
        // a detail for a participant that announced nothing is not kept
        w.set_detail(FAST, PeerDetail::default());
        assert_eq!(w.known().count(), 1);
    }
}
