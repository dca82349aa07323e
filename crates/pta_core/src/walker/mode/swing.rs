//! What the single-support modes share: the end of a swing, however it is found.

use super::super::context::{TickContext, TickState};
use super::super::events::{Event, Touchdown};
use super::super::planning::drop_lookahead;
use super::super::timeline::Scheduled;
use super::swing_ended::SwingEnded;
use crate::frames::Side;

/// A swing whose end was decided, and whether deciding it changed the timeline.
pub(super) struct Ended {
    pub ended: SwingEnded,
    pub replanned: bool,
}

/// The swing sole's reading this tick, for the touchdown decisions of the single-support modes.
pub(super) struct SoleReading {
    pub loaded: bool,
    /// A load now is an early touchdown: before the planned end `nominal`, after
    /// `contact.min_swing_fraction` of it, and after the sole was seen unloaded (a load before
    /// that is the weight it carried at lift-off).
    pub early: bool,
}

/// Reads the swing sole `local` seconds into a single support planned for `nominal` seconds;
/// `released` becomes true once the sole is seen unloaded.
pub(super) fn read_sole(
    ctx: &TickContext,
    swing: Side,
    released: &mut bool,
    nominal: f64,
    local: f64,
) -> SoleReading {
    let loaded = ctx.sensors.loaded(swing);
    if !loaded {
        *released = true;
    }
    let min_t = ctx.params.contact.min_swing_fraction * nominal;
    SoleReading {
        loaded,
        early: local < nominal && *released && local >= min_t,
    }
}

/// Open loop: the single support has run its planned time (reported every tick from its end
/// until the next phase takes over).
pub(super) fn timed_touchdown(
    ctx: &TickContext,
    st: &mut TickState,
    swing: Side,
    cur: &Scheduled,
    local: f64,
) {
    if !ctx.sensors.live() && local >= cur.phase.duration && st.plan.timeline.len() > 1 {
        st.events.push(Event::Touchdown {
            side: swing,
            kind: Touchdown::Timed,
            at: cur.phase.duration,
        });
    }
}

/// The swing foot touched down before the end of its phase (`Early` or `Late`): the single
/// support ends there, and what was planned after it goes.
pub(super) fn touchdown_now(st: &mut TickState, swing: Side, kind: Touchdown, local: f64) -> Ended {
    if kind == Touchdown::Early {
        st.counters.early_touchdowns += 1;
    } else {
        st.counters.late_touchdowns += 1;
    }
    st.events.push(Event::Touchdown {
        side: swing,
        kind,
        at: local,
    });
    st.plan.timeline.current_mut().phase.duration = local.max(1e-6);
    drop_lookahead(st);
    Ended {
        ended: SwingEnded::new(swing, kind),
        replanned: true,
    }
}

/// The swing foot touches at the end of its phase (`OnTime` or `Late`): the phase ends as
/// planned.
pub(super) fn touchdown_at_end(
    st: &mut TickState,
    swing: Side,
    kind: Touchdown,
    local: f64,
) -> Ended {
    st.events.push(Event::Touchdown {
        side: swing,
        kind,
        at: local,
    });
    if kind == Touchdown::Late {
        st.counters.late_touchdowns += 1;
    }
    Ended {
        ended: SwingEnded::new(swing, kind),
        replanned: false,
    }
}

/// No ground within reach: do not walk on into it. The step ends in double support and the
/// robot stops there, until a new command.
pub(super) fn no_ground(st: &mut TickState, swing: Side, local: f64) -> Ended {
    st.counters.landings_without_contact += 1;
    st.events.push(Event::Touchdown {
        side: swing,
        kind: Touchdown::NoContact,
        at: local,
    });
    st.request.stop();
    drop_lookahead(st);
    Ended {
        ended: SwingEnded::new(swing, Touchdown::NoContact),
        replanned: true,
    }
}

/// At the planned end the foot is on the ground it expected, at rest, and carries little until
/// the double support shifts the weight: touching (above the release level of the hysteresis)
/// is enough.
pub(super) fn touching(ctx: &TickContext, swing: Side) -> bool {
    ctx.sensors.loaded(swing) || ctx.sensors.sole_force(swing) > ctx.params.contact.release_force
}
