//! The process's `log` backend: records of the dependencies (RustDDS, ros2-client, ...) reach
//! stderr and `/rosout` through the node's [`RosLogger`], rate-limited per source.
//!
//! - **Levels.** A record's logger name is its `log` target with `::` as `.`
//!   (`rustdds::rtps::writer` is `rustdds.rtps.writer`). Its threshold is the most specific
//!   `--ros-args --log-level NAME:=LEVEL` naming it or an ancestor (`rustdds:=debug` enables
//!   RustDDS's debug records), else WARN or the default `--log-level` if that is stricter
//!   (`--log-level error` keeps only errors). `trace` records count as DEBUG and are never
//!   enabled (rcutils has no trace level; RustDDS traces every packet).
//! - **Never blocks the caller.** `log()` runs on whatever thread logs — RustDDS's event loop,
//!   the `ros-executor` thread, or the control thread inside a publish. It checks the level,
//!   formats the record and hands it to the `ros-log` thread with a non-blocking `try_send`
//!   into a bounded queue; when the queue is full the record is counted and dropped (the count
//!   is reported). Writing to stderr, publishing to `/rosout` and rate limiting happen on the
//!   `ros-log` thread only.
//! - **Rate limit.** At most [`BURST`] lines per source (target) per [`WINDOW`]; the rest are
//!   counted and reported in one line per source when its window ends.
//! - **Before the node exists** (participant creation) and after it is gone, records go to
//!   stderr only, in the same format. [`RosNode`](super::node::RosNode) attaches its logger
//!   when it is created and detaches it in `shutdown`, before the DDS entities are dropped.
//!
//! Only `main` installs it ([`install`]); without it, [`attach`] and [`detach`] do nothing.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::OnceLock;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use super::logger::RosLogger;
use ros_args::{LogSeverity, RosArgs};

/// Lines per source per window.
pub const BURST: u32 = 10;
/// The rate limiter's window.
pub const WINDOW: Duration = Duration::from_secs(1);
/// Records waiting for the `ros-log` thread; more are dropped and counted.
const QUEUE: usize = 1024;

/// Which records are enabled, from `--ros-args`.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelConfig {
    /// The threshold of a logger no `--log-level NAME:=LEVEL` names.
    pub default: LogSeverity,
    /// `--log-level NAME:=LEVEL` in command-line order (a later one wins).
    pub named: Vec<(String, LogSeverity)>,
}

impl LevelConfig {
    pub fn from_args(args: &RosArgs) -> Self {
        let global = match args.log_level {
            None | Some(LogSeverity::Unset) => LogSeverity::Info,
            Some(l) => l,
        };
        LevelConfig {
            default: global.max(LogSeverity::Warn),
            named: args
                .logger_levels
                .iter()
                .filter(|(_, l)| *l != LogSeverity::Unset)
                .cloned()
                .collect(),
        }
    }

    /// The threshold for a `log` target (`a::b::c`): the longest named ancestor wins.
    pub fn threshold(&self, target: &str) -> LogSeverity {
        let mut best: Option<(usize, LogSeverity)> = None;
        for (name, level) in &self.named {
            if is_ancestor(name, target) && best.is_none_or(|(len, _)| name.len() >= len) {
                best = Some((name.len(), *level));
            }
        }
        best.map_or(self.default, |(_, l)| l)
    }

    /// The most verbose level any logger enables, for `log::set_max_level` (the macros'
    /// cheap early filter).
    pub fn max_level(&self) -> log::LevelFilter {
        let lowest = self
            .named
            .iter()
            .map(|(_, l)| *l)
            .fold(self.default, LogSeverity::min);
        match lowest {
            LogSeverity::Unset | LogSeverity::Debug => log::LevelFilter::Debug,
            LogSeverity::Info => log::LevelFilter::Info,
            LogSeverity::Warn => log::LevelFilter::Warn,
            LogSeverity::Error | LogSeverity::Fatal => log::LevelFilter::Error,
        }
    }

