//! Double support between two steps: the weight shifts to the next stance foot as planned.
//! When that foot has just landed (and `contact.foothold_check` is on, with live sensors), its
//! foothold is judged as the weight comes onto it ([`FootholdCheck`]); a rejected one ends the
//! double support at once: the weight goes back to the other foot and the landed foot is lifted
//! and re-placed (a re-placement step, planned by `planning::plan_replacement`), at most
//! `contact.foothold_retries` times before a foothold is kept as it is.

use super::super::context::{TickContext, TickState};
use super::super::events::Event;
use super::super::foothold::{FootholdCheck, Verdict};
use super::super::planning::plan_replacement;
use super::super::timeline::Scheduled;
use crate::frames::Side;

/// What a foothold decision leaves.
pub enum Judged {
    /// The double support goes on as planned.
    OnPlan(DoubleSupport),
    /// The foot is being re-placed: the timeline changed (the current phase ends now and the
    /// re-placement step follows).
    Replacing,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DoubleSupport {
    /// The judgment of the foot that has just landed, if it is being judged.
    check: Option<FootholdCheck>,
}

impl DoubleSupport {
    /// The double support after `landed` touched down: its foothold is judged.
    pub(super) fn after_landing(landed: Side) -> DoubleSupport {
        DoubleSupport {
            check: Some(FootholdCheck::new(landed)),
        }
    }

    /// The foot whose foothold is being judged, if any (none once it is accepted).
    pub fn judging(&self) -> Option<Side> {
        self.check.filter(|c| !c.is_final()).map(|c| c.side())
    }

    /// The foothold decision with live sensors, `local` seconds into the phase `cur`.
    pub(super) fn decide(
        mut self,
        ctx: &TickContext,
        st: &mut TickState,
        cur: &Scheduled,
        local: f64,
    ) -> Judged {
        let c = &ctx.params.contact;
        let Some(check) = self.check.as_mut().filter(|_| c.foothold_check) else {
            return Judged::OnPlan(self);
        };
        let side = check.side();
        match check.judge(ctx.t, ctx.model, ctx.sensors, c) {
            Verdict::Judging => {}
            Verdict::Accepted => {}
            Verdict::Rejected { cop } => {
                // A foot still settling from its touchdown is left to come to rest first.
                let settled = cur.phase.feet[side.index()].eval(local).v.coords.norm() < 1e-9;
                if !settled {
                    return Judged::OnPlan(self);
                }
                if st.plan.foot_replacements >= c.foothold_retries {
                    check.keep();
                    st.counters.footholds_kept += 1;
                    st.events.push(Event::FootholdRejected {
                        side,
                        cop,
                        shift: None,
                    });
                    return Judged::OnPlan(self);
                }
                let shift = plan_replacement(ctx, st, cur, local, side, cop);
                st.plan.foot_replacements += 1;
                st.counters.foot_replacements += 1;
                st.events.push(Event::FootholdRejected {
                    side,
                    cop,
                    shift: Some(shift),
                });
                return Judged::Replacing;
            }
        }
        Judged::OnPlan(self)
    }
}
