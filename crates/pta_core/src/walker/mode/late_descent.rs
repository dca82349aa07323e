//! The ground is lower than planned: at the planned end of the single support the swing foot
//! had no contact, so it keeps descending slowly, C1 from rest, to a bounded depth. A contact
//! during the descent ends the phase there; none by its end means no ground within reach.

use super::super::context::{TickContext, TickState};
use super::super::events::{Event, Touchdown};
use super::super::planning::drop_lookahead;
use super::super::timeline::Scheduled;
use super::swing::{self, Ended};
use crate::frames::Side;
use crate::gait::hermite::Cubic;
use crate::gait::trajectory::{Axis, Phase};

/// Instants of the descent put through the planning IK for each candidate depth (the legs
/// move slowly and smoothly there: the joints are monotonic between them).
const DESCENT_CHECKS: usize = 16;
/// How finely the reach-limited depth is found [m].
const DEPTH_RESOLUTION: f64 = 1e-4;

/// Extends `phase` (a single support with `swing` swinging) by a descent of `depth` at speed
/// `v`, with ramps of `ramp` seconds (shortened for a small depth): the swing foot and the hip
/// go down by `depth`, C1 from rest to rest, and the hip comes to rest in x. Returns the
/// extended duration.
fn descend(phase: &mut Phase, swing: Side, depth: f64, v: f64, ramp: f64) -> f64 {
    let ramp = ramp.min(depth / v);
    let cruise = ((depth - v * ramp) / v).max(0.0);
    let lower = |axis: Axis| {
        let end = axis.end();
        let (z0, z1) = (end.p, end.p - 0.5 * v * ramp);
        let z2 = z1 - v * cruise;
        let mut axis = axis.then(Cubic::hermite(z0, end.v, z1, -v, ramp));
        if cruise > 0.0 {
            axis = axis.then(Cubic::hermite(z1, -v, z2, -v, cruise));
        }
        axis.then(Cubic::hermite(z2, -v, z0 - depth, 0.0, ramp))
    };
    let descent = 2.0 * ramp + cruise;
    if descent <= 0.0 {
        return phase.duration;
    }
    let foot = &mut phase.feet[swing.index()];
    foot.axes[2] = lower(foot.axes[2]);
    phase.hip.axes[2] = lower(phase.hip.axes[2]);
    let hip = &mut phase.hip.axes[0];
    let x = hip.end();
    let stop = (0.5 * descent).max(ramp);
    *hip = hip.then(Cubic::hermite(x.p, x.v, x.p + 0.5 * x.v * stop, 0.0, stop));
    phase.duration += descent;
    phase.duration
}

/// What a tick of the descent decided.
pub(super) enum Descent {
    /// Still descending.
    Descending(LateDescent),
    /// The swing's end is decided.
    Ended(Ended),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateDescent {
    /// The foot descending.
    swing: Side,
    /// The single support's planned duration, before the extension.
    nominal: f64,
    /// Carried over from the single support. The descent begins at the planned end, so this
    /// decides nothing unless the time runs backwards (a clock reset) into the planned phase.
    swing_released: bool,
}

impl LateDescent {
    /// Extends the current single support by the descent: the swing foot accelerates to the
    /// late-descent speed within the settle time, descends at that speed and comes to rest at
    /// most `late_descent_max` below the planned landing height; the hip comes to rest in x
    /// and descends with the foot (the stance knee bends), so that a foot landing lower is
    /// under a hip at the walking height above it, as the planner keeps it. The depth ends
    /// where the legs end: where the planning IK (URDF limits with the planning headroom)
    /// still holds over the whole descent; a shorter search than asked is reported. What was
    /// planned after the phase goes. `nominal` and `swing_released` come from the single
    /// support being extended.
    pub(super) fn begin(
        swing: Side,
        nominal: f64,
        swing_released: bool,
        ctx: &TickContext,
        st: &mut TickState,
    ) -> LateDescent {
        let c = &ctx.params.contact;
        let asked = c.late_descent_max;
        let cur = st.plan.timeline.current_mut();
        let planned = cur.phase;
        let limits = ctx.params.gait.planning_limits();
        let fits = |depth: f64| {
            let mut phase = planned;
            let end = descend(
                &mut phase,
                swing,
                depth,
                c.late_descent_speed,
                c.settle_time,
            );
            (0..=DESCENT_CHECKS).all(|i| {
                let t = nominal + (end - nominal) * i as f64 / DESCENT_CHECKS as f64;
                let x = phase.eval(t);
                ctx.model
                    .solve_legs_for_planning(&x.hip, &x.feet, &limits)
                    .is_ok()
            })
        };
        let depth = if fits(asked) {
            asked
        } else {
            // The planned landing itself fits (the step was planned inside the limits), and
            // what fits is an interval from it: bisect its end.
            let (mut lo, mut hi) = (0.0, asked);
            while hi - lo > DEPTH_RESOLUTION {
                let mid = 0.5 * (lo + hi);
                if fits(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            st.events.push(Event::DescentLimited {
                side: swing,
                depth: lo,
                asked,
            });
            st.counters.limited_descents += 1;
            lo
        };
        descend(
            &mut cur.phase,
            swing,
            depth,
            c.late_descent_speed,
            c.settle_time,
        );
        drop_lookahead(st);
        LateDescent {
            swing,
            nominal,
            swing_released,
        }
    }

    /// The side of the foot descending.
    pub fn swing(&self) -> Side {
        self.swing
    }

    /// The single support's planned duration, before the extension.
    pub fn nominal(&self) -> f64 {
        self.nominal
    }

    /// Touchdown decisions with live sensors, `local` seconds into the extended phase `cur`.
    pub(super) fn decide(
        mut self,
        ctx: &TickContext,
        st: &mut TickState,
        cur: &Scheduled,
        local: f64,
    ) -> Descent {
        let swing = self.swing;
        let sole = swing::read_sole(ctx, swing, &mut self.swing_released, self.nominal, local);
        if sole.loaded && local < cur.phase.duration {
            let early = sole.early;
            let late = local >= self.nominal;
            if early || late {
                let kind = if early {
                    Touchdown::Early
                } else {
                    Touchdown::Late
                };
                return Descent::Ended(swing::touchdown_now(ctx, st, swing, kind, local));
            }
            return Descent::Descending(self);
        }
        if local < cur.phase.duration {
            return Descent::Descending(self);
        }
        if swing::touching(ctx, swing) {
            return Descent::Ended(swing::touchdown_at_end(
                ctx,
                st,
                swing,
                Touchdown::Late,
                local,
            ));
        }
        Descent::Ended(swing::no_ground(ctx, st, swing, local))
    }
}
