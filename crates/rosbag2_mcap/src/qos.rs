//! QoS profiles as rosbag2 stores them: the YAML list in the channel metadata key
//! `offered_qos_profiles` and in `metadata.yaml` (bag format version 9: policies as strings,
//! durations as `{sec, nsec}`, "not set" durations as the RMW infinite duration).

use std::fmt::Write as _;
use yaml_rust2::{Yaml, YamlLoader};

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

/// One profile of the list, read from its YAML mapping.
struct YamlQos<'a>(&'a Yaml);

/// A policy as rosbag2 writes it: a string (format 9) or the rmw enum value (format <= 8).
fn policy(v: &Yaml) -> (Option<&str>, Option<u64>) {
    (v.as_str(), v.as_i64().and_then(|i| u64::try_from(i).ok()))
}

impl<'a> YamlQos<'a> {
    fn field(&self, key: &str) -> Result<&'a Yaml, String> {
        let v = &self.0[key];
        if v.is_badvalue() {
            Err(format!("missing field `{key}`"))
        } else {
            Ok(v)
        }
    }

    fn uint(v: &Yaml, key: &str) -> Result<u64, String> {
        v.as_i64()
            .and_then(|i| u64::try_from(i).ok())
            .ok_or_else(|| format!("{key}: expected a non-negative integer"))
    }

    fn duration(&self, key: &str) -> Result<QosDuration, String> {
        let d = self.field(key)?;
        Ok(QosDuration {
            sec: Self::uint(&d["sec"], &format!("{key}.sec"))?,
            nsec: Self::uint(&d["nsec"], &format!("{key}.nsec"))?,
        })
    }

    fn into_profile(self) -> Result<QosProfile, String> {
        let depth = u32::try_from(Self::uint(self.field("depth")?, "depth")?)
            .map_err(|_| "depth: out of range".to_string())?;
        let avoid = self
            .field("avoid_ros_namespace_conventions")?
            .as_bool()
            .ok_or("avoid_ros_namespace_conventions: expected a bool")?;
        let history = match policy(self.field("history")?) {
            (Some("system_default"), _) | (_, Some(0)) => History::SystemDefault,
            (Some("keep_last"), _) | (_, Some(1)) => History::KeepLast,
            (Some("keep_all"), _) | (_, Some(2)) => History::KeepAll,
            _ => History::Unknown,
        };
        let reliability = match policy(self.field("reliability")?) {
            (Some("system_default"), _) | (_, Some(0)) => Reliability::SystemDefault,
            (Some("reliable"), _) | (_, Some(1)) => Reliability::Reliable,
            (Some("best_effort"), _) | (_, Some(2)) => Reliability::BestEffort,
            (Some("best_available"), _) | (_, Some(4)) => Reliability::BestAvailable,
            _ => Reliability::Unknown,
        };
        let durability = match policy(self.field("durability")?) {
            (Some("system_default"), _) | (_, Some(0)) => Durability::SystemDefault,
            (Some("transient_local"), _) | (_, Some(1)) => Durability::TransientLocal,
            (Some("volatile"), _) | (_, Some(2)) => Durability::Volatile,
            (Some("best_available"), _) | (_, Some(4)) => Durability::BestAvailable,
            _ => Durability::Unknown,
        };
        let liveliness = match policy(self.field("liveliness")?) {
            (Some("system_default"), _) | (_, Some(0)) => Liveliness::SystemDefault,
            (Some("automatic"), _) | (_, Some(1)) => Liveliness::Automatic,
            (Some("manual_by_topic"), _) | (_, Some(3)) => Liveliness::ManualByTopic,
            (Some("best_available"), _) | (_, Some(5)) => Liveliness::BestAvailable,
            _ => Liveliness::Unknown,
        };
        Ok(QosProfile {
            history,
            depth,
            reliability,
            durability,
            deadline: self.duration("deadline")?,
            lifespan: self.duration("lifespan")?,
            liveliness,
            liveliness_lease_duration: self.duration("liveliness_lease_duration")?,
            avoid_ros_namespace_conventions: avoid,
        })
    }
}

/// Parses an `offered_qos_profiles` YAML list (as written by rosbag2 or by us).
pub fn parse_offered_qos_profiles(yaml: &str) -> Result<Vec<QosProfile>, String> {
    if yaml.trim().is_empty() {
        return Ok(Vec::new());
    }
    let docs = YamlLoader::load_from_str(yaml).map_err(|e| e.to_string())?;
    let Some(Yaml::Array(list)) = docs.first() else {
        return Err("offered_qos_profiles: expected a list of profiles".to_string());
    };
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            YamlQos(p)
                .into_profile()
                .map_err(|e| format!("offered_qos_profiles[{i}]: {e}"))
        })
        .collect()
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
