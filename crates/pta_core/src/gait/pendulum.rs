//! The linear inverted pendulum's two-point boundary value problem, shared by `ohishi_ipm` and
//! `park_gcipm`: c'' = W^2 (c - q(t)) on [0, T] with c(0) = c0 and c(T) = c1, where q is
//! piecewise cubic (a constant pivot for the plain pendulum; pivot and swing leg for the
//! gravity-compensated one).
//!
//! On a piece of length L where q is one cubic, a particular solution is c_p = q + q'' / W^2
//! (q'''' = 0), and c - c_p solves the homogeneous equation:
//!
//! c(s) = c_p(s) + (c_j - c_p(0)) sinh(W (L - s)) / sinh(W L) + (c_{j+1} - c_p(L)) sinh(W s) / sinh(W L)
//!
//! which meets the knot values c_j, c_{j+1} exactly. Continuity of c' at the interior knots is a
//! tridiagonal system in those values, diagonally dominant (coth > csch), solved directly. The
//! hyperbolic ratios are evaluated through exponentials of non-positive arguments, so a long
//! phase (W T of hundreds) neither overflows nor loses the solution to cancellation.

use super::hermite::Cubic;
use super::trajectory::{Axis, MAX_PIECES};

/// A solved boundary value problem.
#[derive(Clone, Copy, Debug)]
pub struct PendulumBvp {
    omega: f64,
    pieces: [(f64, Cubic); MAX_PIECES],
    n: usize,
    /// c at the piece boundaries (n + 1 values).
    knots: [f64; MAX_PIECES + 1],
}

/// sinh(W a) / sinh(W l) for 0 <= a <= l.
fn sinh_ratio(w: f64, a: f64, l: f64) -> f64 {
    let (x, y) = (w * a, w * l);
    if y < 1e-9 {
        return if l > 0.0 { a / l } else { 0.0 };
    }
    (x - y).exp() * (-(-2.0 * x).exp_m1()) / (-(-2.0 * y).exp_m1())
}

/// cosh(W a) / sinh(W l) for 0 <= a <= l.
fn cosh_ratio(w: f64, a: f64, l: f64) -> f64 {
    let (x, y) = (w * a, w * l);
    (x - y).exp() * (1.0 + (-2.0 * x).exp()) / (-(-2.0 * y).exp_m1())
}

/// Particular solution q + q'' / W^2 and its rate q' + q''' / W^2 at `s` into `q`.
fn particular(w: f64, q: &Cubic, s: f64) -> (f64, f64) {
    let a = q.eval(s);
    let l = q.duration();
    let jerk = if l > 0.0 {
        (q.eval(l).a - q.eval(0.0).a) / l
    } else {
        0.0
    };
    let w2 = w * w;
    (a.p + a.a / w2, a.v + jerk / w2)
}

impl PendulumBvp {
    /// Solves c'' = omega^2 (c - q) over q's duration (its finite pieces) from c0 to c1.
    pub fn solve(omega: f64, q: &Axis, c0: f64, c1: f64) -> PendulumBvp {
        let mut pieces = [(0.0, Cubic::constant(0.0, 0.0)); MAX_PIECES];
        let mut n = 0;
        for (t0, c) in q.pieces() {
            if c.duration() > 0.0 && c.duration().is_finite() && n < MAX_PIECES {
                pieces[n] = (t0, *c);
                n += 1;
            }
        }
        let mut knots = [0.0; MAX_PIECES + 1];
        knots[0] = c0;
        knots[n] = c1;
        // Tridiagonal system for knots 1..n-1 (Thomas algorithm).
        let w = omega;
        let mut sub = [0.0; MAX_PIECES + 1];
        let mut diag = [0.0; MAX_PIECES + 1];
        let mut sup = [0.0; MAX_PIECES + 1];
        let mut rhs = [0.0; MAX_PIECES + 1];
        for j in 1..n {
            let (ql, qr) = (&pieces[j - 1].1, &pieces[j].1);
            let (ll, lr) = (ql.duration(), qr.duration());
            let (csch_l, coth_l) = (cosh_ratio(w, 0.0, ll), cosh_ratio(w, ll, ll));
            let (csch_r, coth_r) = (cosh_ratio(w, 0.0, lr), cosh_ratio(w, lr, lr));
            let (pl0, _) = particular(w, ql, 0.0);
            let (pl1, dl1) = particular(w, ql, ll);
            let (pr0, dr0) = particular(w, qr, 0.0);
            let (pr1, _) = particular(w, qr, lr);
            sub[j] = -csch_l;
            diag[j] = coth_l + coth_r;
            sup[j] = -csch_r;
            rhs[j] = (dr0 - dl1) / w - csch_l * pl0 + coth_l * pl1 + coth_r * pr0 - csch_r * pr1;
        }
        if n > 1 {
            rhs[1] -= sub[1] * c0;
            rhs[n - 1] -= sup[n - 1] * c1;
            for j in 2..n {
                let m = sub[j] / diag[j - 1];
                diag[j] -= m * sup[j - 1];
                rhs[j] -= m * rhs[j - 1];
            }
            knots[n - 1] = rhs[n - 1] / diag[n - 1];
            for j in (1..n - 1).rev() {
                knots[j] = (rhs[j] - sup[j] * knots[j + 1]) / diag[j];
            }
        }
        PendulumBvp {
            omega,
            pieces,
            n,
            knots,
        }
    }

