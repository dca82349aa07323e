//! The phases planned so far, each with its absolute start time: the current one first, then
//! what the walker has already planned beyond it (enough to fill the setpoint window). This is
//! the plan only: what the current phase has decided (a touchdown, a late descent) is the
//! state of the walker's mode.

use crate::gait::trajectory::{CartesianTargets, Phase};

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
    len: usize,
}

impl Timeline {
    pub fn new(first: Scheduled) -> Timeline {
        Timeline {
            items: [first; MAX_PHASES],
            len: 1,
        }
    }

    pub fn current(&self) -> &Scheduled {
        &self.items[0]
    }

    pub fn current_mut(&mut self) -> &mut Scheduled {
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
        self.len -= 1;
        true
    }

    /// Forgets everything planned after the current phase.
    pub fn truncate_after_current(&mut self) {
        self.len = 1;
    }

    /// The phase that is active at `t` and the time into it; past the end, the last phase.
    pub fn at(&self, t: f64) -> (&Scheduled, f64) {
        for s in &self.items[..self.len] {
            if t < s.end() {
                return (s, t - s.t0);
            }
        }
        let s = self.last();
        (s, t - s.t0)
    }

    /// All targets at `t`.
    pub fn eval(&self, t: f64) -> CartesianTargets {
        let (s, local) = self.at(t);
        s.phase.eval(local)
    }
}
