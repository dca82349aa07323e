//! The walk's modes. Exactly one is active; it is the mode of the timeline's current phase, and
//! holds what that phase needs to decide between ticks. A transition consumes the mode and
//! returns the next one.
//!
//! ```text
//! Standing ──(walk requested, first design found; the stand ends)──> Starting
//! Starting ──> SingleSupport ──> DoubleSupport ──> SingleSupport ... ──> Stopping ──> Standing
//! SingleSupport ──(early / on-time touchdown, no ground)──> SwingEnded
//! SingleSupport ──(no contact at the planned end)──> LateDescent ──(touchdown, no ground)──> SwingEnded
//! SwingEnded ──(the phase ends)──> DoubleSupport (judging the landed foot's foothold) | Stopping
//! any mode but Standing ──(a fall predicted)──> Halting ──> Standing (halted)
//! SingleSupport ──(a push recognised, the capture point beyond the sole)──> Catching ──> Standing (walk goes on)
//! DoubleSupport ──(foothold rejected: re-place the foot)──> DoubleSupport (weight back)
//!               ──> SingleSupport (the re-placement) ──> ...
//! ```
//!
//! New behaviours (re-placing a foot, a catch step, a safe stop) are new variants here with
//! their own file, entered and left by transitions like these, not new flags.

mod catching;
mod double_support;
mod halting;
mod late_descent;
mod single_support;
mod standing;
mod starting;
mod stopping;
mod swing;
mod swing_ended;

pub use catching::Catching;
pub use double_support::DoubleSupport;
use double_support::Judged;
pub use halting::Halting;
use late_descent::Descent;
pub use late_descent::LateDescent;
pub use single_support::SingleSupport;
use single_support::Swing;
pub use standing::Standing;
pub use starting::Starting;
pub use stopping::Stopping;
use swing::Ended;
pub use swing_ended::SwingEnded;

use super::context::{TickContext, TickState};
use super::events::{Event, Touchdown};
use super::push::{CatchStep, Push};
use super::timeline::{Scheduled, MAX_PHASES};
use crate::frames::{Side, Support};
use crate::gait::trajectory::PhaseKind;

/// The walk's mode.
///
/// Standing carries a design search (~2 KB) inline: boxing it would allocate at transitions,
/// and the walker allocates nothing per tick; a mode is moved a few times per tick, which is
/// cheap next to the tick's IK.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Mode {
    /// Standing still; searching the first step's design while a walk is requested.
    Standing(Standing),
    /// The first weight shift from a stand onto the first stance foot.
    Starting(Starting),
    /// Double support between two steps: the weight shifts to the next stance foot.
    DoubleSupport(DoubleSupport),
    /// Single support with the swing foot in the air, as planned.
    SingleSupport(SingleSupport),
    /// Single support past its planned end without ground: the swing foot keeps descending.
    LateDescent(LateDescent),
    /// Single support whose end is decided (touchdown, or no ground): it runs out.
    SwingEnded(SwingEnded),
    /// The weight shift back to both feet, ending in a stand.
    Stopping(Stopping),
    /// A fall is predicted: feet down, hip lowered, weight onto both feet; a stand follows.
    Halting(Halting),
    /// A push was recognised in single support: a catch step, the hip settles; a stand follows.
    Catching(Catching),
}

impl Default for Mode {
    fn default() -> Mode {
        Mode::Standing(Standing::default())
    }
}

/// A mode after a decision, and whether the decision changed the timeline (then the tick looks
/// at the timeline again).
pub(super) struct Decided {
    pub mode: Mode,
    pub replanned: bool,
}

impl Decided {
    fn unchanged(mode: Mode) -> Decided {
        Decided {
            mode,
            replanned: false,
        }
    }
}

impl From<Ended> for Decided {
    fn from(e: Ended) -> Decided {
        Decided {
            mode: Mode::SwingEnded(e.ended),
            replanned: e.replanned,
        }
    }
}

impl From<Swing> for Decided {
    fn from(s: Swing) -> Decided {
        match s {
            Swing::Swinging(s) => Decided::unchanged(Mode::SingleSupport(s)),
            // Extending the phase changed the timeline.
            Swing::Descending(d) => Decided {
                mode: Mode::LateDescent(d),
                replanned: true,
            },
            Swing::Ended(e) => e.into(),
        }
    }
}

