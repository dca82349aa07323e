//! The last safeguard of the published stream: every window point within the joints' position
//! and velocity limits and the acceleration bound, as written and as finite differences from
//! the point before (the first from where the previous window was), whatever the targets did.

use super::events::Counters;
use super::status::Setpoint;
use crate::robot::{RobotModel, DRIVEN_JOINTS};

/// The largest speed at which a move of `span` seconds still leaves room to stop within
/// `distance`, in steps of the control period `dt` each slower by `acceleration * dt`
/// (v^2 / 2a + v dt / 2 left after the move: the exact room such steps need).
fn braking_speed(distance: f64, acceleration: f64, span: f64, dt: f64) -> f64 {
    if distance <= 0.0 {
        return 0.0;
    }
    let b = span + 0.5 * dt;
    acceleration * ((b * b + 2.0 * distance / acceleration).sqrt() - b)
}

/// The shortest distance to a position limit from which [`braking_speed`] allows at least
/// `velocity` (`v^2 / 2a + v (span + dt / 2)`), with a relative margin for rounding: from
/// further away the braking bound cannot bind and need not be computed.
fn braking_irrelevant_beyond(velocity: f64, acceleration: f64, span: f64, dt: f64) -> f64 {
    let d = velocity * velocity / (2.0 * acceleration) + velocity * (span + 0.5 * dt);
    d * (1.0 + 1e-9) + 1e-12
}

/// Where the limited stream was: a point's time, positions and the velocity of the move into
/// it (finite difference from the point before).
pub(super) type Anchor = (f64, [f64; DRIVEN_JOINTS], [f64; DRIVEN_JOINTS]);

