//! Recovery of a bag whose writer was killed before `finish()`: the MCAP file then ends
//! after its last flushed chunk (perhaps with a partial record after it), without summary or
//! footer, and `metadata.yaml` is missing. Streaming readers read such a file as it is;
//! readers that need the footer (rosbags) or `metadata.yaml` need this step first.

use std::collections::{BTreeMap, HashMap};
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::read::Options;
use mcap::records::Record;

use super::error::RecordError;
use super::metadata::{BagInfo, FileInfo, TopicInfo, BAG_FORMAT_VERSION};
use super::qos::parse_offered_qos_profiles;
use super::writer::{write_metadata_yaml, BagOptions, BagSummary};

/// The Metadata record [`recover`] adds to a recovered bag (keys `from`, `messages`).
pub const RECOVERED_METADATA: &str = "recovered";

/// What [`recover`] did.
#[derive(Debug, Clone)]
pub struct RecoveryReport {
    /// The bag as it is now (complete, with `metadata.yaml`).
    pub summary: BagSummary,
    /// The MCAP file already had its summary and footer; it was left as it was.
    pub was_complete: bool,
    /// Where the original, truncated file was kept (None when it was complete).
    pub truncated_copy: Option<PathBuf>,
    /// Bytes at the end of the truncated file that held no complete record.
    pub bytes_discarded: u64,
}

pub(crate) fn find_mcap(dir: &Path) -> Result<PathBuf, RecordError> {
    let stem = dir.file_name().and_then(|s| s.to_str()).unwrap_or("");
    let preferred = dir.join(format!("{stem}_0.mcap"));
    if preferred.is_file() {
        return Ok(preferred);
    }
    let entries =
        fs::read_dir(dir).map_err(|e| RecordError::io("cannot read directory", dir, e))?;
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| RecordError::io("cannot read directory", dir, e))?;
        let p = entry.path();
        if p.extension().is_some_and(|x| x == "mcap") {
            found.push(p);
        }
    }
    found.sort();
    found.into_iter().next().ok_or_else(|| RecordError::Read {
        path: dir.to_path_buf(),
        reason: "no .mcap file in the bag directory".into(),
    })
}

#[derive(Default)]
struct Scan<'a> {
    schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    channels: BTreeMap<u16, mcap::records::Channel>,
    messages: Vec<(mcap::records::MessageHeader, std::borrow::Cow<'a, [u8]>)>,
    /// Metadata records other than `rosbag2` (the node's parameters and robot, parameter
    /// changes), each with the number of messages before it: replay needs them in place.
    metadata: Vec<(usize, mcap::records::Metadata)>,
    rosbag2_distro: Option<String>,
}

fn scan(buf: &[u8]) -> Scan<'_> {
    let mut s = Scan::default();
    let Ok(reader) = mcap::read::ChunkFlattener::new_with_options(
        buf,
        Options::IgnoreEndMagic | Options::ValidateChunkCrcs,
    ) else {
        return s;
    };
    for rec in reader {
        match rec {
            Ok(Record::Schema { header, data }) => {
                s.schemas
                    .insert(header.id, (header.name, header.encoding, data.into_owned()));
            }
            Ok(Record::Channel(c)) => {
                s.channels.insert(c.id, c);
            }
            Ok(Record::Message { header, data }) => s.messages.push((header, data)),
            Ok(Record::Metadata(m)) if m.name == "rosbag2" => {
                if let Some(y) = m.metadata.get("serialized_metadata") {
                    s.rosbag2_distro = y
                        .lines()
                        .find_map(|l| l.strip_prefix("ros_distro: "))
                        .map(|v| v.trim().trim_matches('"').to_string());
                }
            }
            Ok(Record::Metadata(m)) => s.metadata.push((s.messages.len(), m)),
            Ok(Record::DataEnd(_)) => break,
            Ok(_) => {}
            Err(_) => break,
        }
    }
    s
}

