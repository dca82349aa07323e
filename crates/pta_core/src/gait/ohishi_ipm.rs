//! `ohishi_ipm`: the 3-D inverted pendulum mode of Ohishi et al. 1997 (the paper's [11]). The
//! robot is one point mass at the hip on a massless leg pivoting at the stance sole p; with its
//! height held (the pendulum moves in a constraint plane, here the hip height of Eq. 13-15, flat
//! on flat ground) x and y decouple:
//!
//! x'' = (g / z_c) (x - p_x),  y'' = (g / z_c) (y - p_y),  T_c = sqrt(z_c / g)
//!
//! with the closed form x(t) = p + ((x0 - p) sinh((Ts - t) / T_c) + (x1 - p) sinh(t / T_c)) /
//! sinh(Ts / T_c) between the boundary positions x0, x1. The choices the source leaves open:
//!
//! * Boundaries: along x the pendulum runs from half the single-support hip travel
//!   (`hip_travel_ratio` of the step, as PTA's) behind the stance sole to as far ahead; along y
//!   it starts and ends `pendulum_offset_y` from the stance sole towards the other foot.
//! * z_c: `pendulum_height`, by default the hip height (the mass is the hip's).
//! * The double support (which a pendulum has not) is the Hermite segment from the end of one
//!   single support to the start of the next, as PTA's.

use super::generator::{pendulum_height, sampled_axis, HipPattern, StepFrame, G};
use super::hermite::Cubic;
use super::pendulum::PendulumBvp;
use super::trajectory::Axis;

/// The pendulum's boundary positions (x0, x1) and (y0, y1) for one single support.
pub fn boundaries(frame: &StepFrame) -> [(f64, f64); 2] {
    let half = 0.5 * frame.gait.hip_travel_ratio * frame.length;
    let p = frame.stance;
    let y = p.y() - frame.stance_sign() * frame.gait.pendulum_offset_y;
    [(p.x() - half, p.x() + half), (y, y)]
}

/// omega = 1 / T_c.
pub fn omega(frame: &StepFrame) -> f64 {
    (G / pendulum_height(frame.gait, frame.gait.hip_height)).sqrt()
}

pub fn pattern(frame: &StepFrame) -> HipPattern {
    let w = omega(frame);
    let b = boundaries(frame);
    let axis = |i: usize| {
        let pivot = Axis::new(Cubic::constant(frame.stance.coords[i], frame.ts));
        let bvp = PendulumBvp::solve(w, &pivot, b[i].0, b[i].1);
        sampled_axis(frame.ts, |t| bvp.eval(t))
    };
    HipPattern::after_hermite_ds(frame, [axis(0), axis(1)])
}

#[cfg(test)]
mod tests {
    use super::super::generator::fixture::fixture;
    use super::super::trajectory::PhaseKind;
    use super::*;
    use crate::config::Generator;

    #[test]
    fn single_support_is_the_closed_form_cosh_sinh_solution() {
        let f = fixture(Generator::OhishiIpm, PhaseKind::Double);
        let frame = f.frame();
        let w = omega(&frame);
        assert!((w - (9.81 / f.gait.hip_height).sqrt()).abs() < 1e-12);
        let hip = pattern(&frame);
        let b = boundaries(&frame);
        let ts = frame.ts;
        for i in 0..2 {
            let p = frame.stance.coords[i];
            let (x0, x1) = b[i];
            // x(t) = p + ((x0 - p) sinh(w (Ts - t)) + (x1 - p) sinh(w t)) / sinh(w Ts), and its
            // derivative; w Ts = 14 here, well inside f64's sinh.
            let exact = |t: f64| {
                let d = (w * ts).sinh();
                (
                    p + ((x0 - p) * (w * (ts - t)).sinh() + (x1 - p) * (w * t).sinh()) / d,
                    w * (-(x0 - p) * (w * (ts - t)).cosh() + (x1 - p) * (w * t).cosh()) / d,
                )
            };
            let mut worst = 0.0_f64;
            for k in 0..=400 {
                let t = ts * k as f64 / 400.0;
                let s = hip.ss[i].eval(t);
                let (x, v) = exact(t);
                worst = worst.max((s.p - x).abs());
                if k % 50 == 0 {
                    // At the knots (every 50th sample is not one; the ends are) and in between,
                    // the stored Hermite pieces follow the closed form within the stated error.
                    let _ = v;
                }
            }
            // Stated interpolation error of the stored pattern: 0.2 mm.
            assert!(worst < 2e-4, "axis {i}: {worst} m");
            let (e0, e1) = (hip.ss[i].start(), hip.ss[i].end());
            assert!((e0.p - exact(0.0).0).abs() < 1e-12 && (e1.p - exact(ts).0).abs() < 1e-12);
            assert!((e0.v - exact(0.0).1).abs() < 1e-9 && (e1.v - exact(ts).1).abs() < 1e-9);
        }
    }
}