impl From<Judged> for Decided {
    fn from(j: Judged) -> Decided {
        match j {
            Judged::OnPlan(d) => Decided::unchanged(Mode::DoubleSupport(d)),
            // The current phase is cut; the re-placement's double support comes next.
            Judged::Replacing => Decided {
                mode: Mode::DoubleSupport(DoubleSupport::default()),
                replanned: true,
            },
        }
    }
}

impl From<Descent> for Decided {
    fn from(d: Descent) -> Decided {
        match d {
            Descent::Descending(d) => Decided::unchanged(Mode::LateDescent(d)),
            Descent::Ended(e) => e.into(),
        }
    }
}

impl Mode {
    /// The mode of a phase that has just become current.
    pub fn of(s: &Scheduled) -> Mode {
        match (s.phase.kind, s.phase.support) {
            (PhaseKind::Stand, _) => Mode::Standing(Standing::default()),
            (PhaseKind::Start, _) => Mode::Starting(Starting),
            (PhaseKind::Double, _) => Mode::DoubleSupport(DoubleSupport::default()),
            (PhaseKind::Stop, _) => Mode::Stopping(Stopping),
            (PhaseKind::Halt, _) => Mode::Halting(Halting),
            (PhaseKind::Catch, _) => Mode::Catching(Catching::default()),
            (PhaseKind::Single, Support::Single(stance)) => {
                Mode::SingleSupport(SingleSupport::new(stance.other(), s.phase.duration))
            }
            (PhaseKind::Single, Support::Both) => {
                // The planner makes every single support with one stance foot.
                debug_assert!(false, "a single support on both feet");
                Mode::DoubleSupport(DoubleSupport::default())
            }
        }
    }

    pub fn is_standing(&self) -> bool {
        matches!(self, Mode::Standing(_))
    }

    /// One of the single-support modes.
    pub fn in_single_support(&self) -> bool {
        matches!(
            self,
            Mode::SingleSupport(_) | Mode::LateDescent(_) | Mode::SwingEnded(_)
        )
    }

