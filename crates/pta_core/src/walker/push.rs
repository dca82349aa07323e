//! Push recognition: a push is the pelvis starting to lean faster than the walk ever makes it,
//! and suddenly.
//!
//! The walk keeps the pelvis upright: on the bundled robot in the simulator its lean rate
//! stays below 0.1 / s on flat ground (a touchdown's jolt included), while a 0.8 N s push over
//! 0.1 s tips it at 1-2 / s within 50 ms. A rate beyond `push.lean_rate` (0.9 / s) is
//! recognised (those rates are the pelvis orientation of
//! `tests/sim/run_scenario flat-push-forward --seed 4 --trace F.npz` and of `paper-exp2`,
//! differentiated: the trace's `qpos[:, 3:7]`); the next one once the rate has fallen below
//! half of that. Only with a live IMU: the soles alone cannot tell a push from a step onto
//! uneven ground (both move the CoP to an edge and load a swing foot early).
//!
//! What tipped it ([`PushCause`]) is told by how fast the rate rose: a blow from outside takes it
//! from calm (below a quarter of the bound) to beyond the bound within `push.rise_time`
//! (0.05 s; 0.8 N s pushes in the simulator: about 0.02 s, the rate 50 ms before recognition
//! at most 4 % of the rate then); a stance sole tipping over a block's edge or a plate lets the
//! pelvis fall like a pendulum from rest, its rate growing by e^(ωt) (in the simulator's
//! `blocks1` and `rough` runs the rate 50 ms before was 32-85 % of the rate then). Uneven
//! ground can tip it fast once it has begun (stepping down off a block's edge in `paper-exp2`:
//! up to 3.7 / s), which is also why the walker does not catch while the swing foot searches
//! lower ground. A slow shove (a hand leaning on the robot for half a second) is, to the IMU,
//! tipping as well. A lean that rises as fast as a push but begins just after the soles jolted
//! (a sole's force or its sensors' shares jumping, `JOLT_WEIGHT`) came from the ground: tipping.

use super::trunk::TrunkSample;
use crate::config::PushParams;
use crate::frames::{Odom, Side, Vector2};

/// A sole's force jumping by more than this share of the robot's weight from one sample to the
/// next, or one sensor's share of that sole's force by more than `JOLT_SHARE`, is a jolt from
/// the ground (a sole landing on, sliding off or rocking over an edge). In the simulator a
/// 0.8 N s push on flat ground changed no sole by more than 8 % of the weight nor any share by
/// more than 0.06 in the 0.1 s before the lean began, while most of the jolts that uneven
/// ground gave as fast as a push did (`tests/sim/README.md`, "Push or tipping").
const JOLT_WEIGHT: f64 = 0.12;
const JOLT_SHARE: f64 = 0.2;
/// A lean that began within this long after a jolt [s] came from the ground.
const JOLT_WINDOW: f64 = 0.1;
/// Sensors per sole looked at (the rest are left out of the share test).
const MAX_SENSORS: usize = 8;

/// A sole's last accepted sample: its total force and each sensor's share of it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct SoleSample {
    total: f64,
    shares: [f64; MAX_SENSORS],
}

/// What set the pelvis tipping, from how fast its lean rate rose (see the module's docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PushCause {
    /// From calm to beyond `push.lean_rate` within `push.rise_time`: a blow from outside.
    Push,
    /// More slowly (the pelvis falling over what supports the stance sole), or just after the
    /// soles jolted (the ground moved them first): terrain, or the aftermath of a step, not a
    /// push.
    Tipping,
}

/// A recognised push or tipping, in the pelvis's heading frame (x forward, y left).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// The pelvis's lean (sine of the tilt, per axis) when it was recognised.
    pub lean: Vector2<Odom>,
    /// Its rate [1/s].
    pub lean_rate: Vector2<Odom>,
    pub cause: PushCause,
    /// Since the rate was last calm (below a quarter of `push.lean_rate`) [s]; infinite if
    /// it never was.
    pub rise: f64,
    /// The soles jolted just before the lean began (the ground moved them first).
    pub ground_first: bool,
}

