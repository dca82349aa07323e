//! Real-time mode (`--realtime-priority N`, parameter `realtime.priority`): the control thread
//! on `SCHED_FIFO` at N, RustDDS's event-loop thread (the one that takes samples off the
//! sockets and stamps their arrival) on `SCHED_FIFO` at N - 1, and the whole process's memory
//! locked (`mlockall(MCL_CURRENT | MCL_FUTURE)`) with the control thread's stack pre-faulted.
//!
//! Asking for it and not getting it is an error that stops start-up, with the errno, the
//! limit that refused it and what to change: a robot that was meant to run real-time must not
//! walk on best effort without anyone noticing.
//!
//! Why these threads: the control thread is the loop itself. Input freshness is judged by the
//! arrival time RustDDS's event-loop thread stamps on each sample, and that thread also sends
//! what the loop publishes, so it is the other thread on the path from a sensor to a setpoint;
//! one priority below the loop, so that a flood it has to receive cannot delay a tick. The
//! `ros-executor` thread (parameter services, graph events, `/clock`) stays on the normal
//! scheduler: nothing on it is on that path (under `use_sim_time` `/clock` paces the loop, and
//! a slow simulator clock only slows the simulation). Threads the control thread starts later
//! (the recorder) do not inherit the policy (`SCHED_RESET_ON_FORK`).

use std::fmt::Write as _;

/// Highest `SCHED_FIFO` priority on Linux.
pub const MAX_PRIORITY: i32 = 99;
/// How much of the control thread's stack is touched before the loop starts, so that the loop
/// never takes a page fault to grow it.
const STACK_PREFAULT: usize = 512 * 1024;
/// Headroom that RLIMIT_MEMLOCK must leave above what is locked at start-up: with
/// `MCL_FUTURE` every later allocation is locked too, and one the limit refuses fails (the
/// process would abort mid-walk), so a limit that tight is refused at start-up.
const MEMLOCK_HEADROOM: u64 = 256 * 1024 * 1024;

/// Where the request came from, for the error message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    pub priority: i32,
    /// `--realtime-priority 80` or `realtime.priority = 80`.
    pub origin: String,
}

/// What real-time mode got.
#[derive(Debug, Clone)]
pub struct Granted {
    pub priority: i32,
    /// RustDDS event-loop threads set to `priority - 1` (thread id, name).
    pub receive_threads: Vec<(i32, String)>,
    /// Locked memory right after `mlockall`, kB (`VmLck`).
    pub locked_kb: u64,
}

impl Granted {
    pub fn describe(&self) -> String {
        let mut s = format!(
            "real-time mode: control thread SCHED_FIFO {}, ",
            self.priority
        );
        if self.receive_threads.is_empty() {
            s += "no RustDDS event-loop thread found (left on the normal scheduler), ";
        }
        for (tid, name) in &self.receive_threads {
            let _ = write!(
                s,
                "'{name}' (tid {tid}) SCHED_FIFO {}, ",
                receive_priority(self.priority)
            );
        }
        let _ = write!(
            s,
            "memory locked ({:.1} MB)",
            self.locked_kb as f64 / 1024.0
        );
        s
    }
}

/// Why real-time mode could not be entered: the whole message for the user.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct RealtimeError(pub String);

/// The priority of RustDDS's event loop for a control thread at `p`.
pub fn receive_priority(p: i32) -> i32 {
    (p - 1).max(1)
}

fn errno_text(e: &std::io::Error) -> String {
    let name = match e.raw_os_error() {
        Some(libc::EPERM) => "EPERM",
        Some(libc::ENOMEM) => "ENOMEM",
        Some(libc::EINVAL) => "EINVAL",
        Some(libc::EAGAIN) => "EAGAIN",
        Some(libc::ESRCH) => "ESRCH",
        _ => "errno",
    };
    format!("{name} ({e})")
}

/// (soft, hard) of a resource limit; `None` is unlimited.
fn rlimit(resource: libc::__rlimit_resource_t) -> (Option<u64>, Option<u64>) {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes one rlimit into the struct we own.
    if unsafe { libc::getrlimit(resource, &mut r) } != 0 {
        return (None, None);
    }
    let lim = |v: libc::rlim_t| (v != libc::RLIM_INFINITY).then_some(v);
    (lim(r.rlim_cur), lim(r.rlim_max))
}

fn show_limit(v: Option<u64>, unit: u64, suffix: &str) -> String {
    match v {
        None => "unlimited".into(),
        Some(v) => format!("{}{suffix}", v / unit),
    }
}

