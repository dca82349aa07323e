//! The node's logger: rclcpp's console format on stderr, and `/rosout`, stamped on the node's
//! clock.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use ros2_client::Publisher;
use ros_args::LogSeverity;

use super::clock::NodeClock;

/// Logging to stderr (rclcpp's console format) and `/rosout`.
#[derive(Clone)]
pub struct RosLogger {
    inner: Arc<LoggerInner>,
}

struct LoggerInner {
    rosout: Option<Publisher<ros2_client::Log>>,
    name: String,
    min: LogSeverity,
    stderr: bool,
    clock: NodeClock,
    dropped: AtomicU64,
}

impl RosLogger {
    /// A logger named `name` that prints records at `min` and above to stderr (when `stderr`)
    /// and publishes them on `rosout` (when given).
    pub fn new(
        rosout: Option<Publisher<ros2_client::Log>>,
        name: String,
        min: LogSeverity,
        stderr: bool,
        clock: NodeClock,
    ) -> RosLogger {
        RosLogger {
            inner: Arc::new(LoggerInner {
                rosout,
                name,
                min,
                stderr,
                clock,
                dropped: AtomicU64::new(0),
            }),
        }
    }

    pub fn log(&self, level: LogSeverity, msg: &str) {
        let i = &self.inner;
        if level < i.min || level == LogSeverity::Unset {
            return;
        }
        self.emit_as(level, &i.name, msg);
    }

    /// A record of another logger (`name`), already filtered by its own level: a dependency's
    /// `log` record forwarded by [`super::logging`]. Same stderr format and `/rosout`.
    pub fn emit_as(&self, level: LogSeverity, name: &str, msg: &str) {
        let i = &self.inner;
        let stamp = i.clock.now();
        if i.stderr {
            eprintln!(
                "[{}] [{}.{:09}] [{}]: {msg}",
                level.label(),
                stamp.sec,
                stamp.nanosec,
                name
            );
        }
        if let Some(p) = &i.rosout {
            let rec = ros2_client::Log {
                stamp: ros2_client::builtin_interfaces::Time::new(stamp.sec, stamp.nanosec),
                level: level as u8,
                name: name.to_string(),
                msg: msg.to_string(),
                file: String::new(),
                function: String::new(),
                line: 0,
            };
            if p.publish(rec).is_err() {
                i.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    pub fn debug(&self, msg: &str) {
        self.log(LogSeverity::Debug, msg);
    }
    pub fn info(&self, msg: &str) {
        self.log(LogSeverity::Info, msg);
    }
    pub fn warn(&self, msg: &str) {
        self.log(LogSeverity::Warn, msg);
    }
    pub fn error(&self, msg: &str) {
        self.log(LogSeverity::Error, msg);
    }

    /// Log records `/rosout` refused (its reliable window was full).
    pub fn dropped(&self) -> u64 {
        self.inner.dropped.load(Ordering::Relaxed)
    }

    pub fn name(&self) -> &str {
        &self.inner.name
    }

    /// Whether both are the same node's logger.
    pub fn same(&self, other: &RosLogger) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner)
    }
}
