//! What the single-support modes share: the end of a swing, however it is found.

use super::super::context::{TickContext, TickState};
use super::super::events::{Event, Touchdown};
use super::super::planning::drop_lookahead;
use super::super::timeline::Scheduled;
use super::swing_ended::SwingEnded;
use crate::frames::Side;
use crate::gait::hermite::Cubic;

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
            height: None,
        });
    }
}

/// A touchdown, `local` seconds into the single support: reported, and the landing bias
/// learns from where the swing foot's command was. Returns the touchdown's height error.
fn record_touchdown(
    ctx: &TickContext,
    st: &mut TickState,
    swing: Side,
    kind: Touchdown,
    local: f64,
) -> Option<f64> {
    let z = st.plan.timeline.current().phase.feet[swing.index()]
        .eval(local)
        .p
        .z();
    let height = st.plan.landing_bias.learn(&ctx.params.contact, swing, z);
    st.events.push(Event::Touchdown {
        side: swing,
        kind,
        at: local,
        height,
    });
    height
}

/// The swing foot touched down before the end of its phase (`Early` or `Late`): the single
/// support ends there, and what was planned after it goes.
pub(super) fn touchdown_now(
    ctx: &TickContext,
    st: &mut TickState,
    swing: Side,
    kind: Touchdown,
    local: f64,
) -> Ended {
    let height = record_touchdown(ctx, st, swing, kind, local);
    if kind == Touchdown::Early {
        st.counters.early_touchdowns += 1;
    } else {
        st.counters.late_touchdowns += 1;
    }
    st.plan.timeline.current_mut().phase.duration = local.max(1e-6);
    drop_lookahead(st);
    Ended {
        ended: SwingEnded::new(swing, kind, height),
        replanned: true,
    }
}

/// The swing foot touches at the end of its phase (`OnTime` or `Late`): the phase ends as
/// planned.
pub(super) fn touchdown_at_end(
    ctx: &TickContext,
    st: &mut TickState,
    swing: Side,
    kind: Touchdown,
    local: f64,
) -> Ended {
    let height = record_touchdown(ctx, st, swing, kind, local);
    if kind == Touchdown::Late {
        st.counters.late_touchdowns += 1;
    }
    Ended {
        ended: SwingEnded::new(swing, kind, height),
        replanned: false,
    }
}

/// No ground within reach: do not walk on into it. The swing foot goes back to where it
/// lifted off (up to the forward swing's apex, back over the spot, down onto it; Ts / 2 each, C1 from rest to rest) while the hip returns to the
/// walking height above the lower foot; the step ends in double support on known ground and
/// the robot stops there, until a new command.
pub(super) fn no_ground(ctx: &TickContext, st: &mut TickState, swing: Side, local: f64) -> Ended {
    st.counters.landings_without_contact += 1;
    st.plan.landing_bias.forget(swing);
    st.events.push(Event::Touchdown {
        side: swing,
        kind: Touchdown::NoContact,
        at: local,
        height: None,
    });
    let gait = &ctx.params.gait;
    let half = 0.5 * gait.single_support_duration;
    let phase = &mut st.plan.timeline.current_mut().phase;
    let stance = phase.feet[swing.other().index()].end().p;
    let foot = &mut phase.feet[swing.index()];
    let (lift, here) = (foot.start().p, foot.end().p);
    // The forward swing's apex (its first piece ends there, Eq. 21): the swing height above
    // the higher of the lift-off spot and the planned landing.
    let apex = foot.axes[2]
        .pieces()
        .next()
        .map_or(lift.z(), |(_, c)| c.end().p);
    let top = apex.max(lift.z() + gait.swing_height);
    for i in 0..2 {
        let p = lift.coords[i];
        let axis = foot.axes[i];
        let q = axis.end().p;
        foot.axes[i] = axis
            .then(Cubic::constant(q, half))
            .then(Cubic::hermite(q, 0.0, p, 0.0, half));
    }
    let z = foot.axes[2];
    foot.axes[2] = z
        .then(Cubic::hermite(here.z(), 0.0, top, 0.0, half))
        .then(Cubic::hermite(top, 0.0, lift.z(), 0.0, half));
    let hip = phase.hip.axes[2];
    let h = hip.end().p;
    phase.hip.axes[2] = hip.then(Cubic::hermite(
        h,
        0.0,
        stance.z().min(lift.z()) + gait.hip_height,
        0.0,
        half,
    ));
    phase.duration = local + 2.0 * half;
    st.request.stop();
    drop_lookahead(st);
    Ended {
        ended: SwingEnded::new(swing, Touchdown::NoContact, None),
        replanned: true,
    }
}

/// At the planned end the foot is on the ground it expected, at rest, and carries little until
/// the double support shifts the weight: touching (above the release level of the hysteresis)
/// is enough.
pub(super) fn touching(ctx: &TickContext, swing: Side) -> bool {
    ctx.sensors.loaded(swing) || ctx.sensors.sole_force(swing) > ctx.params.contact.release_force
}