    pub fn enabled(&self, level: log::Level, target: &str) -> bool {
        level != log::Level::Trace && severity(level) >= self.threshold(target)
    }
}

/// Whether the ROS logger name `name` (dotted) is `target` (a `log` target, `::`-separated)
/// or one of its ancestors.
fn is_ancestor(name: &str, target: &str) -> bool {
    let mut t = target.split("::");
    for part in name.split('.') {
        if t.next() != Some(part) {
            return false;
        }
    }
    true
}

fn severity(level: log::Level) -> LogSeverity {
    match level {
        log::Level::Error => LogSeverity::Error,
        log::Level::Warn => LogSeverity::Warn,
        log::Level::Info => LogSeverity::Info,
        log::Level::Debug | log::Level::Trace => LogSeverity::Debug,
    }
}

/// Dependency records whose level says more than they mean: (target prefix, text, the level
/// they get here).
/// - ros2-client 0.12.1 logs an ERROR "get_subscription_count: Publisher ... not known to node"
///   (and its get_publisher_count twin) whenever a publisher or subscription has matched
///   nothing yet, and returns 0, which is the right count; the runtime asks for the counts once
///   a second for `/diagnostics`.
/// - RustDDS 0.15.1 warns "send_message_to_readers: No locators for RtpsReaderProxy" every
///   100 ms for each built-in discovery reader of a peer that advertised no unicast locator
///   for it (Fast DDS peers under LOCALHOST discovery: ~30 a second); discovery and every
///   topic work regardless (the whole test suite runs so). Forwarded, it was a steady 10 lines
///   a second on stderr and `/rosout`.
const DEMOTED: &[(&str, &str, LogSeverity)] = &[
    ("ros2_client::node", "not known to node", LogSeverity::Debug),
    (
        "rustdds::rtps::writer",
        "No locators for RtpsReaderProxy",
        LogSeverity::Debug,
    ),
];

/// A record's level after [`DEMOTED`].
fn effective_severity(level: log::Level, target: &str, text: &str) -> LogSeverity {
    DEMOTED
        .iter()
        .find(|(t, m, _)| target.starts_with(t) && text.contains(m))
        .map_or(severity(level), |(_, _, l)| *l)
}

/// The ROS logger name of a `log` target.
pub fn logger_name(target: &str) -> String {
    target.replace("::", ".")
}

/// What the rate limiter decided for one record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Admit {
    /// Print this record.
    pub emit: bool,
    /// Records of this source suppressed in its window that just ended (report them first).
    pub suppressed_before: u64,
}

#[derive(Debug)]
struct Window {
    start: Instant,
    emitted: u32,
    suppressed: u64,
}

/// At most `burst` records per source per `window` (fixed windows starting at a source's first
/// record after the previous window ended), counting the rest.
#[derive(Debug)]
pub struct RateLimiter {
    burst: u32,
    window: Duration,
    sources: HashMap<String, Window>,
}

impl RateLimiter {
    pub fn new(burst: u32, window: Duration) -> Self {
        RateLimiter {
            burst,
            window,
            sources: HashMap::new(),
        }
    }

    /// A record of `source` at `now`.
    pub fn admit(&mut self, source: &str, now: Instant) -> Admit {
        let w = match self.sources.get_mut(source) {
            Some(w) => w,
            None => self.sources.entry(source.to_string()).or_insert(Window {
                start: now,
                emitted: 0,
                suppressed: 0,
            }),
        };
        let mut suppressed_before = 0;
        if now.saturating_duration_since(w.start) >= self.window {
            suppressed_before = w.suppressed;
            *w = Window {
                start: now,
                emitted: 0,
                suppressed: 0,
            };
        }
        let emit = w.emitted < self.burst;
        if emit {
            w.emitted += 1;
        } else {
            w.suppressed += 1;
        }
        Admit {
            emit,
            suppressed_before,
        }
    }

