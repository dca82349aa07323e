//! QoS profiles as rosbag2 stores them: the YAML list in the channel metadata key
//! `offered_qos_profiles` and in `metadata.yaml` (bag format version 9: policies as strings,
//! durations as `{sec, nsec}`, "not set" durations as the RMW infinite duration).

use std::fmt::Write as _;

/// History policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum History {
    SystemDefault,
    KeepLast,
    KeepAll,
    Unknown,
}

/// Reliability policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reliability {
    SystemDefault,
    Reliable,
    BestEffort,
    BestAvailable,
    Unknown,
}

/// Durability policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    SystemDefault,
    TransientLocal,
    Volatile,
    BestAvailable,
    Unknown,
}

/// Liveliness policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Liveliness {
    SystemDefault,
    Automatic,
    ManualByTopic,
    BestAvailable,
    Unknown,
}

impl History {
    fn as_str(self) -> &'static str {
        match self {
            History::SystemDefault => "system_default",
            History::KeepLast => "keep_last",
            History::KeepAll => "keep_all",
            History::Unknown => "unknown",
        }
    }
}

impl Reliability {
    fn as_str(self) -> &'static str {
        match self {
            Reliability::SystemDefault => "system_default",
            Reliability::Reliable => "reliable",
            Reliability::BestEffort => "best_effort",
            Reliability::BestAvailable => "best_available",
            Reliability::Unknown => "unknown",
        }
    }
}

impl Durability {
    fn as_str(self) -> &'static str {
        match self {
            Durability::SystemDefault => "system_default",
            Durability::TransientLocal => "transient_local",
            Durability::Volatile => "volatile",
            Durability::BestAvailable => "best_available",
            Durability::Unknown => "unknown",
        }
    }
}

impl Liveliness {
    fn as_str(self) -> &'static str {
        match self {
            Liveliness::SystemDefault => "system_default",
            Liveliness::Automatic => "automatic",
            Liveliness::ManualByTopic => "manual_by_topic",
            Liveliness::BestAvailable => "best_available",
            Liveliness::Unknown => "unknown",
        }
    }
}

/// A QoS duration (`rmw_time_t`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QosDuration {
    pub sec: u64,
    pub nsec: u64,
}

impl QosDuration {
    /// `RMW_DURATION_INFINITE`, what DDS reports for a duration that is not set.
    pub const INFINITE: QosDuration = QosDuration {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };
}

/// One offered QoS profile of a topic's publisher.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QosProfile {
    pub history: History,
    pub depth: u32,
    pub reliability: Reliability,
    pub durability: Durability,
    pub deadline: QosDuration,
    pub lifespan: QosDuration,
    pub liveliness: Liveliness,
    pub liveliness_lease_duration: QosDuration,
    pub avoid_ros_namespace_conventions: bool,
}

