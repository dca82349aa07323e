//! Standing still at the end of a walk (or at the start pose). While a walk is requested the
//! first step's design is searched here, a bounded number of evaluations per tick; the walk
//! starts at the tick the search completes: the stand is cut there and the first step planned.

use super::super::context::{TickContext, TickState};
use super::super::optimize::DesignSearch;
use super::super::planning::{drop_lookahead, push_step, run_search};
use crate::frames::Motion;
use crate::frames::Side;
use crate::gait::planner::StepStart;
use crate::gait::trajectory::{PhaseKind, Traj3};

#[derive(Clone, Debug, Default)]
pub struct Standing {
    /// The search for the first step's design, while a walk is requested. The walker runs one
    /// design search at a time: while standing it is this one (a search the planner made for a
    /// step after the one being started is dropped, it can never serve a start).
    search: Option<DesignSearch>,
}

impl Standing {
    /// The first step's design search under way, if any.
    pub fn search(&self) -> Option<&DesignSearch> {
        self.search.as_ref()
    }

    /// Plans the first step if a walk is requested and its design is found. The mode stays
    /// Standing until the stand (cut at `ctx.t`) has ended, normally in this very tick.
    pub(super) fn start_if_asked(mut self, ctx: &TickContext, st: &mut TickState) -> Standing {
        let Some(cmd) = st.request.next_step() else {
            self.search = None;
            st.plan.search = None;
            return self;
        };
        let cur = *st.plan.timeline.current();
        let state = cur.phase.eval(ctx.t - cur.t0);
        let feet = [state.feet[0].p, state.feet[1].p];
        let ahead = (feet[0].x() - feet[1].x()) * cmd.length.signum();
        let stance = if ahead.abs() < 1e-3 {
            ctx.params.gait.first_support
        } else if ahead > 0.0 {
            Side::Left
        } else {
            Side::Right
        };
        let start = StepStart {
            hip: Motion::at_rest(state.hip.p),
            feet: [Traj3::hold(feet[0]), Traj3::hold(feet[1])],
            kind: PhaseKind::Start,
            stance,
            step: cur.phase.step + 1,
            landing_bias: st.plan.landing_bias().bias(stance.other()),
        };
        // A search the planner made for the step after a first step planned in this stand (it
        // has not ended yet) starts from a double support, never from this start: not fresh.
        let fresh =
            self.search.take().or(st.plan.search.take()).filter(|s| {
                s.start() == &start && s.command() == cmd && s.gait() == &ctx.params.gait
            });
        self.search = Some(match fresh {
            Some(s) => s,
            None => DesignSearch::new(
                ctx.model,
                &ctx.params.gait,
                start,
                cmd,
                st.plan.separation(),
            ),
        });
        if !run_search(self.search.as_mut(), ctx.model, ctx.params, st.kin) {
            return self;
        }
        st.plan.timeline.current_mut().phase.duration = ctx.t - cur.t0;
        drop_lookahead(st);
        push_step(ctx, st, &start, ctx.t, self.search.take());
        self
    }

    /// The stand has ended: a first-step search still under way (started again in the stand's
    /// last tick) carries on as the planner's.
    pub(super) fn hand_over(self, st: &mut TickState) {
        if let Some(s) = self.search {
            st.plan.search = Some(s);
        }
    }
}
