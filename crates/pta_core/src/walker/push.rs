//! Push recognition: a push is the pelvis starting to lean faster than the walk ever makes it.
//!
//! The walk keeps the pelvis upright: on the bundled robot in the simulator its lean rate
//! stays below 0.1 / s on flat ground (a touchdown's jolt included), while a 0.8 N s push over
//! 0.1 s tips it at 1-2 / s within 50 ms. Uneven ground can tip it as fast (stepping down off
//! a block's edge in `paper-exp2`: up to 3.7 / s), which is why the walker catches only while
//! the swing foot is on its planned path, not while it searches lower ground. A rate beyond
//! `push.lean_rate` (0.9 / s) is a push (those rates are the pelvis orientation of
//! `tests/sim/run_scenario flat-push-forward --seed 4 --trace F.npz` and of `paper-exp2`,
//! differentiated: the trace's `qpos[:, 3:7]`);
//! the next one is recognised once the rate has fallen below half of that. Only with a live IMU:
//! the soles alone cannot tell a push from a step onto uneven ground (both move the CoP to an
//! edge and load a swing foot early).

use super::trunk::TrunkSample;
use crate::config::PushParams;
use crate::frames::{Odom, Vector2};

/// A recognised push, in the pelvis's heading frame (x forward, y left).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// The pelvis's lean (sine of the tilt, per axis) when it was recognised.
    pub lean: Vector2<Odom>,
    /// Its rate [1/s].
    pub lean_rate: Vector2<Odom>,
}

impl Push {
    /// What `s` shows, as a push.
    pub fn of(s: &TrunkSample) -> Push {
        Push {
            lean: s.heading_lean(),
            lean_rate: s.heading_lean_rate(),
        }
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
            "pelvis tipping {} at {:.2} / s, leaning {:.1} deg (imu)",
            self.direction(),
            self.lean_rate.coords.norm(),
            self.lean.coords.norm().min(1.0).asin().to_degrees()
        )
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
}

impl PushMonitor {
    /// A push was recognised and the pelvis's lean rate has not calmed since.
    pub fn active(&self) -> bool {
        self.reported
    }

    /// The tick's check: `trunk`, the IMU's latest sample if live: a push newly recognised.
    pub fn check(&mut self, p: &PushParams, trunk: Option<&TrunkSample>) -> Option<Push> {
        let Some(s) = trunk.filter(|_| p.enabled) else {
            self.reported = false;
            return None;
        };
        let lean_rate = s.heading_lean_rate();
        let rate = lean_rate.coords.norm();
        if rate < 0.5 * p.lean_rate {
            self.reported = false;
        }
        if self.reported || rate < p.lean_rate {
            return None;
        }
        self.reported = true;
        Some(Push::of(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Params;

    /// Pitched by `angle` about the body's y axis, at `rate` about it, yawed by `yaw`.
    fn sample(yaw: f64, angle: f64, rate: f64) -> TrunkSample {
        let (sy, cy) = (0.5 * yaw).sin_cos();
        let (sp, cp) = (0.5 * angle).sin_cos();
        // q = yaw about z, then pitch about the body's y.
        let q = [-sy * sp, cy * sp, sy * cp, cy * cp];
        TrunkSample::new(0.0, q, [0.0, rate, 0.0]).unwrap()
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
