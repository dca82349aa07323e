//! [`BagStream`]: reads a bag's MCAP file front to back with bounded memory, as the streaming
//! readers do, so that a bag whose recorder was killed (no summary, no footer, perhaps a partial
//! chunk at the end) reads up to its last complete chunk. Used by `pta_walker replay` and
//! `pta_walker report`.
//!
//! Chunk CRCs are checked before any record of a chunk is yielded: a chunk cut short by a
//! `kill -9` yields nothing, the stream ends before it and [`BagStream::end`] says why.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::error::RecordError;

/// One record of the data section, with what a reader of a rosbag2 bag needs.
#[derive(Debug, Clone)]
pub enum BagRecord {
    /// A topic was declared.
    Channel {
        id: u16,
        topic: Arc<str>,
        type_name: Arc<str>,
        metadata: BTreeMap<String, String>,
    },
    /// A message (CDR with its encapsulation header).
    Message {
        topic: Arc<str>,
        type_name: Arc<str>,
        log_time: u64,
        publish_time: u64,
        data: Vec<u8>,
    },
    /// An MCAP Metadata record.
    Metadata {
        name: String,
        map: BTreeMap<String, String>,
    },
}

/// How the stream ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StreamEnd {
    /// Not at the end yet.
    Reading,
    /// Data section, summary and footer all read: the bag is complete.
    Complete,
    /// The file ends (or breaks) before its data-end record, after `offset` bytes were read;
    /// every complete chunk before that point was read.
    Truncated { offset: u64, reason: String },
}

/// Front-to-back reader of one MCAP file.
pub struct BagStream {
    path: PathBuf,
    file: File,
    reader: LinearReader,
    /// Bytes handed to the reader so far.
    fed: u64,
    records: u64,
    data_end: bool,
    end: StreamEnd,
    schemas: HashMap<u16, Arc<str>>,
    channels: HashMap<u16, (Arc<str>, Arc<str>)>,
    undeclared: u64,
}

/// The MCAP file of a bag: `path` itself if it is a file, else the `.mcap` file in the bag
/// directory (`<dir name>_0.mcap` first).
pub fn bag_mcap_path(path: &Path) -> Result<PathBuf, RecordError> {
    if path.is_file() {
        return Ok(path.to_path_buf());
    }
    if !path.exists() {
        return Err(RecordError::Read {
            path: path.to_path_buf(),
            reason: "no such file or directory".into(),
        });
    }
    super::recover::find_mcap(path)
}

impl BagStream {
    /// Opens a bag directory or an MCAP file.
    pub fn open(path: &Path) -> Result<BagStream, RecordError> {
        let mcap = bag_mcap_path(path)?;
        let file = File::open(&mcap).map_err(|e| RecordError::io("cannot open", &mcap, e))?;
        let options = LinearReaderOptions::default()
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(1 << 30);
        Ok(BagStream {
            path: mcap,
            file,
            reader: LinearReader::new_with_options(options),
            fed: 0,
            records: 0,
            data_end: false,
            end: StreamEnd::Reading,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            undeclared: 0,
        })
    }

    /// The MCAP file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// How the stream ended (after [`BagStream::next_record`] returned `Ok(None)`).
    pub fn end(&self) -> &StreamEnd {
        &self.end
    }

    /// Messages skipped because their channel was never declared.
    pub fn undeclared_messages(&self) -> u64 {
        self.undeclared
    }

    fn truncated(&mut self, reason: String) {
        self.end = StreamEnd::Truncated {
            offset: self.fed,
            reason,
        };
    }

    /// The next record of the data section; `Ok(None)` at its end, or where a truncated file
    /// stops. Errors: the file cannot be read, or it is not an MCAP file at all.
    pub fn next_record(&mut self) -> Result<Option<BagRecord>, RecordError> {
        if self.end != StreamEnd::Reading {
            return Ok(None);
        }
        loop {
            let event = match self.reader.next_event() {
                None => {
                    self.end = if self.data_end {
                        StreamEnd::Complete
                    } else {
                        StreamEnd::Truncated {
                            offset: self.fed,
                            reason: "the file ends without its data-end record".into(),
                        }
                    };
                    return Ok(None);
                }
                Some(Err(e)) => {
                    if self.records == 0 {
                        return Err(RecordError::Read {
                            path: self.path.clone(),
                            reason: format!("not a readable MCAP file: {e}"),
                        });
                    }
                    if self.data_end {
                        // Summary or footer damaged: every message was read already.
                        self.end = StreamEnd::Complete;
                    } else {
                        let reason = match e {
                            mcap::McapError::UnexpectedEof => {
                                "the file ends inside a record (the recorder was killed?)"
                                    .to_string()
                            }
                            other => format!("unreadable record: {other}"),
                        };
                        self.truncated(reason);
                    }
                    return Ok(None);
                }
                Some(Ok(ev)) => ev,
            };
            let (opcode, data) = match event {
                LinearReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n);
                    let got = self
                        .file
                        .read(buf)
                        .map_err(|e| RecordError::io("cannot read", &self.path, e))?;
                    self.reader.notify_read(got);
                    self.fed += got as u64;
                    continue;
                }
                LinearReadEvent::Record { opcode, data } => (opcode, data),
            };
            self.records += 1;
            let record = match mcap::parse_record(opcode, data) {
                Ok(r) => r,
                Err(e) => {
                    let reason = format!("unparsable record (opcode {opcode:#04x}): {e}");
                    if self.data_end {
                        self.end = StreamEnd::Complete;
                    } else {
                        self.truncated(reason);
                    }
                    return Ok(None);
                }
            };
            if self.data_end {
                // The summary repeats schemas and channels; nothing new for a reader.
                continue;
            }
            match record {
                Record::Schema { header, .. } => {
                    self.schemas.insert(header.id, header.name.into());
                }
                Record::Channel(c) => {
                    let type_name: Arc<str> = self
                        .schemas
                        .get(&c.schema_id)
                        .cloned()
                        .unwrap_or_else(|| Arc::from(""));
                    let topic: Arc<str> = c.topic.into();
                    self.channels
                        .insert(c.id, (topic.clone(), type_name.clone()));
                    return Ok(Some(BagRecord::Channel {
                        id: c.id,
                        topic,
                        type_name,
                        metadata: c.metadata,
                    }));
                }
                Record::Message { header, data } => {
                    let Some((topic, type_name)) = self.channels.get(&header.channel_id) else {
                        self.undeclared += 1;
                        continue;
                    };
                    return Ok(Some(BagRecord::Message {
                        topic: topic.clone(),
                        type_name: type_name.clone(),
                        log_time: header.log_time,
                        publish_time: header.publish_time,
                        data: data.into_owned(),
                    }));
                }
                Record::Metadata(m) => {
                    return Ok(Some(BagRecord::Metadata {
                        name: m.name,
                        map: m.metadata,
                    }));
                }
                Record::DataEnd(_) => self.data_end = true,
                _ => {}
            }
        }
    }
}

impl StreamEnd {
    /// One line for summaries: `complete` or `truncated at byte N: reason`.
    pub fn describe(&self) -> String {
        match self {
            StreamEnd::Reading => "not read to the end".into(),
            StreamEnd::Complete => "complete".into(),
            StreamEnd::Truncated { offset, reason } => {
                format!("truncated: {reason} ({offset} bytes read)")
            }
        }
    }
}
