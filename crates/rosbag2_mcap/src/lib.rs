//! rosbag2 bags in MCAP: writing (off the caller's thread), reading, recovery.
//!
//! A bag is what `ros2 bag record -s mcap -o DIR` writes: a directory `DIR` with
//! `DIR_0.mcap` and, once finished, `metadata.yaml`. The MCAP file has the `ros2` profile, one
//! schema per type (`pkg/msg/Type`, encoding `ros2msg`, the .msg text of the type and its
//! dependencies), one channel per topic (message encoding `cdr`, metadata
//! `offered_qos_profiles` and `topic_type_hash`), messages in chunks with message indexes, a
//! `rosbag2` Metadata record with the bag information, and a summary with Statistics.
//!
//! Durability: each chunk is built in memory and written whole; the open chunk is closed,
//! written and (by default) `fsync`ed at least every [`BagOptions::flush_interval`] (1 s),
//! also when no further message arrives ([`Recorder`] wakes up for it). A `kill -9` therefore
//! leaves every flushed chunk readable by streaming readers (mcap's non-seeking reader, the
//! mcap crate with `Options::IgnoreEndMagic`); readers that need the footer or
//! `metadata.yaml` (rosbags, indexed readers, `ros2 bag`) read it after [`recover`].
//!
//! Compression: zstd chunks by default (single-threaded, on the writer thread). `ros2 bag
//! record` itself writes uncompressed chunks unless a storage preset or config says otherwise
//! ([`Compression::None`] gives the same).
//!
//! ```no_run
//! use rosbag2_mcap::{BagOptions, BagWriter, QosProfile, Recorder, TopicSpec};
//! # fn main() -> Result<(), rosbag2_mcap::RecordError> {
//! let mut bag = BagWriter::create("walk_bag", BagOptions::default())?;
//! let zmp = bag.add_topic(TopicSpec::new(
//!     "/walker/zmp",
//!     "geometry_msgs/msg/PointStamped",
//!     QosProfile::reliable(10),
//! ))?;
//! let recorder = Recorder::spawn(bag, 4096)?;
//! # let (t, cdr) = (0u64, vec![0u8, 1, 0, 0]);
//! recorder.record(zmp, t, t, cdr); // never blocks; drops (and counts) when full
//! let dropped = recorder.stats().dropped();
//! # let _ = dropped;
//! recorder.finish()?; // on SIGINT/SIGTERM
//! # Ok(()) }
//! ```

mod error;
mod metadata;
mod msgdef;
mod qos;
mod read;
mod recorder;
mod recover;
mod writer;

pub use error::RecordError;
pub use metadata::{BagInfo, FileInfo, TopicInfo, BAG_FORMAT_VERSION};
pub use msgdef::{
    parse_fields, Field, FieldType, MsgDefinition, TypeRegistry, BUILTIN_DEFINITIONS,
    DEFINITIONS_SOURCE,
};
pub use qos::{
    offered_qos_profiles_yaml, parse_offered_qos_profiles, Durability, History, Liveliness,
    QosDuration, QosProfile, Reliability,
};
pub use read::{bag_mcap_path, BagRecord, BagStream, StreamEnd};
pub use recorder::{RecordSender, Recorder, RecorderStats};
pub use recover::{recover, RecoveryReport, RECOVERED_METADATA};
pub use writer::{BagOptions, BagSummary, BagWriter, Compression, TopicId, TopicSpec};