impl Push {
    /// What `s` shows, as a push (the capture point's view: cause and rise do not enter it).
    pub fn of(s: &TrunkSample) -> Push {
        Push {
            lean: s.heading_lean(),
            lean_rate: s.heading_lean_rate(),
            cause: PushCause::Push,
            rise: 0.0,
            ground_first: false,
        }
    }

    /// A push, not tipping.
    pub fn is_push(&self) -> bool {
        self.cause == PushCause::Push
    }

    /// The way the pelvis is falling, as a word: forward, backward, left or right.
    pub fn direction(&self) -> &'static str {
        let r = self.lean_rate.coords;
        if r.x.abs() >= r.y.abs() {
            if r.x >= 0.0 {
                "forward"
            } else {
                "backward"
            }
        } else if r.y >= 0.0 {
            "left"
        } else {
            "right"
        }
    }
}

impl std::fmt::Display for Push {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "pelvis tipping {} at {:.2} / s, leaning {:.1} deg, ",
            self.direction(),
            self.lean_rate.coords.norm(),
            self.lean.coords.norm().min(1.0).asin().to_degrees()
        )?;
        if self.rise.is_finite() {
            write!(f, "{:.3} s from calm", self.rise)?;
        } else {
            write!(f, "never calm")?;
        }
        if self.ground_first {
            write!(f, ", the soles jolted just before")?;
        }
        write!(f, " (imu)")
    }
}

/// Where the foot catching a push lands [m, odom] and the capture point estimate it came from
/// (see `walker::capture`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CatchStep {
    pub capture_point: Vector2<Odom>,
    pub landing: Vector2<Odom>,
}

/// Recognition between ticks: a push is reported once, until the lean has calmed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PushMonitor {
    /// A push was reported and the lean rate has not yet fallen below half the bound.
    reported: bool,
    /// When the lean rate was last below a quarter of the bound (the IMU sample's time).
    calm_at: Option<f64>,
    /// Each sole's last sample, and when the soles last jolted (see `JOLT_WEIGHT`).
    soles: [Option<SoleSample>; 2],
    jolt_at: Option<f64>,
    /// At the last calm sample: a jolt within JOLT_WINDOW before it.
    ground_first: bool,
    /// The last push and the last tipping reported, and the latest of either.
    pub last_push: Option<Push>,
    pub last_tipping: Option<Push>,
    pub last_lean: Option<Push>,
}

impl PushMonitor {
    /// A push was recognised and the pelvis's lean rate has not calmed since.
    pub fn active(&self) -> bool {
        self.reported
    }

    /// A recognition the walker reports: remembered.
    pub fn record(&mut self, push: Push) {
        if push.is_push() {
            self.last_push = Some(push);
        } else {
            self.last_tipping = Some(push);
        }
        self.last_lean = Some(push);
    }

    /// One accepted sole sample (`forces` per sensor [N], `weight` the robot's [N]): a jolt
    /// from the ground is noted.
    pub fn sole_sample(&mut self, side: Side, at: f64, forces: &[f64], weight: f64) {
        let total: f64 = forces.iter().sum();
        let mut shares = [0.0; MAX_SENSORS];
        if total > 1e-9 {
            for (s, f) in shares.iter_mut().zip(forces) {
                *s = f / total;
            }
        }
        let now = SoleSample { total, shares };
        if let Some(before) = self.soles[side.index()] {
            // The shares only where the sole carries something both times.
            let loaded = total.min(before.total) > JOLT_WEIGHT * weight;
            let shifted = loaded
                && (now.shares.iter().zip(before.shares)).any(|(a, b)| (a - b).abs() > JOLT_SHARE);
            if (total - before.total).abs() > JOLT_WEIGHT * weight || shifted {
                self.jolt_at = Some(at);
            }
        }
        self.soles[side.index()] = Some(now);
    }

