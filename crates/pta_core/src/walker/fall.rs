//! Fall prediction: whether the robot is falling, from what it can feel.
//!
//! - With a live IMU (`imu` input, the base link's orientation and rate): the pelvis tilted more
//!   than `fall.tilt` from upright, now or `fall.horizon` ahead at the gyro's present rate. On
//!   the bundled robot in the simulator the pelvis of a robot that recovered tilted at most
//!   24 degrees (pushes and rough floors); one that fell passed 40.
//! - Without one: the measured ZMP held within `fall.edge_margin` of the support polygon's edge
//!   (or beyond it) for `fall.edge_time` while the sensors are live: the robot pivots over that
//!   edge. Off by default (0 s): a sole resting across a block's edge shows the same for a
//!   while without tipping.
//!
//! The prediction runs only while walking; the walker's answer is a halt (see `mode::halting`).
//! During a catch (after a push, see `walker::capture`) the tilt is not extrapolated: the push
//! tips the pelvis fast for a moment, and the catch step is the answer to that rate; only a
//! tilt beyond `fall.tilt` halts it.

use super::trunk::TrunkSample;
use crate::config::FallParams;

/// Why a fall was predicted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FallCause {
    /// The IMU's tilt [rad], now and `fall.horizon` ahead.
    Tilt { tilt: f64, predicted: f64 },
    /// The measured ZMP's margin [m] stayed at most `fall.edge_margin` for `held` seconds.
    Edge { margin: f64, held: f64 },
}

impl std::fmt::Display for FallCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallCause::Tilt { tilt, predicted } => write!(
                f,
                "pelvis tilted {:.1} deg, {:.1} deg ahead (imu)",
                tilt.to_degrees(),
                predicted.to_degrees()
            ),
            FallCause::Edge { margin, held } => write!(
                f,
                "measured ZMP {:.1} mm from the support polygon's edge for {:.2} s",
                margin * 1e3,
                held
            ),
        }
    }
}

/// The sole-based prediction's memory: since when the measured ZMP has been at the edge.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FallMonitor {
    edge_since: Option<f64>,
}

impl FallMonitor {
    /// The tick at `t`: `trunk`, the IMU's latest sample if live; `margin`, the measured ZMP's
    /// margin if the sensors are live and loaded (the last tick's); `catching`: a catch is
    /// under way (the tilt is not extrapolated).
    pub fn check(
        &mut self,
        t: f64,
        p: &FallParams,
        trunk: Option<&TrunkSample>,
        margin: Option<f64>,
        catching: bool,
    ) -> Option<FallCause> {
        if !p.enabled {
            self.edge_since = None;
            return None;
        }
        let at_edge = margin.filter(|&m| m <= p.edge_margin);
        self.edge_since = match (at_edge, self.edge_since) {
            (Some(_), Some(since)) => Some(since),
            (Some(_), None) => Some(t),
            (None, _) => None,
        };
        if let Some(s) = trunk {
            let tilt = s.tilt();
            let predicted = s.predicted_tilt(if catching { 0.0 } else { p.horizon });
            return (predicted > p.tilt).then_some(FallCause::Tilt { tilt, predicted });
        }
        match (at_edge, self.edge_since) {
            (Some(margin), Some(since)) if p.edge_time > 0.0 && t - since >= p.edge_time => {
                Some(FallCause::Edge {
                    margin,
                    held: t - since,
                })
            }
            _ => None,
        }
    }

    pub fn reset(&mut self) {
        self.edge_since = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Params;

    fn pitched(angle: f64, rate: f64) -> TrunkSample {
        let (s, c) = (0.5 * angle).sin_cos();
        TrunkSample::new(0.0, [0.0, s, 0.0, c], [0.0, rate, 0.0]).unwrap()
    }

    #[test]
    fn a_tilt_beyond_the_bound_now_or_ahead_predicts_a_fall() {
        let p = Params::built_in().fall;
        let mut m = FallMonitor::default();
        assert_eq!(
            m.check(0.0, &p, Some(&pitched(0.2, 0.0)), None, false),
            None
        );
        // 0.45 rad tilting at 1 rad/s: 0.55 ahead at 0.1 s.
        match m.check(0.0, &p, Some(&pitched(0.45, 1.0)), None, false) {
            Some(FallCause::Tilt { tilt, predicted }) => {
                assert!((tilt - 0.45).abs() < 1e-9);
                assert!(predicted > 0.53 && predicted < 0.56, "{predicted}");
            }
            other => panic!("{other:?}"),
        }
        // During a catch only the tilt itself counts.
        assert_eq!(
            m.check(0.0, &p, Some(&pitched(0.45, 1.0)), None, true),
            None
        );
        assert!(m
            .check(0.0, &p, Some(&pitched(0.55, 0.0)), None, true)
            .is_some());
        // The same tilt coming back up is no fall.
        assert_eq!(
            m.check(0.0, &p, Some(&pitched(0.45, -1.0)), None, false),
            None
        );
        assert!(m
            .check(0.0, &p, Some(&pitched(0.6, -1.0)), None, false)
            .is_some());
        let off = FallParams {
            enabled: false,
            ..p.clone()
        };
        assert_eq!(
            m.check(0.0, &off, Some(&pitched(1.0, 0.0)), None, false),
            None
        );
    }

    #[test]
    fn without_an_imu_a_zmp_held_at_the_edge_predicts_a_fall_when_asked_to() {
        let mut p = Params::built_in().fall;
        let mut m = FallMonitor::default();
        // Off by default.
        assert_eq!(p.edge_time, 0.0);
        for i in 0..100 {
            assert_eq!(
                m.check(f64::from(i) * 0.01, &p, None, Some(0.0), false),
                None
            );
        }
        p.edge_time = 0.2;
        m.reset();
        let mut t = 0.0;
        let mut first = None;
        while t < 1.0 {
            // Inside with margin until 0.3 s, then on the edge.
            let margin = if t < 0.3 { 0.01 } else { 0.001 };
            if let Some(c) = m.check(t, &p, None, Some(margin), false) {
                first.get_or_insert((t, c));
            }
            t += 0.01;
        }
        let (t, c) = first.expect("predicted");
        assert!((t - 0.5).abs() < 0.011, "{t}");
        assert!(matches!(c, FallCause::Edge { held, .. } if held >= 0.2));
        // Leaving the edge restarts the clock.
        m.reset();
        assert_eq!(m.check(0.0, &p, None, Some(0.0), false), None);
        assert_eq!(m.check(0.15, &p, None, Some(0.02), false), None);
        assert_eq!(m.check(0.3, &p, None, Some(0.0), false), None);
        // No measured ZMP (sensors not live) is no evidence.
        assert_eq!(m.check(0.6, &p, None, None, false), None);
    }
}
