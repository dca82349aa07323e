//! Errors of the bag writer. Every failure that comes from outside (files, the disk, a bad
//! definition) is a value of [`RecordError`], never a panic.

use std::io;
use std::path::PathBuf;

/// What went wrong while recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// An operating-system error on a file or directory of the bag (unwritable path, full
    /// disk, ...). `what` says what was being done.
    #[error("{what} {path}: {source}")]
    Io {
        what: &'static str,
        path: PathBuf,
        #[source]
        source: io::Error,
    },
    /// The MCAP library refused an operation for a reason other than I/O.
    #[error("MCAP writer error on {path}: {source}")]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    /// The MCAP file could not be read back (recovery, tests).
    #[error("cannot read MCAP data in {path}: {reason}")]
    Read { path: PathBuf, reason: String },
    /// `ros2 bag record -o` refuses an existing output folder; so do we.
    #[error("bag directory {0} already exists")]
    AlreadyExists(PathBuf),
    /// The bag path has no usable final component to name the .mcap file after.
    #[error("bag path {0} has no directory name")]
    BadPath(PathBuf),
    /// No message definition is known for this type.
    #[error("no message definition for type {0}")]
    UnknownType(String),
    /// A .msg text could not be parsed.
    #[error("bad definition of {type_name}, line {line}: {reason}")]
    BadDefinition {
        type_name: String,
        line: usize,
        reason: String,
    },
    /// Type names must look like `pkg/msg/Type` (or `pkg/Type`).
    #[error("bad type name {0:?}: expected pkg/msg/Type")]
    BadTypeName(String),
    /// A topic was registered twice.
    #[error("topic {0} is already registered")]
    DuplicateTopic(String),
    /// A topic id that this writer did not hand out.
    #[error("unknown topic id {0}")]
    UnknownTopic(u16),
    /// Too many topics for one MCAP file (channel ids are 16 bit).
    #[error("too many topics")]
    TooManyTopics,
    /// A previous write failed; the writer stopped and reports that first error here.
    #[error("writer stopped after an earlier error: {0}")]
    Stopped(String),
    /// The recorder thread could not be started or ended abnormally.
    #[error("recorder thread: {0}")]
    Thread(String),
}

impl RecordError {
    pub(crate) fn io(what: &'static str, path: impl Into<PathBuf>, source: io::Error) -> Self {
        RecordError::Io {
            what,
            path: path.into(),
            source,
        }
    }

    /// Maps an error of the mcap crate to ours, keeping I/O errors (full disk...) as `Io`.
    pub(crate) fn mcap(what: &'static str, path: impl Into<PathBuf>, e: mcap::McapError) -> Self {
        match e {
            mcap::McapError::Io(source) => RecordError::Io {
                what,
                path: path.into(),
                source,
            },
            other => RecordError::Mcap {
                path: path.into(),
                source: other,
            },
        }
    }
}
