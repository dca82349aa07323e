//! `kajita_preview`: preview control of the ZMP on the cart-table model, Kajita et al. 2003 (the
//! paper's [17]). The centre of mass c (of the shared mass model, [`super::generator`]) moves at
//! the constant height z_c; with the jerk u as input, sampled every DT:
//!
//! x_{k+1} = A x_k + B u_k,  x = (c, c', c''),  p_k = C x_k = c - (z_c / g) c''
//!
//! A = [[1, DT, DT^2/2], [0, 1, DT], [0, 0, 1]], B = (DT^3/6, DT^2/2, DT), C = (1, 0, -z_c/g).
//! The controller minimises sum Q (p_k - p_ref,k)^2 + R u_k^2 (Q = 1, R = 1e-6 as in the source):
//! with P the solution of the discrete algebraic Riccati equation
//! P = A'PA + C'QC - A'PB (R + B'PB)^-1 B'PA,
//!
//! u_k = -K x_k + sum_{j=1..N} f_j p_ref,k+j,  K = (R + B'PB)^-1 B'PA,
//! f_j = (R + B'PB)^-1 B' (A - BK)'^(j-1) C'Q,  N = preview_horizon / DT.
//!
//! The choices the source leaves open: the reference ZMP is `zmp_inset_y` inside the stance
//! sole's centre (towards the other foot: with the legs' mass a reference at the centre carries
//! the hip beyond the stance foot's reach) in single support and moves along a straight line
//! from one sole to the next over the double support (from the middle of both soles at the
//! first weight shift); the steps after this one are assumed to
//! follow the same command (the planner plans one step at a time; a stop is the shared Hermite
//! to rest); the version without the integrator of the error (the controller restarts from the
//! planned state at every step); z_c: `pendulum_height`, by default the mass model's (1 - mu)
//! of the hip height. The controller plans the double and the single support; the hip follows
//! from the centre of mass through the mass model, with the swing foot where it is planned.

use super::footstep::{footstep, StepCommand};
use super::generator::{
    com_of, hip_of, knot, pendulum_height, sampled_axis, HipPattern, StepFrame, G, KNOTS,
};
use crate::config::GaitParams;
use nalgebra::{Matrix3, RowVector3, Vector3};

/// Sampling period of the controller [s].
pub const DT: f64 = 0.01;
/// Weight of the ZMP error and of the jerk.
pub const Q: f64 = 1.0;
pub const R: f64 = 1e-6;
/// Longest preview (the horizon's upper bound of 4 s).
pub const MAX_PREVIEW: usize = 400;
/// Segments of the reference ZMP kept (this step and those it looks ahead to).
const MAX_SEGMENTS: usize = 48;

/// The controller's gains for one cart height and horizon.
#[derive(Clone, Debug)]
pub struct Preview {
    pub a: Matrix3<f64>,
    pub b: Vector3<f64>,
    pub k: RowVector3<f64>,
    pub f: [f64; MAX_PREVIEW],
    pub n: usize,
}

/// The solution of the discrete algebraic Riccati equation for (A, B, C'QC, R), by iterating
/// the Riccati difference equation to its fixed point.
pub fn riccati(a: &Matrix3<f64>, b: &Vector3<f64>, qx: &Matrix3<f64>) -> Matrix3<f64> {
    let mut p = *qx;
    for _ in 0..100_000 {
        let s = R + (b.transpose() * p * b)[0];
        let pb = p * b;
        let next = a.transpose() * p * a + qx - a.transpose() * pb * (pb.transpose() * a) / s;
        let done = (next - p).abs().max() <= 1e-12 * p.abs().max();
        p = next;
        if done {
            break;
        }
    }
    p
}

/// The cart-table output row C for cart height `zc`.
pub fn output_row(zc: f64) -> RowVector3<f64> {
    RowVector3::new(1.0, 0.0, -zc / G)
}

impl Preview {
    pub fn new(zc: f64, horizon: f64) -> Preview {
        let a = Matrix3::new(1.0, DT, 0.5 * DT * DT, 0.0, 1.0, DT, 0.0, 0.0, 1.0);
        let b = Vector3::new(DT * DT * DT / 6.0, 0.5 * DT * DT, DT);
        let c = output_row(zc);
        let qx = c.transpose() * Q * c;
        let p = riccati(&a, &b, &qx);
        let s = R + (b.transpose() * p * b)[0];
        let k = (b.transpose() * p * a) / s;
        let ac = a - b * k;
        let n = ((horizon / DT).round() as usize).clamp(1, MAX_PREVIEW);
        let mut f = [0.0; MAX_PREVIEW];
        let mut v = c.transpose() * Q;
        for fj in f.iter_mut().take(n) {
            *fj = (b.transpose() * v)[0] / s;
            v = ac.transpose() * v;
        }
        Preview { a, b, k, f, n }
    }

    /// The jerk at state `x` with the reference `pref(j)` j samples ahead (j = 1..N).
    pub fn input(&self, x: &Vector3<f64>, mut pref: impl FnMut(usize) -> f64) -> f64 {
        let mut u = -(self.k * x)[0];
        for j in 1..=self.n {
            u += self.f[j - 1] * pref(j);
        }
        u
    }