fn info_from_scan(scan: &Scan<'_>, file_name: &str, ros_distro: &str) -> BagInfo {
    let mut counts: HashMap<u16, u64> = HashMap::new();
    let mut first = u64::MAX;
    let mut last = 0u64;
    for (h, _) in &scan.messages {
        *counts.entry(h.channel_id).or_default() += 1;
        first = first.min(h.log_time);
        last = last.max(h.log_time);
    }
    let n = scan.messages.len() as u64;
    let (start, duration) = if n == 0 {
        (0, 0)
    } else {
        (first, last - first)
    };
    let topics = scan
        .channels
        .values()
        .map(|c| TopicInfo {
            name: c.topic.clone(),
            type_name: scan
                .schemas
                .get(&c.schema_id)
                .map(|s| s.0.clone())
                .unwrap_or_default(),
            serialization_format: c.message_encoding.clone(),
            offered_qos_profiles: c
                .metadata
                .get("offered_qos_profiles")
                .and_then(|y| parse_offered_qos_profiles(y).ok())
                .unwrap_or_default(),
            type_description_hash: c
                .metadata
                .get("topic_type_hash")
                .cloned()
                .unwrap_or_default(),
            message_count: counts.get(&c.id).copied().unwrap_or(0),
        })
        .collect();
    BagInfo {
        version: BAG_FORMAT_VERSION,
        storage_identifier: "mcap".into(),
        duration_ns: duration,
        starting_time_ns: start,
        message_count: n,
        topics,
        compression_format: String::new(),
        compression_mode: String::new(),
        relative_file_paths: vec![file_name.to_string()],
        files: vec![FileInfo {
            path: file_name.to_string(),
            starting_time_ns: start,
            duration_ns: duration,
            message_count: n,
        }],
        custom_data: BTreeMap::new(),
        ros_distro: scan
            .rosbag2_distro
            .clone()
            .unwrap_or_else(|| ros_distro.to_string()),
    }
}