/// The effective capability bit `cap` of this process (from /proc/self/status).
fn has_capability(cap: u32) -> Option<bool> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let hex = status
        .lines()
        .find_map(|l| l.strip_prefix("CapEff:"))?
        .trim();
    let bits = u64::from_str_radix(hex, 16).ok()?;
    Some(bits & (1u64 << cap) != 0)
}

const CAP_IPC_LOCK: u32 = 14;
const CAP_SYS_NICE: u32 = 23;

fn capability_note(cap: u32, name: &str) -> String {
    match has_capability(cap) {
        Some(true) => format!("the process has {name}"),
        Some(false) => format!("the process lacks {name}"),
        None => format!("{name}: unknown"),
    }
}

/// `VmLck` of this process, kB.
pub fn locked_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmLck:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// Locks all current and future memory of the process.
fn lock_memory(req: &Request) -> Result<u64, RealtimeError> {
    // SAFETY: mlockall takes flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    let (soft, hard) = rlimit(libc::RLIMIT_MEMLOCK);
    let limits = format!(
        "RLIMIT_MEMLOCK is {} (hard {}; `ulimit -l`), {}",
        show_limit(soft, 1024, " KiB"),
        show_limit(hard, 1024, " KiB"),
        capability_note(CAP_IPC_LOCK, "CAP_IPC_LOCK")
    );
    let fix = "Raise the limit (`ulimit -l unlimited` in the shell that starts the node, \
               `<user> - memlock unlimited` in /etc/security/limits.conf, \
               `LimitMEMLOCK=infinity` in a systemd unit, `--ulimit memlock=-1` for docker) \
               or give the binary CAP_IPC_LOCK (`setcap cap_ipc_lock,cap_sys_nice+ep`)";
    if rc != 0 {
        let e = std::io::Error::last_os_error();
        return Err(RealtimeError(format!(
            "real-time mode ({}): cannot lock the process's memory: mlockall(MCL_CURRENT | MCL_FUTURE) failed: {}; {limits}. {fix}; or start without real-time mode.",
            req.origin,
            errno_text(&e)
        )));
    }
    let locked = locked_kb();
    let capable = has_capability(CAP_IPC_LOCK) == Some(true);
    if let (Some(limit), false) = (soft, capable) {
        if limit < locked * 1024 + MEMLOCK_HEADROOM {
            // SAFETY: undoes the lock taken above.
            unsafe { libc::munlockall() };
            return Err(RealtimeError(format!(
                "real-time mode ({}): memory locked ({} KiB), but {limits}: every later allocation is locked too (MCL_FUTURE) and fewer than {} MiB are left for them, so the node could fail mid-walk. {fix}; or start without real-time mode.",
                req.origin,
                locked,
                MEMLOCK_HEADROOM / (1024 * 1024)
            )));
        }
    }
    Ok(locked)
}

/// Touches `STACK_PREFAULT` bytes of the calling thread's stack (locked by `MCL_FUTURE` as
/// they fault in), so the loop never grows its stack through a page fault.
#[inline(never)]
fn prefault_stack() {
    let mut buf = [0u8; STACK_PREFAULT];
    // black_box: the writes must happen.
    std::hint::black_box(&mut buf);
    for i in (0..STACK_PREFAULT).step_by(4096) {
        // SAFETY: in bounds; volatile so the page is really written.
        unsafe { std::ptr::write_volatile(buf.as_mut_ptr().add(i), 1) };
    }
    std::hint::black_box(&buf);
}

