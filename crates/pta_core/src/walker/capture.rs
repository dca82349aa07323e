//! The catch step after a push in single support: where the swing foot must land for the robot
//! to come to rest over its feet (the capture point of a linear inverted pendulum), and the two
//! phases that take it there.
//!
//! The robot is position-controlled and stiff: a push tips it as one body about the stance
//! sole's edge, and the IMU shows that as the pelvis's lean and lean rate. With the hip `h`
//! above the stance sole, the CoM sits about `h · lean` beyond where the plan has it and moves
//! at `h · lean_rate`; the pendulum's capture point is `v / ω` beyond it, `ω = sqrt(g / h)`.
//! A step is taken when the push alone moves the capture point forward or back beyond the
//! stance sole (sideways the swing foot cannot cross the stance foot, and toward the swing side
//! the planned landing survived the pushes measured). The swing foot goes to its planned
//! landing moved forward or back as far as the capture point (and `push.margin`) asks, within
//! `command.max_step_length` of the stance foot, in `push.step_time`: C1 from its present
//! motion to rest on the ground its step was planned on, lifted to half the swing height on the
//! way so that it does not scuff; while the push still grows the landing follows it. A tilted robot meets the ground before the foot's command does; the command
//! goes on down to the planned ground, which stands the robot back up. The hip comes to rest
//! where its motion carries it, then a double support moves it between the feet, at rest.
//! A stand follows, from which a walk still requested goes on.

use super::context::{TickContext, TickState};
use super::planning::cut_current;
use super::push::{CatchStep, Push};
use super::timeline::Scheduled;
use crate::frames::{Motion, Odom, Point3, Side, Support, Vector2, GRAVITY};
use crate::gait::hermite::Cubic;
use crate::gait::trajectory::{load_on, Axis, Phase, PhaseKind, Traj3, LOAD_EVEN, MAX_PIECES};

/// The capture point [odom xy] of a robot whose plan has the hip at `hip` (xy) and `h` above the
/// stance sole, tipping as `push` shows.
pub fn capture_point(hip: Vector2<Odom>, h: f64, push: &Push) -> Vector2<Odom> {
    let h = h.max(0.05);
    let omega = (GRAVITY / h).sqrt();
    let com = hip.coords + h * push.lean.coords;
    let cp = com + h * push.lean_rate.coords / omega;
    Vector2::new(cp.x, cp.y)
}

/// The catch under way: which foot steps, where it lands, and the way the push went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Catch {
    pub swing: Side,
    pub step: CatchStep,
    /// The push's direction when it was recognised (unit, heading frame).
    dir: Vector2<Odom>,
}

/// The catch step follows the capture point while it moves on along the push (the push's
/// momentum still growing) until this share of the step has run.
const FOLLOW_SHARE: f64 = 0.6;

/// Where the foot `swing` lands to catch a push whose capture point plus margin is `aim`, with
/// the stance foot at `sp`: as far forward or back as the longest commanded step, out from the
/// nominal place beside the stance foot by up to twice the lateral step, never in towards (or
/// across) the stance foot.
fn landing(
    ctx: &TickContext,
    st: &TickState,
    swing: Side,
    sp: &Point3<Odom>,
    aim: [f64; 2],
) -> Vector2<Odom> {
    let m = &ctx.params.command;
    let x = sp.x() + (aim[0] - sp.x()).clamp(-m.max_step_length, m.max_step_length);
    let nominal_y = sp.y() + swing.sign() * st.plan.separation();
    let out = ((aim[1] - nominal_y) * swing.sign()).clamp(0.0, 2.0 * m.max_lateral_step);
    Vector2::new(x, nominal_y + swing.sign() * out)
}

/// The capture point of the tick at `local` seconds into the phase `phase` for `push`, and
/// where it asks the foot to land (`dir`: the way the push goes).
fn aim(
    ctx: &TickContext,
    phase: &Phase,
    local: f64,
    stance: Side,
    push: &Push,
    dir: Vector2<Odom>,
) -> (Vector2<Odom>, [f64; 2]) {
    let now = phase.eval(local);
    let sp = now.feet[stance.index()].p;
    let hip = Vector2::<Odom>::new(now.hip.p.x(), now.hip.p.y());
    let cp = capture_point(hip, now.hip.p.z() - sp.z(), push);
    let m = ctx.params.push.margin;
    (cp, [cp.x() + m * dir.x(), cp.y() + m * dir.y()])
}

