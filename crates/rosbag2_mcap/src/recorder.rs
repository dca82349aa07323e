//! [`Recorder`]: runs a [`BagWriter`] on its own thread, fed by a bounded channel, so that
//! recording never blocks the control loop. A full channel drops the message and counts it.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::error::RecordError;
use super::writer::{BagSummary, BagWriter, TopicId};

/// Counters of a [`Recorder`], for `/diagnostics`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecorderStats {
    /// Messages accepted into the queue.
    pub accepted: u64,
    /// Messages written to the bag.
    pub written: u64,
    /// Messages dropped because the queue was full (the writer fell behind).
    pub dropped_queue_full: u64,
    /// Messages dropped because the writer had stopped on an error (or was finished).
    pub dropped_after_error: u64,
    /// The error that stopped the writer, if any (e.g. a full disk).
    pub error: Option<String>,
}

impl RecorderStats {
    /// All messages that did not make it into the bag.
    pub fn dropped(&self) -> u64 {
        self.dropped_queue_full + self.dropped_after_error
    }
}

#[derive(Debug, Default)]
struct Shared {
    accepted: AtomicU64,
    written: AtomicU64,
    dropped_queue_full: AtomicU64,
    dropped_after_error: AtomicU64,
    stopped: AtomicBool,
    error: Mutex<Option<String>>,
}

impl Shared {
    fn stats(&self) -> RecorderStats {
        RecorderStats {
            accepted: self.accepted.load(Ordering::Relaxed),
            written: self.written.load(Ordering::Relaxed),
            dropped_queue_full: self.dropped_queue_full.load(Ordering::Relaxed),
            dropped_after_error: self.dropped_after_error.load(Ordering::Relaxed),
            error: match self.error.lock() {
                Ok(g) => g.clone(),
                Err(p) => p.into_inner().clone(),
            },
        }
    }

    fn set_error(&self, e: &RecordError) {
        let mut g = match self.error.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        if g.is_none() {
            *g = Some(e.to_string());
        }
        self.stopped.store(true, Ordering::Relaxed);
    }
}

enum Cmd {
    Msg {
        topic: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        data: Vec<u8>,
    },
    Metadata {
        name: String,
        map: std::collections::BTreeMap<String, String>,
    },
    Finish,
}

/// A cloneable, non-blocking handle for recording from any thread.
#[derive(Clone)]
pub struct RecordSender {
    tx: SyncSender<Cmd>,
    shared: Arc<Shared>,
}

impl RecordSender {
    /// Queues one CDR message; never blocks. Returns false if it was dropped (queue full,
    /// or the writer stopped on an error), which the counters record.
    pub fn record(
        &self,
        topic: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        data: Vec<u8>,
    ) -> bool {
        self.send(Cmd::Msg {
            topic,
            log_time_ns,
            publish_time_ns,
            data,
        })
    }

    /// Queues an MCAP Metadata record (see [`BagWriter::write_metadata`]); never blocks.
    /// Returns false if it was dropped (counted like a message).
    pub fn record_metadata(
        &self,
        name: &str,
        map: std::collections::BTreeMap<String, String>,
    ) -> bool {
        self.send(Cmd::Metadata {
            name: name.to_string(),
            map,
        })
    }