/// `sched_setscheduler(tid, SCHED_FIFO [| SCHED_RESET_ON_FORK], priority)`; tid 0 is the
/// calling thread.
fn set_fifo(tid: i32, priority: i32, reset_on_fork: bool) -> std::io::Result<()> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    let policy = libc::SCHED_FIFO
        | if reset_on_fork {
            libc::SCHED_RESET_ON_FORK
        } else {
            0
        };
    // SAFETY: param is a valid sched_param; tid names a thread of this process or 0.
    if unsafe { libc::sched_setscheduler(tid, policy, &param) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

fn sched_refused(req: &Request, what: &str, priority: i32, e: &std::io::Error) -> RealtimeError {
    let (soft, hard) = rlimit(libc::RLIMIT_RTPRIO);
    RealtimeError(format!(
        "real-time mode ({}): {what} cannot run on SCHED_FIFO at priority {priority}: sched_setscheduler failed: {}; RLIMIT_RTPRIO is {} (hard {}; `ulimit -r`), {}. \
         Run the node with CAP_SYS_NICE (as root, `setcap cap_sys_nice,cap_ipc_lock+ep` on the binary, `--cap-add SYS_NICE` for docker) \
         or raise the limit (`ulimit -r {priority}` in the shell that starts it, `<user> - rtprio {priority}` in /etc/security/limits.conf, \
         `LimitRTPRIO={priority}` in a systemd unit); where a cgroup gives real-time tasks no CPU time (docker without `--cpu-rt-runtime`, \
         cgroup v1 with CONFIG_RT_GROUP_SCHED) even root is refused; or start without real-time mode.",
        req.origin,
        errno_text(e),
        show_limit(soft, 1, ""),
        show_limit(hard, 1, ""),
        capability_note(CAP_SYS_NICE, "CAP_SYS_NICE"),
    ))
}

/// Threads of this process whose name starts with `prefix` (thread id, name).
fn threads_named(prefix: &str) -> Vec<(i32, String)> {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return Vec::new();
    };
    let mut out: Vec<(i32, String)> = dir
        .filter_map(|e| {
            let e = e.ok()?;
            let tid: i32 = e.file_name().to_str()?.parse().ok()?;
            let name = std::fs::read_to_string(e.path().join("comm")).ok()?;
            let name = name.trim_end().to_string();
            name.starts_with(prefix).then_some((tid, name))
        })
        .collect();
    out.sort();
    out
}

/// The name RustDDS gives its event-loop thread ("RustDDS Participant N event loop"), as the
/// kernel keeps it (15 bytes).
const RUSTDDS_EVENT_LOOP: &str = "RustDDS Partici";

/// Enters real-time mode on the calling thread (the control thread): memory locked, stack
/// pre-faulted, SCHED_FIFO at `req.priority`, RustDDS's event loop one below. Call it after
/// the DDS participant exists and before the loop starts.
pub fn enter(req: &Request) -> Result<Granted, RealtimeError> {
    if !(1..=MAX_PRIORITY).contains(&req.priority) {
        return Err(RealtimeError(format!(
            "real-time mode ({}): priority {} is not a SCHED_FIFO priority (1 to {MAX_PRIORITY})",
            req.origin, req.priority
        )));
    }
    let locked = lock_memory(req)?;
    prefault_stack();
    set_fifo(0, req.priority, true)
        .map_err(|e| sched_refused(req, "the control thread", req.priority, &e))?;
    let receive_threads = threads_named(RUSTDDS_EVENT_LOOP);
    let rp = receive_priority(req.priority);
    for (tid, name) in &receive_threads {
        set_fifo(*tid, rp, false).map_err(|e| {
            sched_refused(
                req,
                &format!("RustDDS's event-loop thread '{name}'"),
                rp,
                &e,
            )
        })?;
    }
    Ok(Granted {
        priority: req.priority,
        receive_threads,
        locked_kb: locked.max(locked_kb()),
    })
}

/// The calling thread's scheduling, for diagnostics: `SCHED_FIFO 80` or `SCHED_OTHER`.
pub fn current_thread_policy() -> String {
    // SAFETY: queries of the calling thread.
    let policy = unsafe { libc::sched_getscheduler(0) };
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: param is ours.
    let _ = unsafe { libc::sched_getparam(0, &mut param) };
    match policy & !libc::SCHED_RESET_ON_FORK {
        libc::SCHED_FIFO => format!("SCHED_FIFO {}", param.sched_priority),
        libc::SCHED_RR => format!("SCHED_RR {}", param.sched_priority),
        libc::SCHED_OTHER => "SCHED_OTHER".into(),
        libc::SCHED_BATCH => "SCHED_BATCH".into(),
        libc::SCHED_IDLE => "SCHED_IDLE".into(),
        p => format!("policy {p}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_priorities_are_refused_before_anything_changes() {
        for p in [0, -1, 100] {
            let e = enter(&Request {
                priority: p,
                origin: format!("--realtime-priority {p}"),
            })
            .unwrap_err();
            assert!(e.0.contains("not a SCHED_FIFO priority (1 to 99)"), "{e}");
            assert!(e.0.contains(&format!("--realtime-priority {p}")), "{e}");
        }
        assert_eq!(locked_kb(), 0, "nothing was locked");
        assert_eq!(current_thread_policy(), "SCHED_OTHER");
    }

    #[test]
    fn the_receive_thread_is_one_below_the_loop_and_never_below_1() {
        assert_eq!(receive_priority(80), 79);
        assert_eq!(receive_priority(2), 1);
        assert_eq!(receive_priority(1), 1);
    }
}
