//! The ground is lower than planned: at the planned end of the single support the swing foot
//! had no contact, so it keeps descending slowly, C1 from rest, to a bounded depth. A contact
//! during the descent ends the phase there; none by its end means no ground within reach.

use super::super::context::{TickContext, TickState};
use super::super::events::Touchdown;
use super::super::planning::drop_lookahead;
use super::super::timeline::Scheduled;
use super::swing::{self, Ended};
use crate::frames::Side;
use crate::gait::hermite::Cubic;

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
    /// late-descent speed within the settle time, descends at that speed and comes to rest
    /// `late_descent_max` below the planned landing height; the hip comes to rest. What was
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
        let (v, depth, ramp) = (c.late_descent_speed, c.late_descent_max, c.settle_time);
        let cur = st.plan.timeline.current_mut();
        // Ramps of `ramp` seconds cover v ramp / 2 each; shorten them if the depth is small.
        let ramp = ramp.min(depth / v);
        let cruise = (depth - v * ramp) / v;
        let foot = &mut cur.phase.feet[swing.index()];
        let z0 = foot.axes[2].end().p;
        let z1 = z0 - 0.5 * v * ramp;
        let z2 = z1 - v * cruise;
        let mut axis = foot.axes[2].then(Cubic::hermite(z0, 0.0, z1, -v, ramp));
        if cruise > 0.0 {
            axis = axis.then(Cubic::hermite(z1, -v, z2, -v, cruise));
        }
        foot.axes[2] = axis.then(Cubic::hermite(z2, -v, z0 - depth, 0.0, ramp));
        let descent = 2.0 * ramp + cruise.max(0.0);
        let hip = &mut cur.phase.hip.axes[0];
        let x = hip.end();
        let stop = (0.5 * descent).max(ramp);
        *hip = hip.then(Cubic::hermite(x.p, x.v, x.p + 0.5 * x.v * stop, 0.0, stop));
        cur.phase.duration += descent;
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
                return Descent::Ended(swing::touchdown_now(st, swing, kind, local));
            }
            return Descent::Descending(self);
        }
        if local < cur.phase.duration {
            return Descent::Descending(self);
        }
        if swing::touching(ctx, swing) {
            return Descent::Ended(swing::touchdown_at_end(st, swing, Touchdown::Late, local));
        }
        Descent::Ended(swing::no_ground(st, swing, local))
    }
}