/// Keeps the window reachable at the joints' velocity limits and `max_acceleration`, whatever
/// the targets did: from `anchor` (the previous window's first point and the velocity of the
/// move into it) each point may move at most `velocity * span` from the point before it, and
/// that move's velocity may differ from the one before by at most `max_acceleration * span`;
/// it slows down in time to stop at the position limits and, towards a target out of range,
/// at the target ([`braking_speed`]). A point beyond that is moved to the bound, with the velocity and the
/// acceleration of that move, so a target that jumps (a replan, a target back within reach
/// after being held) is approached at bounded rate and acceleration instead. Within the limits
/// nothing changes, bit for bit. The position limits always win: a move that could not brake
/// in time stops at the limit. Written accelerations are kept within `max_acceleration` too.
/// Returns the new anchor (the first point).
pub(super) fn limit_rates(
    model: &RobotModel,
    max_acceleration: f64,
    dt: f64,
    anchor: Anchor,
    window: &mut [Setpoint],
    counters: &mut Counters,
) -> Option<Anchor> {
    let (mut t0, mut q0, mut v0) = anchor;
    let mut first = None;
    for sp in window.iter_mut() {
        let span = sp.time - t0;
        let mut v = [0.0; DRIVEN_JOINTS];
        // A clock that went back (the walker is restarted on it): no previous point to keep to.
        if span > 0.0 {
            let mut limited = false;
            for (i, info) in model.joints.iter().enumerate() {
                let q = sp.joints.q[i];
                let wanted = (q - q0[i]) / span;
                let dv = max_acceleration * span;
                // Never faster than what can still stop at a position limit (far from the
                // limit that bound is above the velocity limit: the same result, uncomputed).
                let far = braking_irrelevant_beyond(info.velocity, max_acceleration, span, dt);
                let bound = |distance: f64| {
                    if distance >= far {
                        f64::INFINITY
                    } else {
                        braking_speed(distance, max_acceleration, span, dt)
                    }
                };
                let up = bound(info.upper - q0[i]);
                let down = bound(q0[i] - info.lower);
                let lo = (v0[i] - dv).max(-info.velocity).max(-down);
                let hi = (v0[i] + dv).min(info.velocity).min(up);
                if wanted >= lo && wanted <= hi {
                    v[i] = wanted;
                    // The written acceleration is the IK's at the instant; a settling foot's
                    // can peak above the bound for less than a period.
                    sp.joints.qdd[i] = sp.joints.qdd[i].clamp(-max_acceleration, max_acceleration);
                    continue;
                }
                // Towards the target, no faster than what still stops there.
                let brake = braking_speed((q - q0[i]).abs(), max_acceleration, span, dt);
                let toward = wanted.clamp(-brake, brake);
                let vi = if lo <= hi {
                    toward.clamp(lo, hi)
                } else {
                    // Too fast to keep every bound (a velocity from before a clock jump):
                    // slow down as hard as allowed.
                    0.0_f64
                        .clamp(v0[i] - dv, v0[i] + dv)
                        .clamp(-info.velocity, info.velocity)
                };
                let qc = (q0[i] + vi * span).clamp(info.lower, info.upper);
                v[i] = (qc - q0[i]) / span;
                sp.joints.q[i] = qc;
                sp.joints.qd[i] = v[i];
                sp.joints.qdd[i] =
                    ((v[i] - v0[i]) / span).clamp(-max_acceleration, max_acceleration);
                limited = true;
            }
            if limited {
                counters.rate_limited_setpoints += 1;
            }
        } else {
            v = sp.joints.qd;
        }
        t0 = sp.time;
        q0 = sp.joints.q;
        v0 = v;
        if first.is_none() {
            first = Some((t0, q0, v0));
        }
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::JointTargets;

    const DT: f64 = 0.005;
    const A: f64 = 200.0;

    fn model() -> RobotModel {
        let p = crate::testing::bundled_params().expect("params");
        crate::testing::bundled_model(&p).expect("model")
    }

    /// One tick's window of `n` points from `t`, every point asking for `q`.
    fn window(t: f64, n: usize, q: [f64; DRIVEN_JOINTS]) -> Vec<Setpoint> {
        (1..=n)
            .map(|k| Setpoint {
                time: t + k as f64 * DT,
                joints: JointTargets {
                    q,
                    ..JointTargets::default()
                },
            })
            .collect()
    }

    /// The stream of first points over `ticks` ticks towards a target that jumped from the
    /// anchor's rest position to `target`.
    fn approach(
        m: &RobotModel,
        from: [f64; DRIVEN_JOINTS],
        target: [f64; DRIVEN_JOINTS],
        ticks: usize,
    ) -> Vec<Setpoint> {
        let mut counters = Counters::default();
        let mut anchor = (0.0, from, [0.0; DRIVEN_JOINTS]);
        let mut out = Vec::new();
        for k in 0..ticks {
            let mut w = window(k as f64 * DT, 20, target);
            anchor = limit_rates(m, A, DT, anchor, &mut w, &mut counters).expect("a point");
            // Within a window too: bounded from point to point.
            check_bounds(m, anchor, &w);
            out.push(w[0]);
        }
        out
    }

    fn check_bounds(m: &RobotModel, anchor: Anchor, w: &[Setpoint]) {
        let (mut t0, mut q0, mut v0) = anchor;
        for sp in &w[1..] {
            let span = sp.time - t0;
            for (i, info) in m.joints.iter().enumerate() {
                let v = (sp.joints.q[i] - q0[i]) / span;
                assert!(
                    v.abs() <= info.velocity * (1.0 + 1e-9),
                    "{} v {v}",
                    info.name
                );
                assert!(
                    (v - v0[i]).abs() / span <= A * (1.0 + 1e-6),
                    "{} a",
                    info.name
                );
                assert!(sp.joints.q[i] >= info.lower && sp.joints.q[i] <= info.upper);
                assert!(sp.joints.qdd[i].abs() <= A);
                v0[i] = v;
            }
            t0 = sp.time;
            q0 = sp.joints.q;
        }
    }

    /// Where the braking bound is skipped, it would not have bound: at and beyond the
    /// threshold distance the braking speed is at least the velocity limit, and just inside
    /// it below (so the threshold is not far more conservative than it must be).
    #[test]
    fn the_braking_bound_is_skipped_only_where_it_cannot_bind() {
        let mut checked = 0;
        for velocity in [0.5, 2.0, 6.5, 10.0] {
            for acceleration in [1.0, 50.0, 200.0, 5000.0] {
                for (span, dt) in [
                    (0.005, 0.005),
                    (0.001, 0.001),
                    (0.0371, 0.005),
                    (1e-6, 0.001),
                ] {
                    let far = braking_irrelevant_beyond(velocity, acceleration, span, dt);
                    for k in 0..200 {
                        let d = far * (1.0 + k as f64 * 0.01);
                        assert!(braking_speed(d, acceleration, span, dt) >= velocity);
                        checked += 1;
                    }
                    assert!(braking_speed(far * 0.999, acceleration, span, dt) < velocity);
                }
            }
        }
        assert_eq!(checked, 4 * 4 * 4 * 200);
    }

    #[test]
    fn a_jumped_target_is_approached_at_bounded_rate_and_acceleration_without_overshoot() {
        let m = model();
        let from = [0.0; DRIVEN_JOINTS];
        let k = m
            .joints
            .iter()
            .position(|j| j.upper >= 1.0)
            .expect("a joint reaching 1 rad");
        let mut target = from;
        target[k] = 1.0;
        let stream = approach(&m, from, target, 400);
        let mut prev = (0.0, from[k], 0.0);
        let mut peak: f64 = 0.0;
        for sp in &stream {
            let span = sp.time - prev.0;
            let v = (sp.joints.q[k] - prev.1) / span;
            assert!(v.abs() <= m.joints[k].velocity * (1.0 + 1e-9));
            assert!((v - prev.2).abs() / span <= A * (1.0 + 1e-6));
            // Never beyond the target, and the written velocity is the move's.
            assert!(sp.joints.q[k] <= 1.0 + 1e-12, "{}", sp.joints.q[k]);
            peak = peak.max(v);
            prev = (sp.time, sp.joints.q[k], v);
        }
        // It got there (in ~2 * sqrt(1 / 200) = 0.14 s at the acceleration bound, plus the
        // braking's margin), and fast on the way.
        let last = stream.last().expect("points").joints;
        assert!((last.q[k] - 1.0).abs() < 1e-9, "ended at {}", last.q[k]);
        assert!(peak > 5.0, "peak {peak}");
    }

    /// Running at `speed` towards the upper limit from `gap` below it, the target far beyond.
    fn run_at_the_limit(m: &RobotModel, k: usize, gap: f64, speed: f64) -> Vec<Anchor> {
        let info = &m.joints[k];
        let mut from = [0.0; DRIVEN_JOINTS];
        from[k] = info.upper - gap;
        let mut counters = Counters::default();
        let mut v0 = [0.0; DRIVEN_JOINTS];
        v0[k] = speed;
        let mut anchor = (0.0, from, v0);
        let mut target = from;
        target[k] = info.upper + 1.0;
        let mut out = vec![anchor];
        for t in 0..200 {
            let mut w = window(t as f64 * DT, 5, target);
            anchor = limit_rates(m, A, DT, anchor, &mut w, &mut counters).expect("a point");
            assert!(w.iter().all(|sp| sp.joints.q[k] <= info.upper));
            out.push(anchor);
        }
        out
    }

    #[test]
    fn it_brakes_in_time_for_a_position_limit_it_runs_towards() {
        let m = model();
        let k = 0;
        let upper = m.joints[k].upper;
        // 3 rad/s needs 3^2 / 400 = 0.0225 rad to stop: from 0.2 rad it keeps every bound.
        let s = run_at_the_limit(&m, k, 0.2, 3.0);
        for w in s.windows(2) {
            let a = (w[1].2[k] - w[0].2[k]).abs() / DT;
            assert!(a <= A * (1.0 + 1e-6), "{a} rad/s^2");
        }
        let end = s.last().expect("points");
        assert!((end.1[k] - upper).abs() < 1e-9 && end.2[k].abs() < 1e-9);
        // At the velocity limit 0.05 rad short of it, stopping in time is impossible (0.1 rad
        // at the bound): it slows as hard as allowed, and the limit still wins.
        let s = run_at_the_limit(&m, k, 0.05, m.joints[k].velocity);
        assert!(s.iter().all(|a| a.1[k] <= upper));
        assert!(s.last().expect("points").2[k].abs() < 1e-9);
    }

    #[test]
    fn within_the_bounds_nothing_changes() {
        let m = model();
        let mut counters = Counters::default();
        let mut w: Vec<Setpoint> = (1..=20)
            .map(|k| {
                let t = k as f64 * DT;
                let mut j = JointTargets::default();
                for i in 0..DRIVEN_JOINTS {
                    // 0.3 rad/s, 0.5 rad/s^2 around the middle of the joint's range
                    let info = &m.joints[i];
                    j.q[i] = 0.5 * (info.lower + info.upper) + 0.3 * t + 0.25 * t * t;
                    j.qd[i] = 0.3 + 0.5 * t;
                    j.qdd[i] = 0.5;
                }
                Setpoint { time: t, joints: j }
            })
            .collect();
        let before = w.clone();
        let q0: [f64; DRIVEN_JOINTS] =
            std::array::from_fn(|i| 0.5 * (m.joints[i].lower + m.joints[i].upper));
        let anchor = (0.0, q0, [0.3; DRIVEN_JOINTS]);
        limit_rates(&m, A, DT, anchor, &mut w, &mut counters);
        assert_eq!(w, before);
        assert_eq!(counters.rate_limited_setpoints, 0);
    }
}