    /// The tick's check: `trunk`, the IMU's latest sample if live: a push newly recognised.
    pub fn check(&mut self, p: &PushParams, trunk: Option<&TrunkSample>) -> Option<Push> {
        let Some(s) = trunk.filter(|_| p.enabled) else {
            (self.reported, self.calm_at) = (false, None);
            return None;
        };
        let lean_rate = s.heading_lean_rate();
        let rate = lean_rate.coords.norm();
        if rate < 0.25 * p.lean_rate {
            self.calm_at = Some(s.at);
            self.ground_first = self.jolt_at.is_some_and(|j| s.at - j <= JOLT_WINDOW);
        }
        if rate < 0.5 * p.lean_rate {
            self.reported = false;
        }
        if self.reported || rate < p.lean_rate {
            return None;
        }
        self.reported = true;
        let rise = self.calm_at.map_or(f64::INFINITY, |c| s.at - c);
        Some(Push {
            cause: if rise <= p.rise_time && !self.ground_first {
                PushCause::Push
            } else {
                PushCause::Tipping
            },
            rise,
            ground_first: self.ground_first,
            ..Push::of(s)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Params;

    /// At `at`, pitched by `angle` about the body's y axis, at `rate` about it, yawed by `yaw`.
    fn sample_at(at: f64, yaw: f64, angle: f64, rate: f64) -> TrunkSample {
        let (sy, cy) = (0.5 * yaw).sin_cos();
        let (sp, cp) = (0.5 * angle).sin_cos();
        // q = yaw about z, then pitch about the body's y.
        let q = [-sy * sp, cy * sp, sy * cp, cy * cp];
        TrunkSample::new(at, q, [0.0, rate, 0.0]).unwrap()
    }

    fn sample(yaw: f64, angle: f64, rate: f64) -> TrunkSample {
        sample_at(0.0, yaw, angle, rate)
    }

    #[test]
    fn a_sudden_rise_just_after_the_soles_jolted_is_tipping() {
        let p = Params::built_in().push;
        let w = 20.0;
        for (jolt, cause) in [
            (None, PushCause::Push),
            // The left sole's load jumping by 4 N (20 % of the weight) 50 ms before.
            (Some([6.0, 6.0, 6.0]), PushCause::Tipping),
            // Its load the same but moved from the heel to the toes.
            (Some([5.0, 5.0, 0.0]), PushCause::Tipping),
            // A shift as small as a push's own (no sensor by more than 1 N, shares by 0.1).
            (Some([3.5, 3.5, 3.0]), PushCause::Push),
        ] {
            let mut m = PushMonitor::default();
            m.sole_sample(Side::Left, 0.9, &[3.0, 3.0, 4.0], w);
            m.sole_sample(Side::Right, 0.9, &[3.0, 3.0, 4.0], w);
            if let Some(f) = jolt {
                m.sole_sample(Side::Left, 0.95, &f, w);
            }
            assert_eq!(m.check(&p, Some(&sample_at(1.0, 0.0, 0.0, 0.05))), None);
            let r = m.check(&p, Some(&sample_at(1.02, 0.0, 0.01, 2.0))).unwrap();
            assert_eq!(r.cause, cause, "{jolt:?}");
            assert_eq!(r.ground_first, cause == PushCause::Tipping, "{jolt:?}");
        }
        // A jolt more than 0.1 s before the lean began: a push.
        let mut m = PushMonitor::default();
        m.sole_sample(Side::Left, 0.7, &[3.0, 3.0, 4.0], w);
        m.sole_sample(Side::Left, 0.75, &[6.0, 6.0, 6.0], w);
        m.check(&p, Some(&sample_at(1.0, 0.0, 0.0, 0.05)));
        let r = m.check(&p, Some(&sample_at(1.02, 0.0, 0.01, 2.0))).unwrap();
        assert_eq!(r.cause, PushCause::Push);
    }

    #[test]
    fn a_sudden_rise_is_a_push_a_gradual_one_tipping() {
        let p = Params::built_in().push;
        // Calm, then at 2 / s 20 ms later: a push.
        let mut m = PushMonitor::default();
        assert_eq!(m.check(&p, Some(&sample_at(1.0, 0.0, 0.0, 0.05))), None);
        let push = m.check(&p, Some(&sample_at(1.02, 0.0, 0.01, 2.0))).unwrap();
        assert_eq!(push.cause, PushCause::Push);
        assert!((push.rise - 0.02).abs() < 1e-9 && push.is_push());
        // A pendulum falling from rest over an edge: the rate grows by e^(7 t) from 0.05 / s;
        // it passes a quarter of the bound long before the bound: tipping.
        let mut m = PushMonitor::default();
        let mut found = None;
        for k in 0..200 {
            let t = 2.0 + 0.005 * f64::from(k);
            let rate = 0.05 * (7.0 * (t - 2.0)).exp();
            if let Some(r) = m.check(&p, Some(&sample_at(t, 0.0, 0.1, rate))) {
                found = Some(r);
                break;
            }
        }
        let tip = found.expect("recognised");
        assert_eq!(tip.cause, PushCause::Tipping);
        // ln(4) / 7 = 0.198 s from a quarter of the bound to the bound.
        assert!((tip.rise - 0.2).abs() < 0.01, "{}", tip.rise);
        assert!(tip.to_string().contains("s from calm"), "{tip}");
        // Never calm since the IMU came: tipping.
        let mut m = PushMonitor::default();
        let r = m.check(&p, Some(&sample_at(3.0, 0.0, 0.1, 1.5))).unwrap();
        assert_eq!(r.cause, PushCause::Tipping);
        assert!(r.to_string().contains("never calm"), "{r}");
    }

    #[test]
    fn a_fast_lean_is_a_push_once_until_it_calms() {
        let p = Params::built_in().push;
        let mut m = PushMonitor::default();
        // The walk's own sway: nothing.
        assert_eq!(m.check(&p, Some(&sample(0.3, 0.02, 0.1))), None);
        // Tipping forward at 2 / s, the pelvis yawed 0.3: forward in its own frame.
        let push = m.check(&p, Some(&sample(0.3, 0.1, 2.0))).expect("a push");
        assert_eq!(push.direction(), "forward");
        assert!((push.lean_rate.x() - 2.0 * 0.1f64.cos()).abs() < 1e-9);
        assert!(push.lean_rate.y().abs() < 1e-9);
        assert!((push.lean.x() - 0.1f64.sin()).abs() < 1e-9);
        // Still tipping, or slowing but above half the bound: the same push.
        assert_eq!(m.check(&p, Some(&sample(0.3, 0.2, 1.5))), None);
        assert_eq!(m.check(&p, Some(&sample(0.3, 0.2, 0.4))), None);
        // Calmed, then tipping backward: a new push.
        assert_eq!(m.check(&p, Some(&sample(0.3, 0.2, 0.1))), None);
        let back = m.check(&p, Some(&sample(0.3, 0.2, -1.0))).expect("a push");
        assert_eq!(back.direction(), "backward");
        assert!(back.to_string().contains("backward"), "{back}");
    }

    #[test]
    fn no_push_without_an_imu_or_when_disabled() {
        let mut p = Params::built_in().push;
        let mut m = PushMonitor::default();
        assert_eq!(m.check(&p, None), None);
        p.enabled = false;
        assert_eq!(m.check(&p, Some(&sample(0.0, 0.1, 5.0))), None);
        p.enabled = true;
        assert!(m.check(&p, Some(&sample(0.0, 0.1, 5.0))).is_some());
    }
}