    /// One sample on: the state after DT with jerk `u`.
    pub fn step(&self, x: &Vector3<f64>, u: f64) -> Vector3<f64> {
        self.a * x + self.b * u
    }
}

/// Position and velocity `tau` into a sample that starts at `x` with jerk `u`.
fn within(x: &Vector3<f64>, u: f64, tau: f64) -> (f64, f64) {
    (
        x[0] + x[1] * tau + 0.5 * x[2] * tau * tau + u * tau * tau * tau / 6.0,
        x[1] + x[2] * tau + 0.5 * u * tau * tau,
    )
}

/// The reference ZMP: straight segments (t0, t1, from, to), then held at the last `to`.
#[derive(Clone, Copy, Debug)]
pub struct ZmpReference {
    segs: [(f64, f64, [f64; 2], [f64; 2]); MAX_SEGMENTS],
    n: usize,
}

impl ZmpReference {
    pub fn new() -> ZmpReference {
        ZmpReference {
            segs: [(0.0, 0.0, [0.0; 2], [0.0; 2]); MAX_SEGMENTS],
            n: 0,
        }
    }

    /// Appends a segment of `duration` from the end of the last (or `from`) to `to`.
    pub fn push(&mut self, duration: f64, from: [f64; 2], to: [f64; 2]) {
        if self.n >= MAX_SEGMENTS {
            return;
        }
        let t0 = self.end_time();
        self.segs[self.n] = (t0, t0 + duration, from, to);
        self.n += 1;
    }

    pub fn end_time(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.segs[self.n - 1].1
        }
    }

    /// The reference at `t`, axis `i`.
    pub fn at(&self, t: f64, i: usize) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let j = self.segs[..self.n].partition_point(|s| s.1 <= t);
        if j >= self.n {
            return self.segs[self.n - 1].3[i];
        }
        let (t0, t1, a, b) = self.segs[j];
        let u = if t1 > t0 {
            ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        a[i] + u * (b[i] - a[i])
    }
}

impl Default for ZmpReference {
    fn default() -> Self {
        Self::new()
    }
}

/// The reference ZMP of a step and the steps after it with the same command, far enough to
/// preview the whole step.
pub fn reference(frame: &StepFrame, horizon: f64) -> ZmpReference {
    let g: &GaitParams = frame.gait;
    let xy = |p: crate::frames::Point3<crate::frames::Odom>| [p.x(), p.y()];
    let mut r = ZmpReference::new();
    let mut foot = frame.stance;
    let mut side = frame.start.stance;
    let previous = match frame.start.kind {
        super::trajectory::PhaseKind::Start => frame.previous_support(),
        _ => frame.inset(frame.previous_support(), side.other()),
    };
    let here = frame.inset(foot, side);
    r.push(frame.ds_duration, xy(previous), xy(here));
    r.push(frame.ts, xy(here), xy(here));
    let cmd = StepCommand {
        length: frame.length,
        lateral: frame.lateral,
    };
    let mut next = frame.landing;
    while r.end_time() < frame.ds_duration + frame.ts + horizon + DT && r.n + 2 <= MAX_SEGMENTS {
        let (a, b) = (frame.inset(foot, side), frame.inset(next, side.other()));
        r.push(g.double_support_duration, xy(a), xy(b));
        r.push(g.single_support_duration, xy(b), xy(b));
        foot = next;
        side = side.other();
        next = footstep(side, foot, frame.separation, cmd);
    }
    r
}

/// The cart height: `pendulum_height`, by default the mass model's centre of mass height.
pub fn cart_height(g: &GaitParams) -> f64 {
    pendulum_height(g, (1.0 - g.leg_mass_share) * g.hip_height)
}

