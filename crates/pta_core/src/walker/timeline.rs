//! The phases planned so far, each with its absolute start time: the current one first, then
//! what the walker has already planned beyond it (enough to fill the setpoint window). This is
//! the plan only: what the current phase has decided (a touchdown, a late descent) is the
//! state of the walker's mode.

use crate::gait::trajectory::{CartesianTargets, Phase};
use std::sync::atomic::{AtomicU64, Ordering};

/// Revisions of scheduled phases, unique in the process: a phase keeps its revision while
/// nothing changes it, so what was computed from it may be reused (the setpoint window's
/// points, [`super::output`]).
static NEXT_REVISION: AtomicU64 = AtomicU64::new(1);

fn next_revision() -> u64 {
    NEXT_REVISION.fetch_add(1, Ordering::Relaxed)
}

/// Most phases planned at once: current, and a double + single support ahead, and a spare.
pub const MAX_PHASES: usize = 4;

/// A phase and when it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scheduled {
    pub t0: f64,
    pub phase: Phase,
}

impl Scheduled {
    pub fn new(t0: f64, phase: Phase) -> Scheduled {
        Scheduled { t0, phase }
    }
    pub fn end(&self) -> f64 {
        self.t0 + self.phase.duration
    }
}

#[derive(Clone, Debug)]
pub struct Timeline {
    items: [Scheduled; MAX_PHASES],
    /// Each item's revision: new whenever the item is scheduled or may have been changed.
    revisions: [u64; MAX_PHASES],
    len: usize,
}

impl Timeline {
    pub fn new(first: Scheduled) -> Timeline {
        Timeline {
            items: [first; MAX_PHASES],
            revisions: [next_revision(); MAX_PHASES],
            len: 1,
        }
    }

    pub fn current(&self) -> &Scheduled {
        &self.items[0]
    }

    /// The current phase, to change: it gets a new revision.
    pub fn current_mut(&mut self) -> &mut Scheduled {
        self.revisions[0] = next_revision();
        &mut self.items[0]
    }

    /// The `i`-th phase (0: the current one); panics past `len()`.
    pub fn get(&self, i: usize) -> &Scheduled {
        &self.items[..self.len][i]
    }

    pub fn last(&self) -> &Scheduled {
        &self.items[self.len - 1]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn end_time(&self) -> f64 {
        self.last().end()
    }

    /// Appends a phase; false if the timeline is full (the caller plans less far ahead).
    pub fn push(&mut self, s: Scheduled) -> bool {
        if self.len == MAX_PHASES {
            return false;
        }
        self.items[self.len] = s;
        self.revisions[self.len] = next_revision();
        self.len += 1;
        true
    }

    /// Room for `n` more phases.
    pub fn has_room(&self, n: usize) -> bool {
        self.len + n <= MAX_PHASES
    }

    /// Drops the current phase (it has ended); keeps at least one.
    pub fn pop_front(&mut self) -> bool {
        if self.len <= 1 {
            return false;
        }
        self.items.copy_within(1..self.len, 0);
        self.revisions.copy_within(1..self.len, 0);
        self.len -= 1;
        true
    }

    /// Forgets everything planned after the current phase.
    pub fn truncate_after_current(&mut self) {
        self.len = 1;
    }

    /// The phase that is active at `t` and the time into it; past the end, the last phase.
    pub fn at(&self, t: f64) -> (&Scheduled, f64) {
        let (s, local, _) = self.at_revision(t);
        (s, local)
    }

    /// [`Timeline::at`], and the revision of the phase: what `t` evaluates to is the same
    /// while the phase at `t` has the same revision.
    pub fn at_revision(&self, t: f64) -> (&Scheduled, f64, u64) {
        for (s, &r) in self.items[..self.len].iter().zip(&self.revisions) {
            if t < s.end() {
                return (s, t - s.t0, r);
            }
        }
        let s = self.last();
        (s, t - s.t0, self.revisions[self.len - 1])
    }

    /// All targets at `t`.
    pub fn eval(&self, t: f64) -> CartesianTargets {
        let (s, local) = self.at(t);
        s.phase.eval(local)
    }
}