    /// Queues a command without blocking; a full queue or a stopped writer drops it, counted.
    fn send(&self, cmd: Cmd) -> bool {
        if self.shared.stopped.load(Ordering::Relaxed) {
            self.shared
                .dropped_after_error
                .fetch_add(1, Ordering::Relaxed);
            return false;
        }
        match self.tx.try_send(cmd) {
            Ok(()) => {
                self.shared.accepted.fetch_add(1, Ordering::Relaxed);
                true
            }
            Err(TrySendError::Full(_)) => {
                self.shared
                    .dropped_queue_full
                    .fetch_add(1, Ordering::Relaxed);
                false
            }
            Err(TrySendError::Disconnected(_)) => {
                self.shared
                    .dropped_after_error
                    .fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Current counters.
    pub fn stats(&self) -> RecorderStats {
        self.shared.stats()
    }
}

/// Owns the writer thread. `finish()` (or dropping it) writes what is queued, then the
/// summary and `metadata.yaml`.
pub struct Recorder {
    sender: RecordSender,
    thread: Option<JoinHandle<Result<BagSummary, RecordError>>>,
}

impl Recorder {
    /// Moves `writer` (topics registered) to a new thread with a queue of `capacity` messages.
    pub fn spawn(writer: BagWriter, capacity: usize) -> Result<Self, RecordError> {
        let (tx, rx) = mpsc::sync_channel::<Cmd>(capacity.max(1));
        let shared = Arc::new(Shared::default());
        let thread_shared = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("bag-writer".into())
            .spawn(move || run(writer, rx, thread_shared))
            .map_err(|e| RecordError::Thread(format!("cannot start: {e}")))?;
        Ok(Recorder {
            sender: RecordSender { tx, shared },
            thread: Some(thread),
        })
    }

    /// A handle for other threads.
    pub fn sender(&self) -> RecordSender {
        self.sender.clone()
    }

    /// Queues one message; never blocks (see [`RecordSender::record`]).
    pub fn record(
        &self,
        topic: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        data: Vec<u8>,
    ) -> bool {
        self.sender
            .record(topic, log_time_ns, publish_time_ns, data)
    }

    /// Current counters.
    pub fn stats(&self) -> RecorderStats {
        self.sender.stats()
    }

    /// Writes everything queued before this call, then finishes the bag. Blocks until done
    /// (call it on shutdown, not from the control loop). Returns the first write error, if any.
    pub fn finish(mut self) -> Result<BagSummary, RecordError> {
        self.finish_inner()
    }

    fn finish_inner(&mut self) -> Result<BagSummary, RecordError> {
        let Some(thread) = self.thread.take() else {
            return Err(RecordError::Thread("already finished".into()));
        };
        // Blocking send: waits for room behind the queued messages. Fails only if the
        // thread is gone, which join() below reports.
        let _ = self.sender.tx.send(Cmd::Finish);
        match thread.join() {
            Ok(r) => r,
            Err(_) => Err(RecordError::Thread("writer thread panicked".into())),
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.finish_inner();
        }
    }
}

fn run(
    mut writer: BagWriter,
    rx: mpsc::Receiver<Cmd>,
    shared: Arc<Shared>,
) -> Result<BagSummary, RecordError> {
    let mut first_error: Option<RecordError> = None;
    loop {
        let idle = Duration::from_millis(500);
        let timeout = match (&first_error, writer.flush_deadline()) {
            (None, Some(d)) => d.saturating_duration_since(Instant::now()),
            _ => idle,
        };
        match rx.recv_timeout(timeout) {
            Ok(Cmd::Msg {
                topic,
                log_time_ns,
                publish_time_ns,
                data,
            }) => {
                if first_error.is_some() {
                    shared.dropped_after_error.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                match writer.write(topic, log_time_ns, publish_time_ns, &data) {
                    Ok(()) => {
                        shared.written.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(e) => {
                        shared.dropped_after_error.fetch_add(1, Ordering::Relaxed);
                        shared.set_error(&e);
                        first_error = Some(e);
                    }
                }
            }
            Ok(Cmd::Metadata { name, map }) => {
                if first_error.is_some() {
                    shared.dropped_after_error.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                match writer.write_metadata(&name, map) {
                    Ok(()) => {
                        shared.written.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(e) => {
                        shared.dropped_after_error.fetch_add(1, Ordering::Relaxed);
                        shared.set_error(&e);
                        first_error = Some(e);
                    }
                }
            }
            Ok(Cmd::Finish) | Err(RecvTimeoutError::Disconnected) => break,
            Err(RecvTimeoutError::Timeout) => {
                if first_error.is_none() {
                    if let Err(e) = writer.flush_if_due(Instant::now()) {
                        shared.set_error(&e);
                        first_error = Some(e);
                    }
                }
            }
        }
    }
    shared.stopped.store(true, Ordering::Relaxed);
    // Messages still queued behind Finish (sent concurrently by other threads) are dropped.
    while let Ok(cmd) = rx.try_recv() {
        if let Cmd::Msg { .. } | Cmd::Metadata { .. } = cmd {
            shared.dropped_after_error.fetch_add(1, Ordering::Relaxed);
        }
    }
    if let Some(e) = first_error {
        return Err(e);
    }
    writer.finish().inspect_err(|e| shared.set_error(e))
}