pub fn pattern(frame: &StepFrame) -> HipPattern {
    let g = frame.gait;
    let mu = g.leg_mass_share;
    let ctl = Preview::new(cart_height(g), g.preview_horizon);
    let zref = reference(frame, g.preview_horizon);
    let (ds, ts) = (frame.ds_duration, frame.ts);
    let start = frame.start;
    let feet0 = [start.feet[0].eval(0.0), start.feet[1].eval(0.0)];
    let h0 = &start.hip;
    // Knot states of the centre of mass (position, velocity), double then single support.
    let mut ds_knots = [(0.0, 0.0); KNOTS + 1];
    let mut ss_knots = [(0.0, 0.0); KNOTS + 1];
    let mut axes = [[(0.0, 0.0); KNOTS + 1]; 4];
    for i in 0..2 {
        let (fl, fr) = (feet0[0], feet0[1]);
        let mut x = Vector3::new(
            com_of(mu, h0.p.coords[i], fl.p.coords[i], fr.p.coords[i]),
            com_of(mu, h0.v.coords[i], fl.v.coords[i], fr.v.coords[i]),
            com_of(mu, h0.a.coords[i], fl.a.coords[i], fr.a.coords[i]),
        );
        let total = ds + ts;
        let samples = (total / DT).ceil() as usize;
        let (mut kd, mut ks) = (0, 0);
        for k in 0..=samples {
            let t = k as f64 * DT;
            let u = ctl.input(&x, |j| zref.at(t + j as f64 * DT, i));
            while kd <= KNOTS && knot(kd, KNOTS, ds) < t + DT {
                ds_knots[kd] = within(&x, u, knot(kd, KNOTS, ds) - t);
                kd += 1;
            }
            while ks <= KNOTS && ds + knot(ks, KNOTS, ts) < t + DT {
                ss_knots[ks] = within(&x, u, ds + knot(ks, KNOTS, ts) - t);
                ks += 1;
            }
            x = ctl.step(&x, u);
        }
        axes[i] = ds_knots;
        axes[2 + i] = ss_knots;
    }
    let stance = start.stance.index();
    let hip = |c: (f64, f64), feet: [crate::frames::Motion; 2], i: usize| {
        (
            hip_of(mu, c.0, feet[0].p.coords[i], feet[1].p.coords[i]),
            hip_of(mu, c.1, feet[0].v.coords[i], feet[1].v.coords[i]),
        )
    };
    let ds_feet = |t: f64| [start.feet[0].eval(t), start.feet[1].eval(t)];
    let ss_feet = |t: f64| {
        let mut f = [frame.swing.eval(t); 2];
        f[stance] = crate::frames::Motion::at_rest(frame.stance);
        f
    };
    let mk = |knots: &[(f64, f64); KNOTS + 1], duration: f64, i: usize, ss: bool| {
        let mut j = 0;
        sampled_axis(duration, |t| {
            let c = knots[j.min(KNOTS)];
            j += 1;
            let feet = if ss { ss_feet(t) } else { ds_feet(t) };
            hip(c, feet, i)
        })
    };
    HipPattern {
        ds: [mk(&axes[0], ds, 0, false), mk(&axes[1], ds, 1, false)],
        ss: [mk(&axes[2], ts, 0, true), mk(&axes[3], ts, 1, true)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn riccati_solution_satisfies_its_equation() {
        let c = Preview::new(0.12, 1.6);
        let (a, b) = (c.a, c.b);
        let qx = output_row(0.12).transpose() * Q * output_row(0.12);
        let p = riccati(&a, &b, &qx);
        let s = R + (b.transpose() * p * b)[0];
        let rhs = a.transpose() * p * a + qx - a.transpose() * p * b * (b.transpose() * p * a) / s;
        assert!((rhs - p).abs().max() < 1e-9 * p.abs().max());
        // The closed loop is stable.
        let ac = a - b * c.k;
        let mut x = Vector3::new(1.0, 0.0, 0.0);
        for _ in 0..2000 {
            x = ac * x;
        }
        assert!(x.norm() < 1e-6);
    }

    /// Runs the controller on the cart-table model against a reference of steps between two
    /// feet (the stance foot over 2 s, a 1 s move between them) and returns the largest ZMP
    /// error p = c - z_c c'' / g over the single supports and over everything.
    fn tracking(zc: f64) -> (f64, f64) {
        let ctl = Preview::new(zc, 1.6);
        let mut r = ZmpReference::new();
        let feet = [
            [0.0, 0.05],
            [0.1, -0.05],
            [0.2, 0.05],
            [0.3, -0.05],
            [0.4, 0.05],
        ];
        r.push(1.0, [0.0, 0.0], feet[0]);
        r.push(2.0, feet[0], feet[0]);
        for w in feet.windows(2) {
            r.push(1.0, w[0], w[1]);
            r.push(2.0, w[1], w[1]);
        }
        let (mut worst_ss, mut worst) = (0.0_f64, 0.0_f64);
        for i in 0..2 {
            let mut x = Vector3::zeros();
            for k in 0..1200 {
                let t = k as f64 * DT;
                let u = ctl.input(&x, |j| r.at(t + j as f64 * DT, i));
                x = ctl.step(&x, u);
                let t = t + DT;
                let zmp = x[0] - zc / G * x[2];
                let e = (zmp - r.at(t, i)).abs();
                if t > 1.0 {
                    // After the first ramp, which starts at once from rest: nothing could be
                    // previewed before it.
                    worst = worst.max(e);
                }
                let phase = (t % 3.0 + 3.0) % 3.0;
                if (1.2..2.8).contains(&phase) {
                    worst_ss = worst_ss.max(e);
                }
            }
        }
        (worst_ss, worst)
    }

    #[test]
    fn tracks_its_reference_zmp_on_the_cart_table() {
        // The stated error: within 1 mm over the single supports (away from the 0.2 s after a
        // double support ends), within 5 mm everywhere after the first ramp (the reference's
        // corners, where the double-support ramps begin and end), for cart heights around the
        // bundled robot's.
        for zc in [0.12, 0.2, 0.5] {
            let (ss, all) = tracking(zc);
            assert!(ss < 1e-3 && all < 5e-3, "z_c {zc}: {ss} m, {all} m");
        }
    }
}