/// Makes a killed recording a complete bag again. If the MCAP file has its summary, only a
/// missing `metadata.yaml` is written. Otherwise every complete record up to the first
/// damaged or partial one is kept: the file is renamed to `*.mcap.truncated` and a complete
/// MCAP file (same schemas, channels, messages and Metadata records in the same order; a
/// `rosbag2` Metadata record; summary) is
/// written in its place, then `metadata.yaml`.
pub fn recover(bag_dir: impl AsRef<Path>) -> Result<RecoveryReport, RecordError> {
    let dir = bag_dir.as_ref().to_path_buf();
    let mcap_path = find_mcap(&dir)?;
    let file_name = mcap_path
        .file_name()
        .and_then(|s| s.to_str())
        .unwrap_or_default()
        .to_string();
    let buf = fs::read(&mcap_path).map_err(|e| RecordError::io("cannot read", &mcap_path, e))?;
    let defaults = BagOptions::default();
    let complete = matches!(mcap::read::footer(&buf), Ok(f) if f.summary_start != 0)
        && matches!(mcap::Summary::read(&buf), Ok(Some(_)));
    let scanned = scan(&buf);
    let info = info_from_scan(&scanned, &file_name, &defaults.ros_distro);
    if complete {
        if !dir.join("metadata.yaml").exists() {
            write_metadata_yaml(&dir, &info)?;
        }
        return Ok(RecoveryReport {
            summary: BagSummary {
                dir,
                mcap_path,
                info,
            },
            was_complete: true,
            truncated_copy: None,
            bytes_discarded: 0,
        });
    }

    // Rewrite into a temporary file, then swap it in.
    let tmp = dir.join(format!(".{file_name}.recovering"));
    let file = File::create(&tmp).map_err(|e| RecordError::io("cannot create", &tmp, e))?;
    let mcap_err = |e| RecordError::mcap("cannot write", tmp.clone(), e);
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .library(concat!(
            "pta_walker ",
            env!("CARGO_PKG_VERSION"),
            " recover (mcap-rs)"
        ))
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .chunk_size(Some(defaults.chunk_size))
        .create(BufWriter::new(file))
        .map_err(mcap_err)?;
    let mut schema_map = HashMap::new();
    for (id, (name, encoding, data)) in &scanned.schemas {
        let new_id = w.add_schema(name, encoding, data).map_err(mcap_err)?;
        schema_map.insert(*id, new_id);
    }
    let mut channel_map = HashMap::new();
    for (id, c) in &scanned.channels {
        let schema_id = schema_map.get(&c.schema_id).copied().unwrap_or(0);
        let new_id = w
            .add_channel(schema_id, &c.topic, &c.message_encoding, &c.metadata)
            .map_err(mcap_err)?;
        channel_map.insert(*id, new_id);
    }
    let mut kept = 0u64;
    let mut metadata = scanned.metadata.iter().peekable();
    for (i, (h, data)) in scanned.messages.iter().enumerate() {
        while let Some((_, m)) = metadata.next_if(|(before, _)| *before <= i) {
            w.write_metadata(m).map_err(mcap_err)?;
        }
        let Some(&channel_id) = channel_map.get(&h.channel_id) else {
            continue;
        };
        let header = mcap::records::MessageHeader { channel_id, ..*h };
        w.write_to_known_channel(&header, data).map_err(mcap_err)?;
        kept += 1;
    }
    let mut info = info;
    if kept != info.message_count {
        // Messages of channels never declared are not kept; count what is in the file.
        info.message_count = kept;
        if let Some(f) = info.files.first_mut() {
            f.message_count = kept;
        }
    }
    for (_, m) in metadata {
        w.write_metadata(m).map_err(mcap_err)?;
    }
    // Says that the end of the recording was cut: its last messages may be incomplete (a
    // replay does not compare the last tick).
    let mut rec = BTreeMap::new();
    rec.insert("from".to_string(), format!("{file_name}.truncated"));
    rec.insert("messages".to_string(), kept.to_string());
    w.write_metadata(&mcap::records::Metadata {
        name: RECOVERED_METADATA.into(),
        metadata: rec,
    })
    .map_err(mcap_err)?;
    let mut md = BTreeMap::new();
    md.insert(
        "serialized_metadata".to_string(),
        info.serialized_metadata(),
    );
    w.write_metadata(&mcap::records::Metadata {
        name: "rosbag2".into(),
        metadata: md,
    })
    .map_err(mcap_err)?;
    w.finish().map_err(mcap_err)?;
    let mut out = w.into_inner();
    out.flush()
        .and_then(|_| out.get_ref().sync_all())
        .map_err(|e| RecordError::io("cannot write", &tmp, e))?;
    drop(out);

    let truncated = dir.join(format!("{file_name}.truncated"));
    fs::rename(&mcap_path, &truncated)
        .map_err(|e| RecordError::io("cannot rename", &mcap_path, e))?;
    fs::rename(&tmp, &mcap_path).map_err(|e| RecordError::io("cannot rename", &tmp, e))?;
    write_metadata_yaml(&dir, &info)?;
    let bytes_discarded = last_complete_record_end(&buf).map_or(0, |end| (buf.len() - end) as u64);
    Ok(RecoveryReport {
        summary: BagSummary {
            dir,
            mcap_path,
            info,
        },
        was_complete: false,
        truncated_copy: Some(truncated),
        bytes_discarded,
    })
}

/// Offset just past the last complete top-level record (opcode, u64 length, body).
fn last_complete_record_end(buf: &[u8]) -> Option<usize> {
    const MAGIC_LEN: usize = 8;
    if buf.len() < MAGIC_LEN {
        return None;
    }
    let mut pos = MAGIC_LEN;
    loop {
        let Some(len_bytes) = buf.get(pos + 1..pos + 9) else {
            return Some(pos);
        };
        let mut le = [0u8; 8];
        le.copy_from_slice(len_bytes);
        let len = u64::from_le_bytes(le);
        let end = (pos as u64)
            .checked_add(9)
            .and_then(|x| x.checked_add(len))?;
        if end > buf.len() as u64 {
            return Some(pos);
        }
        pos = end as usize;
    }
}
