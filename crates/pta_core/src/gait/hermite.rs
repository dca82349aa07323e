//! Cubic segments in physical time: the Hermite spline of the paper's Eq. 8-12, and the cubic
//! with a given initial acceleration that Eq. 16-17 use for the hip's first segment.
//!
//! Eq. 11 gives the coefficients for the unit parameter u in [0, 1]; with t = u T and the
//! velocities in m/s the same curve is
//!
//! p(t) = p0 + v0 t + (3 (p1 - p0) - (2 v0 + v1) T) t^2 / T^2 + (2 (p0 - p1) + (v0 + v1) T) t^3 / T^3
//!
//! which is Eq. 15's form. (Eq. 12 as printed subtracts the v_e term; expanding Eq. 11 gives
//! +v_e (u^3 - u^2). The boundary conditions of Eq. 8 are what the tests check.)

/// Position, velocity and acceleration of one coordinate at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    pub p: f64,
    pub v: f64,
    pub a: f64,
}

impl Sample {
    pub const fn at_rest(p: f64) -> Sample {
        Sample { p, v: 0.0, a: 0.0 }
    }
}

/// A cubic polynomial p(t) = c0 + c1 t + c2 t^2 + c3 t^3 on [0, duration].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    c: [f64; 4],
    duration: f64,
}

impl Cubic {
    /// The Hermite segment from (p0, v0) at t = 0 to (p1, v1) at t = duration (Eq. 8-12, 15).
    /// `duration` must be positive.
    pub fn hermite(p0: f64, v0: f64, p1: f64, v1: f64, duration: f64) -> Cubic {
        debug_assert!(duration > 0.0, "Hermite segment of duration {duration}");
        let t = duration;
        let d = p1 - p0;
        Cubic {
            c: [
                p0,
                v0,
                (3.0 * d - (2.0 * v0 + v1) * t) / (t * t),
                (-2.0 * d + (v0 + v1) * t) / (t * t * t),
            ],
            duration,
        }
    }

    /// The cubic from (p0, v0, a0) at t = 0 that reaches p1 at t = duration (Eq. 16-17, first
    /// segment of the hip's x trajectory). Its end velocity follows from these conditions.
    pub fn with_initial_acceleration(p0: f64, v0: f64, a0: f64, p1: f64, duration: f64) -> Cubic {
        debug_assert!(duration > 0.0, "cubic segment of duration {duration}");
        let t = duration;
        Cubic {
            c: [
                p0,
                v0,
                0.5 * a0,
                (p1 - p0 - v0 * t - 0.5 * a0 * t * t) / (t * t * t),
            ],
            duration,
        }
    }

    /// A segment that stays at `p`.
    pub fn constant(p: f64, duration: f64) -> Cubic {
        Cubic {
            c: [p, 0.0, 0.0, 0.0],
            duration,
        }
    }

    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Position, velocity and acceleration at `t` (seconds from the segment's start). The
    /// polynomial is evaluated as it is; callers keep `t` inside [0, duration].
    #[inline]
    pub fn eval(&self, t: f64) -> Sample {
        let [c0, c1, c2, c3] = self.c;
        Sample {
            p: c0 + t * (c1 + t * (c2 + t * c3)),
            v: c1 + t * (2.0 * c2 + t * 3.0 * c3),
            a: 2.0 * c2 + 6.0 * c3 * t,
        }
    }

    /// The state at the segment's end (for an endless constant: its value, at rest).
    pub fn end(&self) -> Sample {
        if self.duration.is_finite() {
            self.eval(self.duration)
        } else {
            Sample::at_rest(self.c[0])
        }
    }

    /// The largest |velocity| on the segment (at an end or where the acceleration is zero).
    pub fn max_speed(&self) -> f64 {
        let mut m = self.eval(0.0).v.abs().max(self.end().v.abs());
        let [_, _, c2, c3] = self.c;
        if c3 != 0.0 {
            let t = -c2 / (3.0 * c3);
            if t > 0.0 && t < self.duration {
                m = m.max(self.eval(t).v.abs());
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn hermite_meets_eq8_boundary_conditions() {
        let c = Cubic::hermite(0.3, -0.2, 1.1, 0.7, 2.5);
        let s = c.eval(0.0);
        let e = c.eval(2.5);
        assert!(close(s.p, 0.3) && close(s.v, -0.2));
        assert!(close(e.p, 1.1) && close(e.v, 0.7));
    }

    #[test]
    fn hermite_matches_eq11_basis_in_unit_parameter() {
        // P(u) = Ps(2u^3-3u^2+1) + Pe(-2u^3+3u^2) + vs(u^3-2u^2+u) + ve(u^3-u^2), with the
        // velocities scaled by T when the parameter is u = t / T.
        let (ps, pe, vs, ve, t) = (0.1, -0.4, 0.3, -0.05, 1.7);
        let c = Cubic::hermite(ps, vs, pe, ve, t);
        for i in 0..=10 {
            let u = i as f64 / 10.0;
            let basis = ps * (2.0 * u.powi(3) - 3.0 * u * u + 1.0)
                + pe * (-2.0 * u.powi(3) + 3.0 * u * u)
                + vs * t * (u.powi(3) - 2.0 * u * u + u)
                + ve * t * (u.powi(3) - u * u);
            assert!(close(c.eval(u * t).p, basis), "u={u}");
        }
    }

    #[test]
    fn derivatives_are_consistent() {
        let c = Cubic::with_initial_acceleration(0.0, 0.02, 0.3, 0.05, 1.0);
        let h = 1e-6;
        for i in 1..10 {
            let t = i as f64 * 0.1;
            let fd_v = (c.eval(t + h).p - c.eval(t - h).p) / (2.0 * h);
            let fd_a = (c.eval(t + h).v - c.eval(t - h).v) / (2.0 * h);
            assert!((fd_v - c.eval(t).v).abs() < 1e-8);
            assert!((fd_a - c.eval(t).a).abs() < 1e-6);
        }
        let s = c.eval(0.0);
        assert!(close(s.a, 0.3) && close(s.v, 0.02) && close(c.end().p, 0.05));
    }

    #[test]
    fn max_speed_finds_interior_peak() {
        let c = Cubic::hermite(0.0, 0.0, 0.2, 0.0, 2.0);
        // Peak at mid-segment: 1.5 * distance / duration.
        assert!(close(c.max_speed(), 1.5 * 0.2 / 2.0));
    }
}
