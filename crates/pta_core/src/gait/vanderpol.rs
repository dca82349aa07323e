//! `vanderpol`: a Van der Pol oscillator as the gait's rhythm generator, after Katoh & Mori (the
//! paper's [15]), whose point is a limit cycle that attracts every disturbed trajectory. The
//! hip's lateral position is y = y_m + A xi, where xi obeys, in the scaled time s = w t,
//!
//! xi'' - eps (1 - xi^2) xi' + xi = 0,  eps = `vanderpol_mu`
//!
//! The choices the source leaves open:
//!
//! * Period: one lateral oscillation per two steps, 2 (Ts + Td): w = P(eps) / (2 (Ts + Td)) with
//!   P(eps) the limit cycle's period in s (measured once per plan on the cycle itself).
//! * Amplitude: A = (separation / 2 - `pendulum_offset_y`) / xi_max, so the extreme of the cycle
//!   is `pendulum_offset_y` from the stance foot; y_m is the middle between the stance foot and
//!   the other foot's place. Each single support lies in the middle of the half cycle on its
//!   stance foot's side (Td / 2 after y crosses y_m): a large eps makes a relaxation oscillation
//!   whose half cycles dwell near their extreme, as a quasi-static walk needs.
//! * State: carried in the hip's planned state, the oscillator runs freely through the double and
//!   the single support of every step; a touchdown that moves a step's start moves its state
//!   off the cycle, and the cycle draws it back. From a stand (the equilibrium xi = 0, which never
//!   oscillates) the first weight shift is the Hermite segment onto the cycle's state at the
//!   single support's start.
//! * Forward: in single support the hip travels `hip_travel_ratio` of the step (as PTA's and the
//!   pendulums' do) at constant speed, over the stance foot in the middle; the double support
//!   joins on by a Hermite segment. The oscillator is lateral only.

use super::generator::{sampled_axis, HipPattern, StepFrame};
use super::hermite::Cubic;
use super::trajectory::{Axis, PhaseKind};

/// RK4 step in scaled time [-].
const H: f64 = 0.01;

fn deriv(eps: f64, x: f64, v: f64) -> (f64, f64) {
    (v, eps * (1.0 - x * x) * v - x)
}

/// Advances (xi, xi') by `s` scaled time (negative: backwards).
pub fn advance(eps: f64, state: (f64, f64), s: f64) -> (f64, f64) {
    let n = ((s.abs() / H).ceil() as usize).max(1);
    let h = s / n as f64;
    let (mut x, mut v) = state;
    for _ in 0..n {
        let k1 = deriv(eps, x, v);
        let k2 = deriv(eps, x + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
        let k3 = deriv(eps, x + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
        let k4 = deriv(eps, x + h * k3.0, v + h * k3.1);
        x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    (x, v)
}

/// The limit cycle: period P in scaled time, amplitude xi_max, and xi' where xi crosses 0
/// upwards; measured after the transient from (2, 0) between two successive upward crossings.
pub fn limit_cycle(eps: f64) -> (f64, f64, f64) {
    // Settle: more than ten time constants of the attraction.
    let mut st = advance(eps, (2.0, 0.0), 30.0 + 10.0 * eps);
    let mut t = 0.0;
    let mut crossings = [(0.0, 0.0); 2];
    let mut found = 0;
    let mut peak = 0.0_f64;
    while found < 2 && t < 400.0 {
        let next = advance(eps, st, H);
        if found == 1 {
            peak = peak.max(next.0.abs());
        }
        if st.0 < 0.0 && next.0 >= 0.0 {
            let u = -st.0 / (next.0 - st.0);
            crossings[found] = (t + u * H, st.1 + u * (next.1 - st.1));
            found += 1;
        }
        st = next;
        t += H;
    }
    (crossings[1].0 - crossings[0].0, peak, crossings[0].1)
}

pub fn pattern(frame: &StepFrame) -> HipPattern {
    let g = frame.gait;
    let eps = g.vanderpol_mu;
    let (period, amplitude, rising) = limit_cycle(eps);
    let w = period / (2.0 * (g.single_support_duration + g.double_support_duration));
    let s = frame.stance_sign();
    let y_mid = frame.stance.y() - s * 0.5 * frame.separation;
    let a = ((0.5 * frame.separation - g.pendulum_offset_y) / amplitude).max(0.0);
    let (ds, ts) = (frame.ds_duration, frame.ts);
    let h0 = &frame.start.hip;
    // The oscillator run from `st` over `duration`: its end state and the hip's y.
    let run = |mut st: (f64, f64), duration: f64| {
        let mut last = 0.0;
        let y = sampled_axis(duration, |t| {
            st = advance(eps, st, (t - last) * w);
            last = t;
            (y_mid + a * st.0, a * w * st.1)
        });
        (st, y)
    };
    // The oscillator's state at the single support's start.
    let (ss_start, ds_y) = match frame.start.kind {
        PhaseKind::Start => {
            // The single support in the middle of the half cycle on the stance side.
            let on_cycle = advance(eps, (0.0, rising), 0.5 * g.double_support_duration * w);
            let st = (s * on_cycle.0, s * on_cycle.1);
            let y = Axis::new(Cubic::hermite(
                h0.p.y(),
                h0.v.y(),
                y_mid + a * st.0,
                a * w * st.1,
                ds,
            ));
            (st, y)
        }
        _ => {
            let st0 = if a > 0.0 {
                ((h0.p.y() - y_mid) / a, h0.v.y() / (a * w))
            } else {
                (0.0, 0.0)
            };
            run(st0, ds)
        }
    };
    let (_, ss_y) = run(ss_start, ts);
    let v = g.hip_travel_ratio * frame.length / ts;
    let x0 = frame.stance.x() - 0.5 * v * ts;
    let ss_x = Axis::new(Cubic::hermite(x0, v, x0 + v * ts, v, ts));
    let ds_x = Axis::new(Cubic::hermite(h0.p.x(), h0.v.x(), x0, v, ds));
    HipPattern {
        ds: [ds_x, ds_y],
        ss: [ss_x, ss_y],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_cycle_matches_the_known_one() {
        // The Van der Pol limit cycle for eps = 1: period 6.6632869, amplitude 2.0086198
        // (classical values); for small eps the period tends to 2 pi and the amplitude to 2.
        let (p, amp, _) = limit_cycle(1.0);
        assert!((p - 6.663_286_9).abs() < 2e-3, "{p}");
        assert!((amp - 2.008_62).abs() < 1e-3, "{amp}");
        let (p, amp, _) = limit_cycle(0.05);
        assert!((p - 2.0 * std::f64::consts::PI).abs() < 5e-3, "{p}");
        assert!((amp - 2.0).abs() < 5e-3, "{amp}");
    }

    #[test]
    fn settles_on_its_limit_cycle_from_anywhere() {
        let (_, amp, _) = limit_cycle(1.0);
        for start in [(0.05, 0.0), (4.0, 0.0), (-1.0, 3.0), (0.0, -0.2)] {
            // Twenty periods on, the largest |xi| over one more period is the cycle's.
            let mut st = advance(1.0, start, 20.0 * 6.663);
            let mut peak = 0.0_f64;
            for _ in 0..700 {
                st = advance(1.0, st, 0.01);
                peak = peak.max(st.0.abs());
            }
            assert!((peak - amp).abs() < 2e-3, "from {start:?}: {peak}");
        }
    }
}
