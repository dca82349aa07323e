//! Single support with the swing foot in the air. With live sensors the swing's end is decided
//! once: a touchdown before the planned end cuts the phase there (higher ground); at the planned
//! end the foot touches (on time), or the descent goes on (lower ground, [`LateDescent`]), or
//! there is no ground within reach.

use super::super::context::{TickContext, TickState};
use super::super::events::{Event, Touchdown};
use super::super::timeline::Scheduled;
use super::late_descent::LateDescent;
use super::swing::{self, Ended};
use crate::frames::Side;

/// What a tick of the single support decided.
pub(super) enum Swing {
    /// The swing goes on as planned.
    Swinging(SingleSupport),
    /// No contact at the planned end: the foot searches lower ground (the timeline changed).
    Descending(LateDescent),
    /// The swing's end is decided.
    Ended(Ended),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleSupport {
    /// The foot in the air.
    swing: Side,
    /// The phase's planned duration.
    nominal: f64,
    /// The swing sole has been seen unloaded since the phase began: a load after that is a
    /// touchdown, not the weight it carried at lift-off.
    swing_released: bool,
}

impl SingleSupport {
    pub(super) fn new(swing: Side, nominal: f64) -> SingleSupport {
        SingleSupport {
            swing,
            nominal,
            swing_released: false,
        }
    }

    /// The side of the foot in the air.
    pub fn swing(&self) -> Side {
        self.swing
    }

    /// The planned duration of the single support.
    pub fn nominal(&self) -> f64 {
        self.nominal
    }

    pub fn swing_released(&self) -> bool {
        self.swing_released
    }

    /// Touchdown decisions with live sensors, `local` seconds into the phase `cur`.
    pub(super) fn decide(
        mut self,
        ctx: &TickContext,
        st: &mut TickState,
        cur: &Scheduled,
        local: f64,
    ) -> Swing {
        let swing = self.swing;
        let sole = swing::read_sole(ctx, swing, &mut self.swing_released, self.nominal, local);
        let c = &ctx.params.contact;
        if sole.loaded && local < cur.phase.duration {
            if sole.early {
                return Swing::Ended(swing::touchdown_now(
                    ctx,
                    st,
                    swing,
                    Touchdown::Early,
                    local,
                ));
            }
            return Swing::Swinging(self);
        }
        if local < cur.phase.duration {
            return Swing::Swinging(self);
        }
        if swing::touching(ctx, swing) {
            return Swing::Ended(swing::touchdown_at_end(
                ctx,
                st,
                swing,
                Touchdown::OnTime,
                local,
            ));
        }
        if c.late_descent_max > 0.0 {
            let descent = LateDescent::begin(swing, self.nominal, self.swing_released, ctx, st);
            st.events.push(Event::Touchdown {
                side: swing,
                kind: Touchdown::LateSearch,
                at: local,
                height: None,
            });
            return Swing::Descending(descent);
        }
        Swing::Ended(swing::no_ground(ctx, st, swing, local))
    }
}
