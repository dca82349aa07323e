//! Measured-ZMP feedback onto the hip: in single support with live sensors the hip moves
//! against the error between the measured and the model ZMP, a bounded Hermite segment
//! re-planned from the current offset and its velocity, so the hip stays C1.

use crate::config::FeedbackParams;
use crate::frames::{Odom, Point2, Vector2};
use crate::gait::hermite::{Cubic, Sample};
use crate::gait::trajectory::CartesianTargets;

/// One coordinate of the feedback hip offset: a Hermite segment from `t0`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OffsetAxis {
    t0: f64,
    seg: Cubic,
    target: f64,
}

impl OffsetAxis {
    fn zero() -> OffsetAxis {
        OffsetAxis {
            t0: 0.0,
            seg: Cubic::constant(0.0, f64::INFINITY),
            target: 0.0,
        }
    }
    fn eval(&self, t: f64) -> Sample {
        let local = (t - self.t0).max(0.0);
        if local > self.seg.duration() {
            Sample::at_rest(self.seg.end().p)
        } else {
            self.seg.eval(local)
        }
    }
}

/// The ZMPs the feedback acts on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ZmpPair {
    pub measured: Option<Point2<Odom>>,
    pub model: Option<Point2<Odom>>,
}

/// The feedback's state between ticks.
#[derive(Clone, Debug)]
pub struct HipFeedback {
    /// The hip offset in odom x and y.
    offset: [OffsetAxis; 2],
    /// The measured and model ZMP of the previous tick's status. The feedback of a tick acts on
    /// these: a one-tick delay, because this tick's ZMPs follow from this tick's targets, which
    /// already include the offset.
    previous_zmp: ZmpPair,
}

impl Default for HipFeedback {
    fn default() -> HipFeedback {
        HipFeedback {
            offset: [OffsetAxis::zero(); 2],
            previous_zmp: ZmpPair::default(),
        }
    }
}

impl HipFeedback {
    /// Re-plans the offset at `t`: towards zero without live sensors or with the feedback off;
    /// in single support towards the bounded correction of the previous tick's ZMP error; else
    /// (double support, stand) the offset keeps its course.
    pub fn update(&mut self, t: f64, f: &FeedbackParams, live: bool, in_single: bool) {
        let target = if !(f.enabled && live) {
            Some([0.0, 0.0])
        } else if in_single {
            // The receding-horizon Hermite below is a second-order system with damping ratio
            // 2/sqrt(6) = 0.82: it overshoots a change of its target by at most 1.2 %, so a
            // target within 97 % of the bound keeps the hip within it.
            let bound = 0.97 * f.max_hip_shift;
            match (self.previous_zmp.measured, self.previous_zmp.model) {
                (Some(m), Some(p)) => {
                    let (m, p) = (m.xy(), p.xy());
                    // A ZMP that is not finite (forces at the float extremes overflow the
                    // centre of pressure) says nothing: the offset keeps its course.
                    let finite = m.iter().chain(&p).all(|v| v.is_finite());
                    finite.then(|| {
                        std::array::from_fn(|i| (-f.zmp_gain * (m[i] - p[i])).clamp(-bound, bound))
                    })
                }
                _ => None,
            }
        } else {
            None
        };
        let Some(target) = target else { return };
        let settle = f.settle_time;
        for (i, axis) in self.offset.iter_mut().enumerate() {
            // An unchanged target: the segment under way reaches it exactly.
            if (target[i] - axis.target).abs() < 1e-9 {
                continue;
            }
            let now = axis.eval(t);
            *axis = OffsetAxis {
                t0: t,
                seg: Cubic::hermite(now.p, now.v, target[i], 0.0, settle),
                target: target[i],
            };
        }
    }

    /// Adds the offset at `t` to the hip of `c`.
    pub fn apply(&self, t: f64, c: &mut CartesianTargets) {
        for (i, axis) in self.offset.iter().enumerate() {
            let o = axis.eval(t);
            c.hip.p.coords[i] += o.p;
            c.hip.v.coords[i] += o.v;
            c.hip.a.coords[i] += o.a;
        }
    }

    /// True when the offset is zero at `t` and at every time after (both axes at rest at
    /// zero, their segments run out): what the offset adds from then on is exactly nothing.
    pub fn zero_from(&self, t: f64) -> bool {
        self.offset.iter().all(|a| {
            *a == OffsetAxis::zero()
                || (a.target == 0.0 && t - a.t0 > a.seg.duration() && a.seg.end().p == 0.0)
        })
    }

    /// The offset in x and y at `t`: position, velocity, acceleration.
    pub fn samples(&self, t: f64) -> [Sample; 2] {
        self.offset.map(|axis| axis.eval(t))
    }

    /// The offset at `t`.
    pub fn offset(&self, t: f64) -> Vector2<Odom> {
        Vector2::new(self.offset[0].eval(t).p, self.offset[1].eval(t).p)
    }

    /// Records this tick's ZMPs, for the next tick's update.
    pub fn remember(&mut self, zmp: ZmpPair) {
        self.previous_zmp = zmp;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A measured ZMP that is not finite (the centre of pressure of forces at the float
    /// extremes overflows) leaves the offset on its course instead of making it NaN, which would
    /// make every later window point unreachable.
    #[test]
    fn a_zmp_that_is_not_finite_leaves_the_offset_on_its_course() {
        let p = crate::testing::bundled_params().expect("params");
        let mut fb = HipFeedback::default();
        let zmp = |x: f64| ZmpPair {
            measured: Some(Point2::new(x, 0.0)),
            model: Some(Point2::new(0.0, 0.0)),
        };
        fb.remember(zmp(0.01));
        fb.update(0.0, &p.feedback, true, true);
        let course = fb.clone();
        for bad in [f64::NAN, f64::INFINITY] {
            fb.remember(zmp(bad));
            fb.update(0.1, &p.feedback, true, true);
            for t in [0.1, 0.2, 1.0] {
                assert_eq!(fb.samples(t), course.samples(t), "{bad} at {t}");
                assert!(fb.offset(t).coords.iter().all(|v| v.is_finite()));
            }
        }
        // A finite one moves it again.
        fb.remember(zmp(-0.01));
        fb.update(0.2, &p.feedback, true, true);
        assert!(fb.offset(1.0).x() > 0.0);
    }
}