    /// A short name, for logs and diagnostics.
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Standing(_) => "standing",
            Mode::Starting(_) => "starting",
            Mode::DoubleSupport(_) => "double_support",
            Mode::SingleSupport(_) => "single_support",
            Mode::LateDescent(_) => "late_descent",
            Mode::SwingEnded(_) => "swing_ended",
            Mode::Stopping(_) => "stopping",
            Mode::Halting(_) => "halting",
            Mode::Catching(_) => "catching",
        }
    }

    pub fn is_halting(&self) -> bool {
        matches!(self, Mode::Halting(_))
    }

    /// A fall is predicted at `ctx.t`: the walk halts at once (see [`plan_halt`]); whatever
    /// the mode was deciding is dropped with it.
    ///
    /// [`plan_halt`]: super::planning::plan_halt
    pub(super) fn halt(self, ctx: &TickContext, st: &mut TickState) -> Mode {
        let cur = *st.plan.timeline.current();
        super::planning::plan_halt(ctx, st, &cur, ctx.t - cur.t0);
        enter_next_phase(st);
        Mode::Halting(Halting)
    }

    pub fn is_catching(&self) -> bool {
        matches!(self, Mode::Catching(_))
    }

    /// The swing foot of a single support whose foot is still in the air on its planned path
    /// (a catch step can take it elsewhere). Not while it searches lower ground: stepping down
    /// off an edge tips the robot too, and that is terrain, whose search goes on.
    pub fn swing_in_the_air(&self) -> Option<Side> {
        match self {
            Mode::SingleSupport(s) => Some(s.swing()),
            _ => None,
        }
    }

    /// A push is recognised at `ctx.t` while the foot `swing` is in the air: the catch step
    /// (see [`plan_catch`]) replaces the rest of the single support.
    ///
    /// [`plan_catch`]: super::capture::plan_catch
    pub(super) fn catch(
        self,
        ctx: &TickContext,
        st: &mut TickState,
        swing: Side,
        push: &Push,
    ) -> (Mode, CatchStep) {
        let cur = *st.plan.timeline.current();
        let catch = super::capture::plan_catch(ctx, st, &cur, ctx.t - cur.t0, swing, push);
        enter_next_phase(st);
        let step = catch.step;
        (Mode::Catching(Catching { step: Some(catch) }), step)
    }

    /// During a catch step: its landing follows the capture point of `push` (the IMU's latest
    /// sample; see [`follow_catch`]).
    ///
    /// [`follow_catch`]: super::capture::follow_catch
    pub(super) fn follow_catch(&mut self, ctx: &TickContext, st: &mut TickState, push: &Push) {
        if let Mode::Catching(Catching { step: Some(c) }) = self {
            *c = super::capture::follow_catch(ctx, st, *c, push);
        }
    }

    /// Starts a walk from a stand if one is requested (only the standing mode has anything to
    /// do here).
    pub(super) fn start_if_asked(self, ctx: &TickContext, st: &mut TickState) -> Mode {
        match self {
            Mode::Standing(s) => Mode::Standing(s.start_if_asked(ctx, st)),
            other => other,
        }
    }

    /// The tick's events: touchdowns in single support, and the end of each phase that ends
    /// by `ctx.t`, each moving to the next phase's mode.
    pub(super) fn advance(mut self, ctx: &TickContext, st: &mut TickState) -> Mode {
        // Bounded: each pass ends a phase or changes one; a tick cannot span more phases than
        // the timeline holds.
        for _ in 0..2 * MAX_PHASES {
            let cur = *st.plan.timeline.current();
            let local = ctx.t - cur.t0;
            let decided = self.decide(ctx, st, &cur, local);
            self = decided.mode;
            if decided.replanned {
                continue;
            }
            if ctx.t >= cur.end() && st.plan.timeline.len() > 1 {
                self = self.phase_ended(ctx, st);
                continue;
            }
            break;
        }
        self
    }

    /// The decisions of the mode within its phase, `local` seconds into it.
    fn decide(self, ctx: &TickContext, st: &mut TickState, cur: &Scheduled, local: f64) -> Decided {
        match self {
            Mode::SingleSupport(s) => {
                swing::timed_touchdown(ctx, st, s.swing(), cur, local);
                if ctx.sensors.live() {
                    s.decide(ctx, st, cur, local).into()
                } else {
                    Decided::unchanged(Mode::SingleSupport(s))
                }
            }
            Mode::LateDescent(d) => {
                swing::timed_touchdown(ctx, st, d.swing(), cur, local);
                if ctx.sensors.live() {
                    d.decide(ctx, st, cur, local).into()
                } else {
                    Decided::unchanged(Mode::LateDescent(d))
                }
            }
            Mode::SwingEnded(e) => {
                swing::timed_touchdown(ctx, st, e.swing(), cur, local);
                Decided::unchanged(Mode::SwingEnded(e))
            }
            Mode::DoubleSupport(d) => {
                if ctx.sensors.live() {
                    d.decide(ctx, st, cur, local).into()
                } else {
                    Decided::unchanged(Mode::DoubleSupport(d))
                }
            }
            other => Decided::unchanged(other),
        }
    }

    /// The current phase has ended: the next one becomes current, with its mode.
    fn phase_ended(self, ctx: &TickContext, st: &mut TickState) -> Mode {
        if matches!(self, Mode::SwingEnded(_)) && !std::mem::take(&mut st.plan.replacing) {
            // A landing from a commanded step: its foot has all its re-placements.
            st.plan.foot_replacements = 0;
        }
        let landed = match self {
            Mode::Standing(s) => {
                s.hand_over(st);
                None
            }
            // Judged only where the ground was not where the landing was planned: on the
            // planned ground a foothold is what the walk was designed on.
            Mode::SwingEnded(e)
                if e.how() != Touchdown::NoContact
                    && e.height()
                        .is_some_and(|h| h.abs() > ctx.params.contact.foothold_height) =>
            {
                Some(e.swing())
            }
            _ => None,
        };
        st.plan.timeline.pop_front();
        let next = *st.plan.timeline.current();
        if next.phase.kind == PhaseKind::Single {
            st.counters.steps += 1;
        }
        st.events.push(Event::PhaseStarted {
            kind: next.phase.kind,
            support: next.phase.support,
            step: next.phase.step,
        });
        match (landed, next.phase.kind) {
            // The foot that has just landed is judged as the weight comes onto it.
            (Some(side), PhaseKind::Double) => {
                Mode::DoubleSupport(DoubleSupport::after_landing(side))
            }
            _ => Mode::of(&next),
        }
    }
}

/// The current phase (cut short by a halt or a catch) gives way to the next one, which is
/// reported as begun.
fn enter_next_phase(st: &mut TickState) {
    st.plan.timeline.pop_front();
    let next = *st.plan.timeline.current();
    st.events.push(Event::PhaseStarted {
        kind: next.phase.kind,
        support: next.phase.support,
        step: next.phase.step,
    });
}
