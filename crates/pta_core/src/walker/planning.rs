//! Planning ahead of the current phase: the scheduling of steps (with their design searches),
//! stops and stands onto the [`Planner`](super::plan::Planner)'s timeline.

use super::context::{TickContext, TickState};
use super::foothold::replacement_shift;
use super::optimize::{DesignSearch, StepReport, EVALUATION_UNITS};
use super::timeline::Scheduled;
use crate::config::Params;
use crate::frames::{Motion, Odom, Point2, Point3, Side, Sole, Support, Vector2};
use crate::gait::planner::{self, StepCommand, StepStart};
use crate::gait::trajectory::{CartesianTargets, Phase, PhaseKind, Traj3, LOAD_EVEN};
use crate::robot::{Kinematics, RobotModel};

/// Measured cost of one design evaluation [s] (see the `optimise_step` benchmark), from which
/// the per-tick search budget is set; the budget only spreads the work, the result does not
/// depend on it.
const SEARCH_EVALUATION_COST: f64 = 25e-6;

/// Units of work ([`EVALUATION_UNITS`] an evaluation: planning a candidate, then each of its
/// samples) the design search may spend per tick: about a twentieth of the control period at
/// the measured cost of an evaluation.
pub fn search_budget(params: &Params) -> usize {
    let evaluations = params.control_period() / SEARCH_EVALUATION_COST / 20.0;
    ((evaluations * EVALUATION_UNITS as f64) as usize).clamp(1, 64 * EVALUATION_UNITS)
}

/// Advances the walk's design search (the next step's) by an even share of what is left of it
/// over the ticks until it may be needed, at most [`search_budget`]: it is needed when the
/// planning reaches past the last single support of the timeline, at the earliest once that
/// support has run `contact.min_swing_fraction` of its swing (an early touchdown) and the
/// window's `horizon` [s] before. What is left is reckoned from the last search's number of
/// evaluations with a quarter more (from the most a search makes once that is spent, or with
/// no search before), so no tick carries more of the search than it must; the work is split
/// within an evaluation, down to one sample.
pub fn run_search_spread(ctx: &TickContext, st: &mut TickState, horizon: f64) {
    let expected = st
        .plan
        .last_report
        .as_ref()
        .map_or(usize::MAX, |r| r.evaluations + r.evaluations / 4 + 4);
    let Some(search) = st.plan.search.as_mut() else {
        return;
    };
    let cap = search_budget(ctx.params);
    let tl = &st.plan.timeline;
    let last_single = (0..tl.len())
        .rev()
        .map(|i| tl.get(i))
        .find(|s| s.phase.kind == PhaseKind::Single);
    let budget = match last_single {
        Some(s) => {
            let due = s.t0 + ctx.params.contact.min_swing_fraction * s.phase.duration - horizon;
            let ticks = ((due - ctx.t) / ctx.params.control_period()).floor();
            if ticks >= 1.0 {
                let left = search.units_left(expected) as f64;
                ((left / ticks).ceil() as usize).clamp(1, cap)
            } else {
                cap
            }
        }
        None => cap,
    };
    search.run(ctx.model, st.kin, budget);
}

/// Advances a design search by this tick's budget; true when it is complete.
pub fn run_search(
    search: Option<&mut DesignSearch>,
    model: &RobotModel,
    params: &Params,
    kin: &mut Kinematics,
) -> bool {
    let budget = search_budget(params);
    match search {
        Some(s) => s.run(model, kin, budget),
        None => false,
    }
}

/// Schedules one step (double or first support, then single support) from `t0`, with the
/// design kept from a dropped plan of the same step, or else that of `search` (the search made
/// for this step, if there is one).
pub fn push_step(
    ctx: &TickContext,
    st: &mut TickState,
    start: &StepStart,
    t0: f64,
    search: Option<DesignSearch>,
) {
    let report = match st
        .plan
        .replan
        .take()
        .filter(|r| r.step == start.step && r.stance == start.stance)
    {
        Some(r) => r,
        None => searched_design(ctx, st, start, search),
    };
    schedule_step(ctx, st, start, t0, report);
}

/// The design the search made for this step (completing it now if it is not complete, making
/// it anew if the command or the gait changed since it began).
fn searched_design(
    ctx: &TickContext,
    st: &mut TickState,
    start: &StepStart,
    search: Option<DesignSearch>,
) -> StepReport {
    let cmd = st.request.cmd();
    let mut search = match search {
        Some(s)
            if s.command() == cmd
                && s.gait() == &ctx.params.gait
                && s.start().stance == start.stance =>
        {
            s
        }
        _ => DesignSearch::new(
            ctx.model,
            &ctx.params.gait,
            *start,
            cmd,
            st.plan.separation(),
        ),
    };
    if !search.is_done() {
        st.counters.synchronous_searches += 1;
        search.run(ctx.model, st.kin, usize::MAX);
    }
    let mut report = search.report();
    report.step = start.step;
    report
}

