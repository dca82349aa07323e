//! The rosbag2 bag information (format version 9), as rosbag2 writes it both into
//! `metadata.yaml` (under the key `rosbag2_bagfile_information`) and into the MCAP Metadata
//! record named `rosbag2` (key `serialized_metadata`, the same map without the outer key).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::qos::{write_qos_list, QosProfile};

/// Bag format version written (rosbag2 since Jazzy).
pub const BAG_FORMAT_VERSION: u32 = 9;

/// One topic of the bag with its message count.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    pub name: String,
    pub type_name: String,
    pub serialization_format: String,
    pub offered_qos_profiles: Vec<QosProfile>,
    pub type_description_hash: String,
    pub message_count: u64,
}

/// One storage file of the bag.
#[derive(Debug, Clone, PartialEq)]
pub struct FileInfo {
    pub path: String,
    pub starting_time_ns: u64,
    pub duration_ns: u64,
    pub message_count: u64,
}

/// The bag information of rosbag2 (`rosbag2_storage::BagMetadata`).
#[derive(Debug, Clone, PartialEq)]
pub struct BagInfo {
    pub version: u32,
    pub storage_identifier: String,
    pub duration_ns: u64,
    pub starting_time_ns: u64,
    pub message_count: u64,
    pub topics: Vec<TopicInfo>,
    pub compression_format: String,
    pub compression_mode: String,
    pub relative_file_paths: Vec<String>,
    pub files: Vec<FileInfo>,
    pub custom_data: BTreeMap<String, String>,
    pub ros_distro: String,
}

/// A YAML scalar: plain when that is unambiguous, else double-quoted.
fn scalar(s: &str) -> String {
    let plain_ok = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_/.-".contains(c))
        && s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '/' || c == '_')
        && !matches!(
            s.to_ascii_lowercase().as_str(),
            "true" | "false" | "yes" | "no" | "on" | "off" | "null" | "y" | "n"
        );
    if plain_ok {
        return s.to_string();
    }
    ros_args::quote(s, false)
}

impl BagInfo {
    /// The map of the bag information, every line indented by `ind`.
    fn write_map(&self, out: &mut String, ind: &str) {
        let _ = writeln!(out, "{ind}version: {}", self.version);
        let _ = writeln!(
            out,
            "{ind}storage_identifier: {}",
            scalar(&self.storage_identifier)
        );
        let _ = writeln!(
            out,
            "{ind}duration:\n{ind}  nanoseconds: {}",
            self.duration_ns
        );
        let _ = writeln!(
            out,
            "{ind}starting_time:\n{ind}  nanoseconds_since_epoch: {}",
            self.starting_time_ns
        );
        let _ = writeln!(out, "{ind}message_count: {}", self.message_count);
        if self.topics.is_empty() {
            let _ = writeln!(out, "{ind}topics_with_message_count: []");
        } else {
            let _ = writeln!(out, "{ind}topics_with_message_count:");
            for t in &self.topics {
                let _ = writeln!(out, "{ind}  - topic_metadata:");
                let i6 = format!("{ind}      ");
                let _ = writeln!(out, "{i6}name: {}", scalar(&t.name));
                let _ = writeln!(out, "{i6}type: {}", scalar(&t.type_name));
                let _ = writeln!(
                    out,
                    "{i6}serialization_format: {}",
                    scalar(&t.serialization_format)
                );
                if t.offered_qos_profiles.is_empty() {
                    let _ = writeln!(out, "{i6}offered_qos_profiles: []");
                } else {
                    let _ = writeln!(out, "{i6}offered_qos_profiles:");
                    write_qos_list(out, &t.offered_qos_profiles, &format!("{i6}  "));
                }
                let _ = writeln!(
                    out,
                    "{i6}type_description_hash: {}",
                    scalar(&t.type_description_hash)
                );
                let _ = writeln!(out, "{ind}    message_count: {}", t.message_count);
            }
        }
        let _ = writeln!(
            out,
            "{ind}compression_format: {}",
            scalar(&self.compression_format)
        );
        let _ = writeln!(
            out,
            "{ind}compression_mode: {}",
            scalar(&self.compression_mode)
        );
        if self.relative_file_paths.is_empty() {
            let _ = writeln!(out, "{ind}relative_file_paths: []");
        } else {
            let _ = writeln!(out, "{ind}relative_file_paths:");
            for p in &self.relative_file_paths {
                let _ = writeln!(out, "{ind}  - {}", scalar(p));
            }
        }
        if self.files.is_empty() {
            let _ = writeln!(out, "{ind}files: []");
        } else {
            let _ = writeln!(out, "{ind}files:");
            for f in &self.files {
                let _ = writeln!(out, "{ind}  - path: {}", scalar(&f.path));
                let _ = writeln!(
                    out,
                    "{ind}    starting_time:\n{ind}      nanoseconds_since_epoch: {}",
                    f.starting_time_ns
                );
                let _ = writeln!(
                    out,
                    "{ind}    duration:\n{ind}      nanoseconds: {}",
                    f.duration_ns
                );
                let _ = writeln!(out, "{ind}    message_count: {}", f.message_count);
            }
        }
        if self.custom_data.is_empty() {
            let _ = writeln!(out, "{ind}custom_data: ~");
        } else {
            let _ = writeln!(out, "{ind}custom_data:");
            for (k, v) in &self.custom_data {
                let _ = writeln!(out, "{ind}  {}: {}", scalar(k), scalar(v));
            }
        }
        let _ = writeln!(out, "{ind}ros_distro: {}", scalar(&self.ros_distro));
    }

    /// The text of `metadata.yaml`.
    pub fn metadata_yaml(&self) -> String {
        let mut s = String::from("rosbag2_bagfile_information:\n");
        self.write_map(&mut s, "  ");
        s
    }

    /// The value of `serialized_metadata` in the MCAP `rosbag2` Metadata record.
    pub fn serialized_metadata(&self) -> String {
        let mut s = String::new();
        self.write_map(&mut s, "");
        s.truncate(s.trim_end().len());
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalars() {
        assert_eq!(scalar("/foot_pressure/left"), "/foot_pressure/left");
        assert_eq!(scalar(""), "\"\"");
        assert_eq!(scalar("true"), "\"true\"");
        assert_eq!(scalar("a b"), "\"a b\"");
        assert_eq!(scalar("0123"), "\"0123\"");
    }
}
