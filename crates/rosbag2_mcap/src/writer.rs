//! [`BagWriter`]: a rosbag2 bag (a directory with one MCAP file and `metadata.yaml`) written
//! the way `ros2 bag record` writes it, with a time-based flush so that a killed process leaves
//! a file readable up to its last flushed chunk.

use std::collections::{BTreeMap, HashMap};
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::error::RecordError;
use super::metadata::{BagInfo, FileInfo, TopicInfo, BAG_FORMAT_VERSION};
use super::msgdef::TypeRegistry;
use super::qos::{offered_qos_profiles_yaml, QosProfile};

/// Chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// Uncompressed chunks: what `ros2 bag record` writes by default.
    None,
    /// zstd chunks (rosbag2's `zstd_fast` preset uses it too).
    Zstd,
    /// lz4 chunks.
    Lz4,
}

/// How the bag is written.
#[derive(Debug, Clone)]
pub struct BagOptions {
    /// Chunk compression (default zstd; single-threaded, on the writer's thread).
    pub compression: Compression,
    /// Target uncompressed chunk size in bytes (default 768 KiB, as rosbag2's MCAP writer).
    pub chunk_size: u64,
    /// The open chunk is closed and written out at least this often (default 1 s).
    pub flush_interval: Duration,
    /// `fsync` the file after each flush, so flushed chunks survive a power cut too
    /// (default true; a flush already survives a killed process without it).
    pub sync_on_flush: bool,
    /// `ros_distro` written into the bag information (default `kilted`).
    pub ros_distro: String,
    /// The message definitions that schemas and type hashes come from.
    pub registry: TypeRegistry,
}

impl Default for BagOptions {
    fn default() -> Self {
        BagOptions {
            compression: Compression::Zstd,
            chunk_size: 768 * 1024,
            flush_interval: Duration::from_secs(1),
            sync_on_flush: true,
            ros_distro: "kilted".to_string(),
            registry: TypeRegistry::builtin(),
        }
    }
}

/// A topic to record.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicSpec {
    /// Fully resolved topic name, e.g. `/walker/joint_trajectory`.
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// The QoS profiles the topic's publishers offer.
    pub offered_qos: Vec<QosProfile>,
    /// RIHS01 type hash; `None`: computed from the registry's definition.
    pub type_hash: Option<String>,
}

impl TopicSpec {
    /// A topic with one publisher's QoS and a computed type hash.
    pub fn new(name: impl Into<String>, type_name: impl Into<String>, qos: QosProfile) -> Self {
        TopicSpec {
            name: name.into(),
            type_name: type_name.into(),
            offered_qos: vec![qos],
            type_hash: None,
        }
    }
}

/// Handle of a registered topic (its MCAP channel id).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TopicId(pub(crate) u16);

impl TopicId {
    /// The MCAP channel id.
    pub fn channel_id(self) -> u16 {
        self.0
    }
}

#[derive(Debug)]
struct TopicState {
    id: TopicId,
    info: TopicInfo,
}

/// What a finished bag holds.
#[derive(Debug, Clone)]
pub struct BagSummary {
    /// The bag directory.
    pub dir: PathBuf,
    /// The MCAP file in it.
    pub mcap_path: PathBuf,
    /// The bag information written to `metadata.yaml` and the `rosbag2` Metadata record.
    pub info: BagInfo,
}

type McapWriter = mcap::Writer<BufWriter<File>>;

/// Writes one rosbag2 MCAP bag. Not thread-safe by itself: use [`super::Recorder`] to write
/// from a control loop.
pub struct BagWriter {
    dir: PathBuf,
    mcap_path: PathBuf,
    file_name: String,
    writer: Option<McapWriter>,
    /// A second handle on the same open file, for `fsync`.
    sync_file: File,
    options: BagOptions,
    topics: Vec<TopicState>,
    by_name: HashMap<String, TopicId>,
    schema_ids: BTreeMap<String, u16>,
    last_flush: Instant,
    dirty: bool,
    first_log_time: Option<u64>,
    last_log_time: u64,
    message_count: u64,
    failed: Option<String>,
}