    /// Duration of the problem.
    #[cfg(test)]
    pub fn duration(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let (t0, c) = self.pieces[self.n - 1];
        t0 + c.duration()
    }

    /// Position and velocity at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        if self.n == 0 {
            return (self.knots[0], 0.0);
        }
        let mut j = self.n - 1;
        while j > 0 && t < self.pieces[j].0 {
            j -= 1;
        }
        let (t0, q) = &self.pieces[j];
        let l = q.duration();
        let s = (t - t0).clamp(0.0, l);
        let w = self.omega;
        let (p0, _) = particular(w, q, 0.0);
        let (p1, _) = particular(w, q, l);
        let (ps, dps) = particular(w, q, s);
        let e0 = self.knots[j] - p0;
        let e1 = self.knots[j + 1] - p1;
        let c = ps + e0 * sinh_ratio(w, l - s, l) + e1 * sinh_ratio(w, s, l);
        let v = dps + w * (-e0 * cosh_ratio(w, l - s, l) + e1 * cosh_ratio(w, s, l));
        (c, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 of c'' = w^2 (c - q(t)) from (c0, v0).
    fn rk4(w: f64, q: &Axis, c0: f64, v0: f64, t: f64, n: usize) -> (f64, f64) {
        let f = |t: f64, c: f64, v: f64| (v, w * w * (c - q.eval(t).p));
        let h = t / n as f64;
        let (mut c, mut v) = (c0, v0);
        for i in 0..n {
            let s = i as f64 * h;
            let k1 = f(s, c, v);
            let k2 = f(s + 0.5 * h, c + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
            let k3 = f(s + 0.5 * h, c + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
            let k4 = f(s + h, c + h * k3.0, v + h * k3.1);
            c += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        (c, v)
    }

    #[test]
    fn matches_rk4_with_piecewise_cubic_forcing() {
        let w = 4.0;
        let q = Axis::new(Cubic::hermite(0.0, 0.0, 0.05, 0.1, 0.4))
            .then(Cubic::hermite(0.05, 0.1, 0.08, 0.0, 0.5))
            .then(Cubic::constant(0.08, 0.3));
        let bvp = PendulumBvp::solve(w, &q, -0.02, 0.1);
        assert!((bvp.duration() - 1.2).abs() < 1e-12);
        let (c0, v0) = bvp.eval(0.0);
        assert!((c0 + 0.02).abs() < 1e-12);
        assert!((bvp.eval(1.2).0 - 0.1).abs() < 1e-12);
        for k in 1..=12 {
            let t = 0.1 * k as f64;
            let (c, v) = bvp.eval(t);
            let (rc, rv) = rk4(w, &q, c0, v0, t, 4000);
            assert!(
                (c - rc).abs() < 1e-9 && (v - rv).abs() < 1e-8,
                "t {t}: {c} vs {rc}"
            );
        }
    }

    #[test]
    fn long_phases_stay_finite() {
        let q = Axis::new(Cubic::constant(0.0, 20.0));
        let bvp = PendulumBvp::solve(20.0, &q, -0.01, 0.01);
        for k in 0..=200 {
            let (c, v) = bvp.eval(0.1 * k as f64);
            assert!(c.is_finite() && v.is_finite() && c.abs() <= 0.01 + 1e-15);
        }
    }
}
