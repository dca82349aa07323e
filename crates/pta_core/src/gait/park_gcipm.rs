//! `park_gcipm`: the gravity-compensated inverted pendulum mode of Park & Kim (the paper's [10]).
//! Two point masses: the body (base and stance leg, share 1 - mu) on the pendulum pivoting at the
//! stance sole p, and the swing leg (share mu) at the midpoint s = (h + f_sw) / 2 of the hip and
//! the swing sole. The swing leg's gravity moment about the pivot is compensated in the
//! pendulum's equation (its inertia is not: that is the mode's approximation), so that the
//! gravity-and-body-inertia ZMP stays at the pivot:
//!
//! (1 - mu) (c_b - p - c_b'' / w^2) + mu (s - p) = 0,  w^2 = g / z_b
//!
//! With the mass model's body centre c_b = ((1 - 1.5 mu) h + 0.5 mu f_st) / (1 - mu) (the stance
//! leg's mass at the midpoint of hip and stance sole f_st), s is affine in c_b and f_sw, and the
//! equation becomes c_b'' = W^2 (c_b - q(t)) with
//!
//! k = mu / (1 - mu),  a = 0.5 (1 - mu) / (1 - 1.5 mu),  b = -0.25 mu / (1 - 1.5 mu),
//! W^2 = w^2 (1 + k a),  q = ((1 + k) p - k b f_st - 0.5 k f_sw(t)) / (1 + k a)
//!
//! q is piecewise cubic (the swing foot's x and y, Eq. 20), so its closed form is
//! [`PendulumBvp`]'s. Open choices as `ohishi_ipm`'s: the same hip boundary positions, the
//! Hermite double support; the pivot p `zmp_inset_y` inside the stance sole's centre (with the
//! legs' mass the hip otherwise goes beyond the stance foot's reach); z_b: `pendulum_height`,
//! by default 1.5 times the hip height ([`DEFAULT_HEIGHT_RATIO`], a virtual pendulum: the
//! sweep's choice; the mass model's own body height makes the robot fall).

use super::generator::{pendulum_height, sampled_axis, HipPattern, StepFrame, G};
use super::hermite::Cubic;
use super::ohishi_ipm::boundaries;
use super::pendulum::PendulumBvp;
use super::trajectory::Axis;

/// The model's constants for leg share `mu`: (k, a, b).
pub fn constants(mu: f64) -> (f64, f64, f64) {
    let d = 1.0 - 1.5 * mu;
    (mu / (1.0 - mu), 0.5 * (1.0 - mu) / d, -0.25 * mu / d)
}

/// The body's centre under a hip at `h` over the stance sole `p`.
pub fn body_of(mu: f64, h: f64, p: f64) -> f64 {
    ((1.0 - 1.5 * mu) * h + 0.5 * mu * p) / (1.0 - mu)
}

/// The hip under a body centre at `c` (inverse of [`body_of`]).
pub fn hip_of_body(mu: f64, c: f64, p: f64) -> f64 {
    ((1.0 - mu) * c - 0.5 * mu * p) / (1.0 - 1.5 * mu)
}

/// The default pendulum height over the hip height: the flat-ground sweep's choice (README
/// "Comparison systems"). The mass model's body height, (1 - 1.5 mu) / (1 - mu) of the hip's
/// (0.136 m on the bundled robot), with the swing leg's term gives W = 1 / 0.097 s: the hip
/// moves so abruptly at the support exchanges that the robot falls in its first steps.
pub const DEFAULT_HEIGHT_RATIO: f64 = 1.5;

/// w = sqrt(g / z_b).
pub fn omega(frame: &StepFrame) -> f64 {
    let model = DEFAULT_HEIGHT_RATIO * frame.gait.hip_height;
    (G / pendulum_height(frame.gait, model)).sqrt()
}

/// The forcing q of axis `i` (0: x, 1: y) over the single support, and W.
pub fn forcing(frame: &StepFrame, i: usize) -> (Axis, f64) {
    let mu = frame.gait.leg_mass_share;
    let (k, a, b) = constants(mu);
    let w = omega(frame) * (1.0 + k * a).sqrt();
    let p = frame.inset(frame.stance, frame.start.stance).coords[i];
    let f_st = frame.stance.coords[i];
    let c0 = ((1.0 + k) * p - k * b * f_st) / (1.0 + k * a);
    let c1 = -0.5 * k / (1.0 + k * a);
    let mut q: Option<Axis> = None;
    for (_, piece) in frame.swing.axes[i].pieces() {
        let l = piece.duration();
        if !(l > 0.0 && l.is_finite()) {
            continue;
        }
        let (s, e) = (piece.eval(0.0), piece.eval(l));
        let mapped = Cubic::hermite(c0 + c1 * s.p, c1 * s.v, c0 + c1 * e.p, c1 * e.v, l);
        q = Some(match q {
            None => Axis::new(mapped),
            Some(a) => a.then(mapped),
        });
    }
    (
        q.unwrap_or_else(|| Axis::new(Cubic::constant(p, frame.ts))),
        w,
    )
}