    /// Sources whose window has ended with records suppressed, with their counts (reported
    /// once; a source quiet for a whole window is forgotten).
    pub fn expired(&mut self, now: Instant) -> Vec<(String, u64)> {
        let mut out = Vec::new();
        let window = self.window;
        self.sources.retain(|source, w| {
            let age = now.saturating_duration_since(w.start);
            if age < window {
                return true;
            }
            if w.suppressed > 0 {
                out.push((source.clone(), w.suppressed));
                w.suppressed = 0;
            }
            age < 2 * window
        });
        out.sort();
        out
    }

    /// How long until the oldest open window with suppressed records ends.
    pub fn next_expiry(&self, now: Instant) -> Option<Duration> {
        self.sources
            .values()
            .filter(|w| w.suppressed > 0)
            .map(|w| (w.start + self.window).saturating_duration_since(now))
            .min()
    }
}

struct Record {
    severity: LogSeverity,
    target: String,
    text: String,
}

enum Msg {
    Record(Record),
    Attach(RosLogger),
    /// Detach this logger (if it is the attached one), then acknowledge.
    Detach(RosLogger, SyncSender<()>),
}

struct Backend {
    levels: LevelConfig,
    tx: SyncSender<Msg>,
    /// Records dropped because the queue was full.
    lost: AtomicU64,
}

static BACKEND: OnceLock<Backend> = OnceLock::new();

impl log::Log for Backend {
    fn enabled(&self, m: &log::Metadata) -> bool {
        self.levels.enabled(m.level(), m.target())
    }