/// Schedules the step with its design, then starts the search for the step after it.
fn schedule_step(
    ctx: &TickContext,
    st: &mut TickState,
    start: &StepStart,
    t0: f64,
    report: StepReport,
) {
    let cmd = st.request.cmd();
    let separation = st.plan.separation();
    let (ds, ss) = planner::plan_step(&ctx.params.gait, start, cmd, separation, &report.design);
    let swing = start.stance.other();
    let landing = ss.feet[swing.index()].end().p.z();
    st.plan
        .landing_bias
        .expect(swing, landing - start.landing_bias);
    st.plan.timeline.push(Scheduled::new(t0, ds));
    st.plan.timeline.push(Scheduled::new(t0 + ds.duration, ss));
    st.request.step_planned();
    st.plan.last_report = Some(report);
    // The next step starts where this single support ends, as planned; an early or late
    // touchdown moves that start a little, and the design found here still serves.
    let end = ss.end_state();
    let next = StepStart {
        hip: end.hip,
        feet: [Traj3::hold(end.feet[0].p), Traj3::hold(end.feet[1].p)],
        kind: PhaseKind::Double,
        stance: start.stance.other(),
        step: start.step + 1,
        landing_bias: st.plan.landing_bias.bias(start.stance),
    };
    st.plan.search = Some(DesignSearch::new(
        ctx.model,
        ctx.next_gait,
        next,
        cmd,
        separation,
    ));
}

/// Forgets what was planned after the current phase (an event changed where it starts): its
/// single supports give back their step counts, and the design chosen for the first of them is
/// kept, to plan that step again from the new start without searching anew.
pub fn drop_lookahead(st: &mut TickState) {
    let tl = &st.plan.timeline;
    let dropped = (1..tl.len())
        .filter(|&i| tl.get(i).phase.kind == PhaseKind::Single)
        .count() as u32;
    if dropped > 0 {
        st.request.give_back(dropped);
        st.plan.replan = st.plan.last_report.clone();
    }
    st.plan.timeline.truncate_after_current();
}

/// What follows a single support that ends at `end_t` in state `end` (with `feet` there),
/// stance `stance`: the next step, or the stop when the walk is over.
pub fn plan_after_single(
    ctx: &TickContext,
    st: &mut TickState,
    last: &Scheduled,
    end: &CartesianTargets,
    feet: [Traj3; 2],
    stance: Side,
) {
    let end_t = last.end();
    if st.request.next_step().is_none() {
        st.plan.search = None;
        let stop = planner::plan_stop(&ctx.params.gait, &end.hip, feet, last.phase.step, stance);
        st.plan.timeline.push(Scheduled::new(end_t, stop));
    } else {
        let start = StepStart {
            hip: end.hip,
            feet,
            kind: PhaseKind::Double,
            stance: stance.other(),
            step: last.phase.step + 1,
            landing_bias: st.plan.landing_bias.bias(stance),
        };
        let search = st.plan.search.take();
        push_step(ctx, st, &start, end_t, search);
    }
}

/// What follows a double support, a first weight shift or a stop that ends the timeline: a
/// stand where it ends.
pub fn plan_stand(st: &mut TickState, last: &Scheduled, end: &CartesianTargets) {
    let stand = planner::stand(end.hip.p, [end.feet[0].p, end.feet[1].p], last.phase.step);
    st.plan.timeline.push(Scheduled::new(last.end(), stand));
}