/// The catch step's double support: the hip from `h0` to between the feet, at its height.
fn settle_phase(
    ctx: &TickContext,
    step: u32,
    stance: Side,
    sp: Point3<Odom>,
    landed: Point3<Odom>,
    h0: &Motion,
) -> Phase {
    let d = ctx.params.push.settle_time;
    let mid = Point3::new(
        0.5 * (sp.x() + landed.x()),
        0.5 * (sp.y() + landed.y()),
        h0.p.z(),
    );
    let mut feet = [Traj3::hold(sp); 2];
    feet[stance.other().index()] = Traj3::hold(landed);
    Phase {
        kind: PhaseKind::Catch,
        support: Support::Both,
        step,
        duration: d,
        hip: Traj3::hermite(h0, &Motion::at_rest(mid), d),
        feet,
        load: [load_on(stance), LOAD_EVEN],
    }
}

/// True when the push `push`, `ctx.t` into the single support that is current (stance foot
/// `swing.other()`), has moved the capture point further forward or back than the stance sole
/// reaches from its centre: the stance foot alone cannot stop it, a step must. What the plan
/// itself does (its hip runs ahead of the stance foot late in a step, its ZMP inside the sole)
/// is not counted: only the shift the IMU shows, `h · lean + h · lean_rate / ω`.
pub fn needs_step(ctx: &TickContext, st: &TickState, swing: Side, push: &Push) -> bool {
    let cur = st.plan.timeline.current();
    let stance = swing.other();
    let now = cur.phase.eval(ctx.t - cur.t0);
    let h = (now.hip.p.z() - now.feet[stance.index()].p.z()).max(0.05);
    // The capture point of a plan standing still over the origin, moved by the push.
    let shift = capture_point(Vector2::new(0.0, 0.0), h, push).x();
    let s = &ctx.model.leg(stance).sole;
    let (cx, _) = s.centre();
    cx + shift > s.max_x || cx + shift < s.min_x
}

/// Catches the push `push` `local` seconds into the single support `cur` whose swing foot is
/// `swing`: the phase ends now, nothing planned after it stays, and the catch step and its
/// double support follow (see the module's docs). The walk request stays as it was, the cut
/// step given back to it.
pub fn plan_catch(
    ctx: &TickContext,
    st: &mut TickState,
    cur: &Scheduled,
    local: f64,
    swing: Side,
    push: &Push,
) -> Catch {
    let gait = &ctx.params.gait;
    let d = ctx.params.push.step_time;
    let local = local.max(1e-6);
    let now = cur.phase.eval(local);
    let stance = swing.other();
    let sp = now.feet[stance.index()].p;
    let ground = cur.phase.end_state().feet[swing.index()].p.z();
    let dir = Vector2::new(push.lean_rate.x().signum(), 0.0);
    let (cp, aim) = aim(ctx, &cur.phase, local, stance, push, dir);
    // The step's planned landing, moved along the push as far as the capture point asks
    // (never back: the walk's own landing is where its design put it).
    let f = &now.feet[swing.index()];
    let planned = cur.phase.end_state().feet[swing.index()].p;
    let shift = ((aim[0] - planned.x()) * dir.x() + (aim[1] - planned.y()) * dir.y()).max(0.0);
    let aim = [planned.x() + shift * dir.x(), planned.y() + shift * dir.y()];
    let to = landing(ctx, st, swing, &sp, aim);
    let axis = |i: usize, to: f64| {
        let s = f.axis(i);
        Axis::new(Cubic::hermite(s.p, s.v, to, 0.0, d))
    };
    let z = f.axis(2);
    let top = z.p.max(ground + 0.5 * gait.swing_height);
    let foot = Traj3::new(
        axis(0, to.x()),
        axis(1, to.y()),
        Axis::new(Cubic::hermite(z.p, z.v, top, 0.0, 0.5 * d)).then(Cubic::hermite(
            top,
            0.0,
            ground,
            0.0,
            0.5 * d,
        )),
    );
    // The hip comes to rest where its motion carries it.
    let m = &now.hip;
    let rest = Point3::new(
        m.p.x() + 0.5 * m.v.x() * d,
        m.p.y() + 0.5 * m.v.y() * d,
        m.p.z() + 0.5 * m.v.z() * d,
    );
    let hip = Traj3::hermite(m, &Motion::at_rest(rest), d);
    let mut feet = [Traj3::hold(sp); 2];
    feet[swing.index()] = foot;
    let step = Phase {
        kind: PhaseKind::Catch,
        support: Support::Single(stance),
        step: cur.phase.step,
        duration: d,
        hip,
        feet,
        load: [cur.phase.load_at(local), load_on(stance)],
    };
    let landed = Point3::new(to.x(), to.y(), ground);
    let settle = settle_phase(ctx, cur.phase.step, stance, sp, landed, &hip.end());
    cut_current(st, local);
    // The step it cut is walked again after the catch: the catch is no commanded step.
    st.request.give_back(1);
    st.plan.landing_bias.forget(swing);
    let t0 = cur.t0 + local;
    st.plan.timeline.push(Scheduled::new(t0, step));
    st.plan.timeline.push(Scheduled::new(t0 + d, settle));
    Catch {
        swing,
        step: CatchStep {
            capture_point: cp,
            landing: to,
        },
        dir,
    }
}