impl QosProfile {
    /// Reliable, volatile, keep last `depth`.
    pub fn reliable(depth: u32) -> Self {
        QosProfile {
            history: History::KeepLast,
            depth,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            deadline: QosDuration::INFINITE,
            lifespan: QosDuration::INFINITE,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: QosDuration::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }

    /// Best effort, volatile, keep last `depth`.
    pub fn best_effort(depth: u32) -> Self {
        QosProfile {
            reliability: Reliability::BestEffort,
            ..Self::reliable(depth)
        }
    }

    /// The same profile with another durability.
    pub fn with_durability(self, durability: Durability) -> Self {
        QosProfile { durability, ..self }
    }

    /// Block-style YAML of this profile as one list item, every line indented by `indent`.
    fn write_item(&self, out: &mut String, indent: &str) {
        let dur = |out: &mut String, key: &str, d: QosDuration| {
            let _ = write!(
                out,
                "{indent}  {key}:\n{indent}    sec: {}\n{indent}    nsec: {}\n",
                d.sec, d.nsec
            );
        };
        let _ = write!(
            out,
            "{indent}- history: {}\n{indent}  depth: {}\n{indent}  reliability: {}\n\
             {indent}  durability: {}\n",
            self.history.as_str(),
            self.depth,
            self.reliability.as_str(),
            self.durability.as_str()
        );
        dur(out, "deadline", self.deadline);
        dur(out, "lifespan", self.lifespan);
        let _ = writeln!(out, "{indent}  liveliness: {}", self.liveliness.as_str());
        dur(
            out,
            "liveliness_lease_duration",
            self.liveliness_lease_duration,
        );
        let _ = writeln!(
            out,
            "{indent}  avoid_ros_namespace_conventions: {}",
            self.avoid_ros_namespace_conventions
        );
    }
}

/// The YAML list rosbag2 writes into a channel's `offered_qos_profiles` metadata
/// (yaml-cpp `YAML::Dump` of the list: block style, no trailing newline; `[]` when empty).
pub fn offered_qos_profiles_yaml(profiles: &[QosProfile]) -> String {
    if profiles.is_empty() {
        return "[]".to_string();
    }
    let mut s = String::new();
    for p in profiles {
        p.write_item(&mut s, "");
    }
    s.truncate(s.trim_end().len());
    s
}

/// The same list nested in a YAML document at `indent` (for metadata.yaml).
pub(crate) fn write_qos_list(out: &mut String, profiles: &[QosProfile], indent: &str) {
    for p in profiles {
        p.write_item(out, indent);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_of_reliable_profile() {
        let y = offered_qos_profiles_yaml(&[QosProfile::reliable(10)]);
        let expected = "- history: keep_last\n  depth: 10\n  reliability: reliable\n  \
            durability: volatile\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n  \
            lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: automatic\n  \
            liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n  \
            avoid_ros_namespace_conventions: false";
        assert_eq!(y, expected);
        assert_eq!(offered_qos_profiles_yaml(&[]), "[]");
    }
}

#[derive(serde::Deserialize)]
struct YamlDuration {
    sec: u64,
    nsec: u64,
}

#[derive(serde::Deserialize)]
struct YamlQos {
    history: serde_yaml_ng::Value,
    depth: u32,
    reliability: serde_yaml_ng::Value,
    durability: serde_yaml_ng::Value,
    deadline: YamlDuration,
    lifespan: YamlDuration,
    liveliness: serde_yaml_ng::Value,
    liveliness_lease_duration: YamlDuration,
    avoid_ros_namespace_conventions: bool,
}

/// A policy as rosbag2 writes it: a string (format 9) or the rmw enum value (format <= 8).
fn policy(v: &serde_yaml_ng::Value) -> (Option<&str>, Option<u64>) {
    (v.as_str(), v.as_u64())
}

impl YamlQos {
    fn into_profile(self) -> QosProfile {
        let d = |x: YamlDuration| QosDuration {
            sec: x.sec,
            nsec: x.nsec,
        };
        let history = match policy(&self.history) {
            (Some("system_default"), _) | (_, Some(0)) => History::SystemDefault,
            (Some("keep_last"), _) | (_, Some(1)) => History::KeepLast,
            (Some("keep_all"), _) | (_, Some(2)) => History::KeepAll,
            _ => History::Unknown,
        };
        let reliability = match policy(&self.reliability) {
            (Some("system_default"), _) | (_, Some(0)) => Reliability::SystemDefault,
            (Some("reliable"), _) | (_, Some(1)) => Reliability::Reliable,
            (Some("best_effort"), _) | (_, Some(2)) => Reliability::BestEffort,
            (Some("best_available"), _) | (_, Some(4)) => Reliability::BestAvailable,
            _ => Reliability::Unknown,
        };
        let durability = match policy(&self.durability) {
            (Some("system_default"), _) | (_, Some(0)) => Durability::SystemDefault,
            (Some("transient_local"), _) | (_, Some(1)) => Durability::TransientLocal,
            (Some("volatile"), _) | (_, Some(2)) => Durability::Volatile,
            (Some("best_available"), _) | (_, Some(4)) => Durability::BestAvailable,
            _ => Durability::Unknown,
        };
        let liveliness = match policy(&self.liveliness) {
            (Some("system_default"), _) | (_, Some(0)) => Liveliness::SystemDefault,
            (Some("automatic"), _) | (_, Some(1)) => Liveliness::Automatic,
            (Some("manual_by_topic"), _) | (_, Some(3)) => Liveliness::ManualByTopic,
            (Some("best_available"), _) | (_, Some(5)) => Liveliness::BestAvailable,
            _ => Liveliness::Unknown,
        };
        QosProfile {
            history,
            depth: self.depth,
            reliability,
            durability,
            deadline: d(self.deadline),
            lifespan: d(self.lifespan),
            liveliness,
            liveliness_lease_duration: d(self.liveliness_lease_duration),
            avoid_ros_namespace_conventions: self.avoid_ros_namespace_conventions,
        }
    }
}

/// Parses an `offered_qos_profiles` YAML list (as written by rosbag2 or by us).
pub fn parse_offered_qos_profiles(yaml: &str) -> Result<Vec<QosProfile>, String> {
    if yaml.trim().is_empty() {
        return Ok(Vec::new());
    }
    let list: Vec<YamlQos> = serde_yaml_ng::from_str(yaml).map_err(|e| e.to_string())?;
    Ok(list.into_iter().map(YamlQos::into_profile).collect())
}

#[cfg(test)]
mod parse_tests {
    use super::*;

    #[test]
    fn round_trip() {
        let ps = vec![
            QosProfile::reliable(10),
            QosProfile::best_effort(5).with_durability(Durability::TransientLocal),
        ];
        let y = offered_qos_profiles_yaml(&ps);
        assert_eq!(parse_offered_qos_profiles(&y).unwrap(), ps);
        assert_eq!(parse_offered_qos_profiles("[]").unwrap(), vec![]);
    }
}