    fn log(&self, r: &log::Record) {
        if !self.enabled(r.metadata()) {
            return;
        }
        let text = r.args().to_string();
        let severity = effective_severity(r.level(), r.target(), &text);
        if severity < self.levels.threshold(r.target()) {
            return;
        }
        let rec = Record {
            severity,
            target: r.target().to_string(),
            text,
        };
        match self.tx.try_send(Msg::Record(rec)) {
            Ok(()) | Err(TrySendError::Disconnected(_)) => {}
            Err(TrySendError::Full(_)) => {
                self.lost.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    fn flush(&self) {}
}

/// Installs the backend (once per process) and starts the `ros-log` thread.
pub fn install(args: &RosArgs) -> Result<(), String> {
    let levels = LevelConfig::from_args(args);
    let max = levels.max_level();
    let stderr = args.stdout_logs != Some(false);
    let (tx, rx) = mpsc::sync_channel(QUEUE);
    BACKEND
        .set(Backend {
            levels,
            tx,
            lost: AtomicU64::new(0),
        })
        .map_err(|_| "a log backend is installed already".to_string())?;
    let backend = BACKEND
        .get()
        .ok_or_else(|| "the log backend vanished".to_string())?;
    std::thread::Builder::new()
        .name("ros-log".into())
        .spawn(move || forward(rx, stderr))
        .map_err(|e| format!("cannot start the log thread: {e}"))?;
    log::set_logger(backend).map_err(|e| format!("cannot install the log backend: {e}"))?;
    log::set_max_level(max);
    Ok(())
}

/// From now on, records go through `logger` (stderr as the node's, and `/rosout`).
pub fn attach(logger: &RosLogger) {
    if let Some(b) = BACKEND.get() {
        let _ = b.tx.send(Msg::Attach(logger.clone()));
    }
}

/// Stops using `logger` (if attached): waits (bounded) until the `ros-log` thread has let go
/// of it, so that its `/rosout` publisher can be dropped with the node.
pub fn detach(logger: &RosLogger) {
    if let Some(b) = BACKEND.get() {
        let (ack_tx, ack_rx) = mpsc::sync_channel(1);
        if b.tx.send(Msg::Detach(logger.clone(), ack_tx)).is_ok() {
            let _ = ack_rx.recv_timeout(Duration::from_secs(1));
        }
    }
}

/// The `ros-log` thread.
fn forward(rx: Receiver<Msg>, stderr: bool) {
    let mut limiter = RateLimiter::new(BURST, WINDOW);
    let mut ros: Option<RosLogger> = None;
    let emit = |ros: &Option<RosLogger>, level: LogSeverity, name: &str, text: &str| match ros {
        Some(l) => l.emit_as(level, name, text),
        None if stderr => {
            let t = SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .unwrap_or_default();
            eprintln!(
                "[{}] [{}.{:09}] [{name}]: {text}",
                level.label(),
                t.as_secs(),
                t.subsec_nanos()
            );
        }
        None => {}
    };
    let report = |ros: &Option<RosLogger>, target: &str, n: u64| {
        emit(
            ros,
            LogSeverity::Warn,
            &logger_name(target),
            &format!(
                "{n} more records suppressed in the last {:.0} s (at most {BURST} per {:.0} s per source)",
                WINDOW.as_secs_f64(),
                WINDOW.as_secs_f64()
            ),
        )
    };
    loop {
        let wait = limiter
            .next_expiry(Instant::now())
            .unwrap_or(WINDOW)
            .max(Duration::from_millis(1));
        match rx.recv_timeout(wait) {
            Ok(Msg::Record(r)) => {
                let a = limiter.admit(&r.target, Instant::now());
                if a.suppressed_before > 0 {
                    report(&ros, &r.target, a.suppressed_before);
                }
                if a.emit {
                    emit(&ros, r.severity, &logger_name(&r.target), &r.text);
                }
            }
            Ok(Msg::Attach(l)) => ros = Some(l),
            Ok(Msg::Detach(l, ack)) => {
                if ros.as_ref().is_some_and(|r| r.same(&l)) {
                    ros = None;
                }
                drop(l);
                let _ = ack.send(());
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        for (target, n) in limiter.expired(Instant::now()) {
            report(&ros, &target, n);
        }
        let lost = BACKEND
            .get()
            .map_or(0, |b| b.lost.swap(0, Ordering::Relaxed));
        if lost > 0 {
            emit(
                &ros,
                LogSeverity::Warn,
                "log",
                &format!("{lost} log records dropped: the log queue was full"),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_limiter_passes_a_burst_then_counts_until_the_window_ends() {
        let t0 = Instant::now();
        let ms = |n: u64| t0 + Duration::from_millis(n);
        let mut l = RateLimiter::new(3, Duration::from_secs(1));
        let emitted: Vec<bool> = (0..10).map(|i| l.admit("a::b", ms(i)).emit).collect();
        assert_eq!(
            emitted,
            [true, true, true, false, false, false, false, false, false, false]
        );
        // another source has its own budget
        assert!(l.admit("c", ms(10)).emit);
        // nothing to report while the window is open
        assert_eq!(l.expired(ms(999)), vec![]);
        assert_eq!(l.next_expiry(ms(500)), Some(Duration::from_millis(500)));
        // the next record after the window reports the 7 suppressed and is printed
        assert_eq!(
            l.admit("a::b", ms(1000)),
            Admit {
                emit: true,
                suppressed_before: 7
            }
        );
        assert!(l.admit("a::b", ms(1001)).emit);
        assert!(l.admit("a::b", ms(1002)).emit);
        assert!(!l.admit("a::b", ms(1003)).emit);
        assert!(!l.admit("a::b", ms(1004)).emit);
        // a quiet source's count is reported when its window ends, once
        assert_eq!(l.expired(ms(1500)), vec![]);
        assert_eq!(l.expired(ms(2000)), vec![("a::b".to_string(), 2)]);
        assert_eq!(l.expired(ms(2100)), vec![]);
        assert_eq!(l.next_expiry(ms(2100)), None);
        // forgotten after two quiet windows: a fresh burst, nothing to report
        assert_eq!(l.expired(ms(3000)), vec![]);
        assert!(l.sources.is_empty());
        assert_eq!(
            l.admit("a::b", ms(3001)),
            Admit {
                emit: true,
                suppressed_before: 0
            }
        );
    }

    #[test]
    fn rate_limiter_steady_flood_prints_burst_per_window() {
        let t0 = Instant::now();
        let mut l = RateLimiter::new(10, Duration::from_secs(1));
        let (mut printed, mut reported) = (0u64, 0u64);
        for i in 0..10_000u64 {
            // 1000 records per second for 10 s
            let a = l.admit("rustdds::rtps::writer", t0 + Duration::from_millis(i));
            printed += a.emit as u64;
            reported += a.suppressed_before;
        }
        assert_eq!(printed, 100);
        let left: u64 = l
            .expired(t0 + Duration::from_secs(11))
            .iter()
            .map(|(_, n)| n)
            .sum();
        assert_eq!(printed + reported + left, 10_000);
    }

    fn args(line: &[&str]) -> RosArgs {
        let argv = ["pta_walker", "--ros-args"]
            .iter()
            .chain(line)
            .map(|s| s.to_string());
        ros_args::parse_args(argv).expect("valid test arguments").0
    }

    #[test]
    fn levels_follow_ros_args_with_a_warn_floor_for_dependencies() {
        let c = LevelConfig::from_args(&args(&[]));
        assert_eq!(c.default, LogSeverity::Warn);
        assert!(c.enabled(log::Level::Warn, "rustdds::rtps::writer"));
        assert!(c.enabled(log::Level::Error, "ros2_client"));
        assert!(!c.enabled(log::Level::Info, "rustdds::rtps::writer"));
        assert_eq!(c.max_level(), log::LevelFilter::Warn);
        // a stricter default applies; a more verbose one does not open the dependencies
        let c = LevelConfig::from_args(&args(&["--log-level", "error"]));
        assert!(!c.enabled(log::Level::Warn, "rustdds"));
        assert!(c.enabled(log::Level::Error, "rustdds"));
        let c = LevelConfig::from_args(&args(&["--log-level", "debug"]));
        assert!(!c.enabled(log::Level::Info, "rustdds"));
        // naming a dependency (or an ancestor) does; the most specific name wins
        let c = LevelConfig::from_args(&args(&[
            "--log-level",
            "rustdds.rtps:=error",
            "--log-level",
            "rustdds:=debug",
        ]));
        assert!(c.enabled(log::Level::Debug, "rustdds::dds::participant"));
        assert!(!c.enabled(log::Level::Trace, "rustdds::dds::participant"));
        assert!(!c.enabled(log::Level::Warn, "rustdds::rtps::writer"));
        assert!(c.enabled(log::Level::Error, "rustdds::rtps::writer"));
        assert!(!c.enabled(log::Level::Debug, "rustdds_extra"));
        assert!(!c.enabled(log::Level::Info, "ros2_client::node"));
        assert_eq!(c.max_level(), log::LevelFilter::Debug);
        assert_eq!(logger_name("rustdds::rtps::writer"), "rustdds.rtps.writer");
    }

    #[test]
    fn a_count_of_nothing_matched_is_no_error() {
        let text = "get_subscription_count: Publisher GUID {..} not known to node.";
        assert_eq!(
            effective_severity(log::Level::Error, "ros2_client::node", text),
            LogSeverity::Debug
        );
        assert_eq!(
            effective_severity(log::Level::Error, "ros2_client::node", "something else"),
            LogSeverity::Error
        );
        assert_eq!(
            effective_severity(log::Level::Warn, "rustdds::rtps::writer", text),
            LogSeverity::Warn
        );
        let locators = "send_message_to_readers: No locators for RtpsReaderProxy { .. }";
        assert_eq!(
            effective_severity(log::Level::Warn, "rustdds::rtps::writer", locators),
            LogSeverity::Debug
        );
    }
}