/// Re-places the foot `side`, whose foothold was rejected `local` seconds into the double
/// support `cur` with its sensors' CoP at `cop` (sole frame): the double support ends now and
/// what was planned after it goes; a re-placement step follows, its double support moving the
/// weight back onto the other foot (from the hip's present state, C1) and its single support
/// lifting `side` and setting it down off the part of the sole that was supported (or, where
/// that would bring the feet closer than their nominal separation, all onto it), within the
/// command's step bounds. The re-placement is not one of the walk's commanded steps: the step
/// that was planned after the double support is planned again after it. Returns the shift of
/// the landing from where the foot stands [m, odom].
pub fn plan_replacement(
    ctx: &TickContext,
    st: &mut TickState,
    cur: &Scheduled,
    local: f64,
    side: Side,
    cop: Point2<Sole>,
) -> Vector2<Odom> {
    let c = &ctx.params.contact;
    let sole = &ctx.model.leg(side).sole;
    let now = cur.phase.eval(local);
    let stance = side.other();
    let here = now.feet[side.index()].p;
    let stance_pos = now.feet[stance.index()].p;
    let separation = st.plan.separation();
    let cmd_for = |shift: Vector2<Odom>| {
        let to = [here.x() + shift.x(), here.y() + shift.y()];
        // The footstep rule: `lateral` moves the foot out from its nominal place beside the
        // stance foot (by twice the lateral step), never in.
        let nominal_y = stance_pos.y() + side.sign() * separation;
        let out = ((to[1] - nominal_y) * side.sign()).max(0.0);
        let m = &ctx.params.command;
        StepCommand {
            length: (to[0] - stance_pos.x()).clamp(-m.max_step_length, m.max_step_length),
            lateral: (0.5 * out).min(m.max_lateral_step) * side.sign(),
        }
    };
    let applied = |cmd: StepCommand| {
        let to = planner::footstep(stance, stance_pos, separation, cmd);
        Vector2::<Odom>::new(to.x() - here.x(), to.y() - here.y())
    };
    let away = replacement_shift(sole, cop, c.foothold_margin, false);
    let mut cmd = cmd_for(away);
    // Sideways towards the other foot is not allowed: if that leaves less than half of the
    // move, the foot goes all onto the supported part instead.
    if applied(cmd).coords.norm() < 0.5 * away.coords.norm() {
        cmd = cmd_for(replacement_shift(sole, cop, c.foothold_margin, true));
    }
    let start = StepStart {
        hip: now.hip,
        feet: [Traj3::hold(now.feet[0].p), Traj3::hold(now.feet[1].p)],
        kind: PhaseKind::Double,
        stance,
        step: cur.phase.step + 1,
        landing_bias: 0.0,
    };
    let mut search = DesignSearch::new(ctx.model, &ctx.params.gait, start, cmd, separation);
    search.run(ctx.model, st.kin, usize::MAX);
    let report = search.report();
    st.plan.timeline.current_mut().phase.duration = local.max(1e-6);
    drop_lookahead(st);
    st.plan.search = None;
    let (ds, ss) = planner::plan_step(&ctx.params.gait, &start, cmd, separation, &report.design);
    st.plan
        .landing_bias
        .expect(side, ss.feet[side.index()].end().p.z());
    let t0 = cur.t0 + local.max(1e-6);
    st.plan.timeline.push(Scheduled::new(t0, ds));
    st.plan.timeline.push(Scheduled::new(t0 + ds.duration, ss));
    st.plan.replacing = true;
    applied(cmd)
}

/// Halts the walk `local` seconds into the phase `cur` (a fall is predicted): the phase ends
/// now, nothing planned after it stays, the request becomes a stand, and a halt phase follows
/// from the targets' present state (C1): a foot in the air goes down to the ground its step was
/// planned on (never up), a foot on the ground stays, each coming to rest where its present
/// velocity carries it in half the halt; the hip comes to rest `fall.crouch` lower, the weight
/// onto both feet. A stand follows where the halt ends.
pub fn plan_halt(ctx: &TickContext, st: &mut TickState, cur: &Scheduled, local: f64) {
    let p = &ctx.params.fall;
    let d = p.halt_duration;
    let local = local.max(1e-6);
    let now = cur.phase.eval(local);
    // Where each foot's trajectory in this phase ends: the ground it was planned to land on.
    let planned = cur.phase.end_state();
    let rest_of = |m: &Motion, z: f64| {
        let to = Point3::new(m.p.x() + 0.5 * m.v.x() * d, m.p.y() + 0.5 * m.v.y() * d, z);
        Traj3::hermite(m, &Motion::at_rest(to), d)
    };
    let feet: [Traj3; 2] = std::array::from_fn(|i| {
        let m = &now.feet[i];
        let ground = planned.feet[i].p.z();
        let z = if m.p.z() > ground {
            ground
        } else {
            // Already lower (a search for lower ground): it settles like a landed foot.
            m.p.z() + 0.5 * m.v.z().min(0.0) * d
        };
        rest_of(m, z)
    });
    let hip = rest_of(&now.hip, now.hip.p.z() - p.crouch);
    let halt = Phase {
        kind: PhaseKind::Halt,
        support: Support::Both,
        step: cur.phase.step,
        duration: d,
        hip,
        feet,
        load: [cur.phase.load_at(local), LOAD_EVEN],
    };
    cut_current(st, local);
    st.request.stop();
    st.plan.timeline.push(Scheduled::new(cur.t0 + local, halt));
}

/// Ends the current phase `local` seconds into it and forgets all that was planned after it:
/// the phases, the design kept for re-planning, the search under way, a re-placement's state.
/// What a halt or a catch puts in their place is theirs.
pub fn cut_current(st: &mut TickState, local: f64) {
    st.plan.timeline.current_mut().phase.duration = local;
    drop_lookahead(st);
    st.plan.replan = None;
    st.plan.search = None;
    st.plan.replacing = false;
    st.plan.foot_replacements = 0;
}
