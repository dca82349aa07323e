//! Sleeping until the next tick is due or a sample of an input that may need an immediate
//! reaction (the foot pressure) arrives, whichever comes first.
//!
//! The subscriptions' readers are registered with a mio poll; the control thread sleeps in
//! `ppoll(2)` on that poll's descriptor with the remaining time at nanosecond resolution
//! (`epoll_wait`'s millisecond timeout would move the ticks), so the fixed-rate grid keeps its
//! precision and an arriving sample wakes the thread at once.

use std::os::fd::AsRawFd;
use std::time::{Duration, Instant};

/// The poll the control thread sleeps on.
pub struct InputWake {
    poll: mio::Poll,
    events: mio::Events,
}

impl InputWake {
    pub fn new() -> std::io::Result<InputWake> {
        Ok(InputWake {
            poll: mio::Poll::new()?,
            events: mio::Events::with_capacity(8),
        })
    }

    pub fn registry(&self) -> &mio::Registry {
        self.poll.registry()
    }

    /// Sleeps for `d` at most; true if a registered input woke it first.
    pub fn sleep(&mut self, d: Duration) -> bool {
        let until = Instant::now() + d;
        loop {
            let left = until.saturating_duration_since(Instant::now());
            let ts = libc::timespec {
                tv_sec: left.as_secs() as libc::time_t,
                tv_nsec: left.subsec_nanos() as libc::c_long,
            };
            let mut fd = libc::pollfd {
                fd: self.poll.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd and a valid timespec, both live across the call; no
            // signal mask is passed.
            let n = unsafe { libc::ppoll(&mut fd, 1, &ts, std::ptr::null()) };
            if n > 0 {
                // Take the readiness events (edge-triggered: the descriptor is quiet after).
                self.events.clear();
                let _ = self.poll.poll(&mut self.events, Some(Duration::ZERO));
                if !self.events.is_empty() {
                    return true;
                }
                if left.is_zero() {
                    return false;
                }
                continue;
            }
            if n < 0 && std::io::Error::last_os_error().kind() == std::io::ErrorKind::Interrupted {
                continue;
            }
            return false;
        }
    }
}