impl std::fmt::Debug for BagWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BagWriter")
            .field("mcap_path", &self.mcap_path)
            .field("topics", &self.topics)
            .field("message_count", &self.message_count)
            .field("failed", &self.failed)
            .finish()
    }
}

impl BagWriter {
    /// Creates the bag directory `dir` (it must not exist; parents are created) and in it
    /// `<dir name>_0.mcap`, as `ros2 bag record -o dir -s mcap` does.
    pub fn create(dir: impl AsRef<Path>, options: BagOptions) -> Result<Self, RecordError> {
        let dir = dir.as_ref().to_path_buf();
        let stem = dir
            .file_name()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty() && *s != "." && *s != "..")
            .ok_or_else(|| RecordError::BadPath(dir.clone()))?
            .to_string();
        if dir.exists() {
            return Err(RecordError::AlreadyExists(dir));
        }
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent)
                .map_err(|e| RecordError::io("cannot create directory", parent, e))?;
        }
        fs::create_dir(&dir).map_err(|e| match e.kind() {
            std::io::ErrorKind::AlreadyExists => RecordError::AlreadyExists(dir.clone()),
            _ => RecordError::io("cannot create bag directory", &dir, e),
        })?;
        let file_name = format!("{stem}_0.mcap");
        let mcap_path = dir.join(&file_name);
        Self::open_file(dir, mcap_path, file_name, options)
    }

    fn open_file(
        dir: PathBuf,
        mcap_path: PathBuf,
        file_name: String,
        options: BagOptions,
    ) -> Result<Self, RecordError> {
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&mcap_path)
            .map_err(|e| RecordError::io("cannot create", &mcap_path, e))?;
        let sync_file = file
            .try_clone()
            .map_err(|e| RecordError::io("cannot duplicate handle of", &mcap_path, e))?;
        let compression = match options.compression {
            Compression::None => None,
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
        };
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!(
                "pta_walker ",
                env!("CARGO_PKG_VERSION"),
                " (mcap-rs)"
            ))
            .compression(compression)
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size))
            // Build each chunk in memory and write it with one write: a killed process
            // leaves whole chunks behind, not a chunk with a placeholder header.
            .disable_seeking(true)
            .calculate_chunk_crcs(true)
            .create(BufWriter::with_capacity(256 * 1024, file))
            .map_err(|e| RecordError::mcap("cannot write header to", &mcap_path, e))?;
        Ok(BagWriter {
            dir,
            mcap_path,
            file_name,
            writer: Some(writer),
            sync_file,
            options,
            topics: Vec::new(),
            by_name: HashMap::new(),
            schema_ids: BTreeMap::new(),
            last_flush: Instant::now(),
            dirty: true,
            first_log_time: None,
            last_log_time: 0,
            message_count: 0,
            failed: None,
        })
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The MCAP file.
    pub fn mcap_path(&self) -> &Path {
        &self.mcap_path
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.message_count
    }

    /// The id of a registered topic.
    pub fn topic_id(&self, name: &str) -> Option<TopicId> {
        self.by_name.get(name).copied()
    }

    /// The registered topics, with their message counts so far.
    pub fn topics(&self) -> impl Iterator<Item = (TopicId, &TopicInfo)> {
        self.topics.iter().map(|t| (t.id, &t.info))
    }

    fn live_writer(&mut self) -> Result<&mut McapWriter, RecordError> {
        if let Some(msg) = &self.failed {
            return Err(RecordError::Stopped(msg.clone()));
        }
        match self.writer.as_mut() {
            Some(w) => Ok(w),
            None => Err(RecordError::Stopped("writer already finished".into())),
        }
    }

    /// Keeps the first error: after it, every call returns [`RecordError::Stopped`].
    fn fail(&mut self, e: RecordError) -> RecordError {
        if self.failed.is_none() {
            self.failed = Some(e.to_string());
        }
        e
    }

    /// Registers a topic: one schema per type (the `ros2msg` text of the type and its
    /// dependencies), one channel with message encoding `cdr` and the metadata
    /// `offered_qos_profiles` and `topic_type_hash`.
    pub fn add_topic(&mut self, spec: TopicSpec) -> Result<TopicId, RecordError> {
        if self.by_name.contains_key(&spec.name) {
            return Err(RecordError::DuplicateTopic(spec.name));
        }
        if self.topics.len() >= usize::from(u16::MAX - 1) {
            return Err(RecordError::TooManyTopics);
        }
        let registry = &self.options.registry;
        let type_hash = match &spec.type_hash {
            Some(h) => h.clone(),
            None => registry.type_hash(&spec.type_name)?,
        };
        let schema_text = registry.ros2msg_text(&spec.type_name)?;
        let path = self.mcap_path.clone();
        let schema_id = match self.schema_ids.get(&spec.type_name) {
            Some(id) => *id,
            None => {
                let w = self.live_writer()?;
                let id = match w.add_schema(&spec.type_name, "ros2msg", schema_text.as_bytes()) {
                    Ok(id) => id,
                    Err(e) => return Err(self.fail(RecordError::mcap("cannot write", path, e))),
                };
                self.schema_ids.insert(spec.type_name.clone(), id);
                id
            }
        };
        let mut metadata = BTreeMap::new();
        metadata.insert(
            "offered_qos_profiles".to_string(),
            offered_qos_profiles_yaml(&spec.offered_qos),
        );
        metadata.insert("topic_type_hash".to_string(), type_hash.clone());
        let w = self.live_writer()?;
        let channel_id = match w.add_channel(schema_id, &spec.name, "cdr", &metadata) {
            Ok(id) => id,
            Err(e) => {
                let path = self.mcap_path.clone();
                return Err(self.fail(RecordError::mcap("cannot write", path, e)));
            }
        };
        let id = TopicId(channel_id);
        self.dirty = true;
        self.by_name.insert(spec.name.clone(), id);
        self.topics.push(TopicState {
            id,
            info: TopicInfo {
                name: spec.name,
                type_name: spec.type_name,
                serialization_format: "cdr".to_string(),
                offered_qos_profiles: spec.offered_qos,
                type_description_hash: type_hash,
                message_count: 0,
            },
        });
        Ok(id)
    }

    /// Writes one CDR-serialized message (with its 4-byte encapsulation header).
    /// `log_time_ns` is the receive/record time, `publish_time_ns` the send time, both in
    /// nanoseconds since the epoch of the clock in use. Flushes the open chunk when the flush
    /// interval has passed.
    pub fn write(
        &mut self,
        topic: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        cdr: &[u8],
    ) -> Result<(), RecordError> {
        let idx = self
            .topics
            .iter()
            .position(|t| t.id == topic)
            .ok_or(RecordError::UnknownTopic(topic.0))?;
        let header = mcap::records::MessageHeader {
            channel_id: topic.0,
            sequence: 0,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        let w = self.live_writer()?;
        if let Err(e) = w.write_to_known_channel(&header, cdr) {
            let path = self.mcap_path.clone();
            return Err(self.fail(RecordError::mcap("cannot write to", path, e)));
        }
        self.topics[idx].info.message_count += 1;
        self.message_count += 1;
        self.first_log_time = Some(match self.first_log_time {
            Some(t) => t.min(log_time_ns),
            None => log_time_ns,
        });
        self.last_log_time = self.last_log_time.max(log_time_ns);
        self.dirty = true;
        self.flush_if_due(Instant::now())?;
        Ok(())
    }

    /// Writes an MCAP Metadata record `name` (outside chunks; the open chunk is closed
    /// first). rosbag2 and rosbags ignore names they do not know; this crate stores its
    /// parameters and robot model this way, so that a bag can be replayed.
    pub fn write_metadata(
        &mut self,
        name: &str,
        map: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let path = self.mcap_path.clone();
        let w = self.live_writer()?;
        let record = mcap::records::Metadata {
            name: name.to_string(),
            metadata: map,
        };
        if let Err(e) = w.write_metadata(&record) {
            return Err(self.fail(RecordError::mcap("cannot write to", path, e)));
        }
        self.dirty = true;
        Ok(())
    }

    /// Flushes if `flush_interval` has passed since the last flush at time `now` (an
    /// injectable clock for tests; the writer itself passes `Instant::now()`). Returns whether
    /// it flushed.
    pub fn flush_if_due(&mut self, now: Instant) -> Result<bool, RecordError> {
        if self.dirty
            && now.saturating_duration_since(self.last_flush) >= self.options.flush_interval
        {
            self.flush()?;
            self.last_flush = now;
            return Ok(true);
        }
        Ok(false)
    }

    /// When the data written since the last flush must be flushed (None: nothing pending).
    pub fn flush_deadline(&self) -> Option<Instant> {
        if self.dirty && self.failed.is_none() && self.writer.is_some() {
            Some(self.last_flush + self.options.flush_interval)
        } else {
            None
        }
    }

    /// Closes the open chunk (with its message indexes), writes it to the file and, with
    /// `sync_on_flush`, syncs the file to the disk.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        let path = self.mcap_path.clone();
        let w = self.live_writer()?;
        if let Err(e) = w.flush() {
            return Err(self.fail(RecordError::mcap("cannot write to", path, e)));
        }
        if self.options.sync_on_flush {
            if let Err(e) = self.sync_file.sync_data() {
                return Err(self.fail(RecordError::io("cannot sync", path, e)));
            }
        }
        self.dirty = false;
        self.last_flush = Instant::now();
        Ok(())
    }

    /// The bag information as it stands.
    pub fn info(&self) -> BagInfo {
        let start = self.first_log_time.unwrap_or(0);
        let duration = self.last_log_time.saturating_sub(start);
        let duration = if self.first_log_time.is_some() {
            duration
        } else {
            0
        };
        BagInfo {
            version: BAG_FORMAT_VERSION,
            storage_identifier: "mcap".to_string(),
            duration_ns: duration,
            starting_time_ns: start,
            message_count: self.message_count,
            topics: self.topics.iter().map(|t| t.info.clone()).collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec![self.file_name.clone()],
            files: vec![FileInfo {
                path: self.file_name.clone(),
                starting_time_ns: start,
                duration_ns: duration,
                message_count: self.message_count,
            }],
            custom_data: BTreeMap::new(),
            ros_distro: self.options.ros_distro.clone(),
        }
    }

    /// Writes the `rosbag2` Metadata record, the summary (schemas, channels, Statistics, chunk
    /// and metadata indexes, summary offsets) and the footer, syncs the file, then writes
    /// `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagSummary, RecordError> {
        let info = self.info();
        let path = self.mcap_path.clone();
        let mut writer = match (self.failed.take(), self.writer.take()) {
            (Some(msg), _) => return Err(RecordError::Stopped(msg)),
            (None, Some(w)) => w,
            (None, None) => return Err(RecordError::Stopped("writer already finished".into())),
        };
        let mut md = BTreeMap::new();
        md.insert(
            "serialized_metadata".to_string(),
            info.serialized_metadata(),
        );
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "rosbag2".to_string(),
                metadata: md,
            })
            .map_err(|e| RecordError::mcap("cannot write to", &path, e))?;
        writer
            .finish()
            .map_err(|e| RecordError::mcap("cannot write summary to", &path, e))?;
        let mut buf = writer.into_inner();
        buf.flush()
            .map_err(|e| RecordError::io("cannot write summary to", &path, e))?;
        buf.get_ref()
            .sync_all()
            .map_err(|e| RecordError::io("cannot sync", &path, e))?;
        write_metadata_yaml(&self.dir, &info)?;
        Ok(BagSummary {
            dir: self.dir.clone(),
            mcap_path: path,
            info,
        })
    }
}

/// Writes `metadata.yaml` into `dir` (through a temporary file, renamed into place).
pub(crate) fn write_metadata_yaml(dir: &Path, info: &BagInfo) -> Result<(), RecordError> {
    let yaml_path = dir.join("metadata.yaml");
    let tmp_path = dir.join(".metadata.yaml.tmp");
    let mut f =
        File::create(&tmp_path).map_err(|e| RecordError::io("cannot create", &tmp_path, e))?;
    f.write_all(info.metadata_yaml().as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| RecordError::io("cannot write", &tmp_path, e))?;
    fs::rename(&tmp_path, &yaml_path)
        .map_err(|e| RecordError::io("cannot rename to metadata.yaml", &tmp_path, e))?;
    Ok(())
}