/// The catch step under way (the current phase), its first [`FOLLOW_SHARE`]: where the
/// capture point of `push` (the IMU's latest) asks for a landing more than 5 mm further along
/// the push than `c`'s, the rest of the swing goes there instead (C1 from the foot's present
/// motion, same end time) and the double support after it with it. Returns the catch as it now
/// is.
pub fn follow_catch(ctx: &TickContext, st: &mut TickState, c: Catch, push: &Push) -> Catch {
    let cur = *st.plan.timeline.current();
    let local = ctx.t - cur.t0;
    let d = cur.phase.duration;
    if cur.phase.kind != PhaseKind::Catch || local >= FOLLOW_SHARE * d || local <= 0.0 {
        return c;
    }
    let stance = c.swing.other();
    let (cp, aim) = aim(ctx, &cur.phase, local, stance, push, c.dir);
    // Only along the push (forward or back); sideways the landing stays.
    let aim = [aim[0], c.step.landing.y()];
    let sp = cur.phase.eval(local).feet[stance.index()].p;
    let to = landing(ctx, st, c.swing, &sp, aim);
    let gain =
        (to.x() - c.step.landing.x()) * c.dir.x() + (to.y() - c.step.landing.y()) * c.dir.y();
    let f = cur.phase.feet[c.swing.index()];
    // Each move adds a piece to the foot's x and y; a few are enough.
    if gain <= 5e-3 || f.axes[0].pieces().count() >= MAX_PIECES - 1 {
        return c;
    }
    let now = f.eval(local);
    let left = d - local;
    let mut foot = f;
    for (i, target) in [to.x(), to.y()].into_iter().enumerate() {
        let s = now.axis(i);
        foot.axes[i] = f.axes[i].cut_at(local, Cubic::hermite(s.p, s.v, target, 0.0, left));
    }
    let ground = f.end().p.z();
    let hip_end = cur.phase.hip.end();
    let phase = &mut st.plan.timeline.current_mut().phase;
    phase.feet[c.swing.index()] = foot;
    st.plan.timeline.truncate_after_current();
    let landed = Point3::new(to.x(), to.y(), ground);
    let settle = settle_phase(ctx, cur.phase.step, stance, sp, landed, &hip_end);
    st.plan.timeline.push(Scheduled::new(cur.end(), settle));
    Catch {
        step: CatchStep {
            capture_point: cp,
            landing: to,
        },
        ..c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::walker::push::PushCause;

    #[test]
    fn the_capture_point_is_the_pendulums() {
        // At rest and upright: the hip itself.
        let still = Push {
            lean: Vector2::new(0.0, 0.0),
            lean_rate: Vector2::new(0.0, 0.0),
            cause: PushCause::Push,
            rise: 0.0,
            ground_first: false,
        };
        let hip = Vector2::<Odom>::new(0.1, -0.02);
        assert_eq!(capture_point(hip, 0.2, &still), hip);
        // Leaning 0.1 forward at 2 / s with the hip 0.2 up: the CoM 2 cm ahead at 0.4 m/s;
        // the pendulum comes to rest over a point v / omega = 0.4 / 7.0 m further.
        let push = Push {
            lean: Vector2::new(0.1, 0.0),
            lean_rate: Vector2::new(2.0, 0.0),
            cause: PushCause::Push,
            rise: 0.0,
            ground_first: false,
        };
        let cp = capture_point(hip, 0.2, &push);
        let omega = (GRAVITY / 0.2).sqrt();
        assert!(
            (cp.x() - (0.1 + 0.02 + 0.4 / omega)).abs() < 1e-12,
            "{cp:?}"
        );
        assert!((cp.y() + 0.02).abs() < 1e-12);
        // The pendulum itself (x'' = omega^2 (x - c), integrated): from the CoM at 0.12 m
        // moving at 0.4 m/s it comes to rest over cp; over a point 5 mm nearer it falls on
        // past it, 5 mm further it falls back.
        let settle = |c: f64| {
            let (mut x, mut v, dt) = (0.12, 0.4, 1e-5);
            for _ in 0..100_000 {
                v += omega * omega * (x - c) * dt;
                x += v * dt;
            }
            (x - c, v)
        };
        let (dx, v) = settle(cp.x());
        assert!(dx.abs() < 2e-3 && v.abs() < 2e-2, "{dx} {v}");
        assert!(settle(cp.x() - 0.005).1 > 0.5);
        assert!(settle(cp.x() + 0.005).1 < -0.5);
    }
}