pub fn pattern(frame: &StepFrame) -> HipPattern {
    let mu = frame.gait.leg_mass_share;
    let b = boundaries(frame);
    let axis = |i: usize| {
        let p = frame.stance.coords[i];
        let (q, w) = forcing(frame, i);
        let bvp = PendulumBvp::solve(w, &q, body_of(mu, b[i].0, p), body_of(mu, b[i].1, p));
        let r = (1.0 - mu) / (1.0 - 1.5 * mu);
        sampled_axis(frame.ts, |t| {
            let (c, v) = bvp.eval(t);
            (hip_of_body(mu, c, p), r * v)
        })
    };
    HipPattern::after_hermite_ds(frame, [axis(0), axis(1)])
}

#[cfg(test)]
mod tests {
    use super::super::generator::fixture::fixture;
    use super::super::trajectory::PhaseKind;
    use super::*;
    use crate::config::Generator;

    /// The two-mass equation as Park & Kim state it, integrated by RK4 in the hip coordinate
    /// itself (not through the reduction to W and q): with c_b = body_of(h) and
    /// s = (h + f_sw) / 2, (1 - mu)(c_b - p - c_b'' / w^2) + mu (s - p) = 0.
    fn rk4_hip(frame: &StepFrame, i: usize, h0: f64, v0: f64, t: f64, n: usize) -> (f64, f64) {
        let mu = frame.gait.leg_mass_share;
        let w = omega(frame);
        let p = frame.stance.coords[i];
        let r = (1.0 - 1.5 * mu) / (1.0 - mu); // dc_b / dh
        let acc = |t: f64, h: f64| {
            let cb = body_of(mu, h, p);
            let s = 0.5 * (h + frame.swing.eval(t).p.coords[i]);
            let pivot = frame.inset(frame.stance, frame.start.stance).coords[i];
            let cb_dd = w * w * ((cb - pivot) + mu / (1.0 - mu) * (s - pivot));
            cb_dd / r
        };
        let dt = t / n as f64;
        let (mut h, mut v) = (h0, v0);
        for k in 0..n {
            let s = k as f64 * dt;
            let k1 = (v, acc(s, h));
            let k2 = (v + 0.5 * dt * k1.1, acc(s + 0.5 * dt, h + 0.5 * dt * k1.0));
            let k3 = (v + 0.5 * dt * k2.1, acc(s + 0.5 * dt, h + 0.5 * dt * k2.0));
            let k4 = (v + dt * k3.1, acc(s + dt, h + dt * k3.0));
            h += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            v += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        (h, v)
    }

    #[test]
    fn matches_its_closed_form_and_the_two_mass_equation() {
        let mut f = fixture(Generator::ParkGcipm, PhaseKind::Double);
        // A tall pendulum keeps W Ts moderate, so that integrating forwards from the start is
        // an accurate truth (RK4 amplifies its error by e^(W t)).
        f.gait.pendulum_height = 2.0;
        let frame = f.frame();
        let mu = f.gait.leg_mass_share;
        let b = boundaries(&frame);
        let hip = pattern(&frame);
        for i in 0..2 {
            let p = frame.stance.coords[i];
            let (q, w) = forcing(&frame, i);
            let bvp = PendulumBvp::solve(w, &q, body_of(mu, b[i].0, p), body_of(mu, b[i].1, p));
            let (c0, cv0) = bvp.eval(0.0);
            let h0 = hip_of_body(mu, c0, p);
            let v0 = cv0 * (1.0 - mu) / (1.0 - 1.5 * mu);
            assert!((h0 - b[i].0).abs() < 1e-12);
            for k in 1..=8 {
                let t = frame.ts * k as f64 / 8.0;
                let (c, _) = bvp.eval(t);
                let (h, _) = rk4_hip(&frame, i, h0, v0, t, 20_000);
                assert!((hip_of_body(mu, c, p) - h).abs() < 1e-7, "axis {i} t {t}");
                // The stored pattern within its interpolation error.
                assert!((hip.ss[i].eval(t).p - h).abs() < 2e-4, "axis {i} t {t}");
            }
            assert!((hip.ss[i].end().p - b[i].1).abs() < 1e-12);
        }
    }

    #[test]
    fn without_leg_mass_it_is_the_plain_pendulum() {
        let mut f = fixture(Generator::ParkGcipm, PhaseKind::Double);
        f.gait.leg_mass_share = 0.0;
        f.gait.zmp_inset_y = 0.0;
        f.gait.pendulum_height = f.gait.hip_height;
        let park = pattern(&f.frame());
        f.gait.generator = Generator::OhishiIpm;
        let ohishi = super::super::ohishi_ipm::pattern(&f.frame());
        for k in 0..=20 {
            let t = f.gait.single_support_duration * k as f64 / 20.0;
            for i in 0..2 {
                assert!((park.ss[i].eval(t).p - ohishi.ss[i].eval(t).p).abs() < 1e-12);
            }
        }
    }
}
