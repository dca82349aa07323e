//! The Polynomial Trajectory Algorithm of one single-support phase (paper Eq. 13-23), written
//! with the boundary conditions as the truth where the printed equations have typos:
//!
//! * Eq. 17 writes T_p and v_x2 where T_s and v_xhe are meant (the second hip-x segment ends at
//!   kT + T_s with velocity v_xhe, Eq. 16).
//! * Eq. 22 has an unbalanced parenthesis: its cubic coefficient is
//!   (2 (y_hs - y_he) + v_yhs T2) / T2^3, the Hermite segment to (y_he, 0) at T2.
//! * Eq. 23 uses (t - kT) where (t - kT - T2) is meant, and its divisor (T_s - T2) then makes it
//!   the Hermite segment from (y_he, 0) at T2 to (y_hs, 0) at T_s: y_h(T2) = y_he, y_h(T_s) = y_hs.
//!
//! Times are seconds from the phase's start (t - kT in the paper).

use super::hermite::Cubic;
use super::trajectory::{Axis, Traj3};
use crate::frames::{Odom, Point3};

/// Hip x boundary conditions (Eq. 16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HipX {
    pub x_hs: f64,
    pub v_xhs: f64,
    /// a0: acceleration at the start.
    pub a0: f64,
    /// x_h1: the intermediate point at T1.
    pub x_h1: f64,
    pub x_he: f64,
    pub v_xhe: f64,
}

/// Hip y boundary conditions (Eq. 22-23): out to y_he at T2 = Ts/2 and back to y_hs at Ts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HipY {
    pub y_hs: f64,
    pub v_yhs: f64,
    pub y_he: f64,
}

/// Hip z boundary conditions (Eq. 13-14).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HipZ {
    pub z_hs: f64,
    pub v_zhs: f64,
    pub z_he: f64,
    pub v_zhe: f64,
}

/// Swing foot: from `start` to `end` (Eq. 18-20, zero velocity at both ends) through the apex
/// height `z_fm` at Tm (Eq. 19, 21). The lateral coordinate, which the paper keeps fixed, moves
/// like x when the step has a lateral component. With an [`Approach`] the last part of the
/// descent is vertical and slow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swing {
    pub start: Point3<Odom>,
    pub end: Point3<Odom>,
    pub z_fm: f64,
    pub approach: Approach,
}

/// The end of the swing's descent, which the paper leaves to Eq. 21's Hermite segment alone.
/// That segment meets the ground quadratically (z - z_e ~ 3 h (1 - s)^2), so a sole that runs
/// delta lower than planned (servo sag the node's compensation does not cancel) touches while
/// the plan still descends at (2 / T) sqrt(3 h delta): the touchdown speed depends on an error
/// the node cannot see. With an approach the descent reaches `height` above the landing with
/// the horizontal motion finished and the downward speed `speed`, covers three quarters of
/// `height` at that speed and the last quarter at constant deceleration to rest at the landing
/// (still zero velocity at Ts, Eq. 18). A sole up to `height` lower than planned then touches
/// at `speed` or slower, whatever the error. It takes 1.25 height / speed of the single
/// support; x, y and the descent from the apex share the rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// Height above the landing where the approach begins [m]; 0: none (the paper's swing).
    pub height: f64,
    /// Downward speed over the approach [m/s].
    pub speed: f64,
}

impl Approach {
    /// No approach: Eq. 20-21 as printed.
    pub const NONE: Approach = Approach {
        height: 0.0,
        speed: 1.0,
    };

    /// Share of the approach's height covered at constant deceleration.
    const BRAKING_SHARE: f64 = 0.25;

    /// `height` at `speed`, but in at most half of the apex-to-landing time `descent`: the
    /// speed is raised where the approach would take longer (short single supports).
    pub fn fitted(height: f64, speed: f64, descent: f64) -> Approach {
        if height <= 0.0 || speed <= 0.0 || descent <= 0.0 {
            return Approach::NONE;
        }
        let slowest = (1.0 + Self::BRAKING_SHARE) * height / (0.5 * descent);
        Approach {
            height,
            speed: speed.max(slowest),
        }
    }

    /// Seconds the approach takes (0 without one).
    pub fn duration(&self) -> f64 {
        if self.height <= 0.0 {
            0.0
        } else {
            (1.0 + Self::BRAKING_SHARE) * self.height / self.speed
        }
    }

    /// The approach's z pieces after (z_e + height, -speed), ending at rest at `z_e`.
    fn pieces(&self, z_e: f64) -> [Cubic; 2] {
        let (h, v) = (self.height, self.speed);
        let brake = Self::BRAKING_SHARE * h;
        [
            Cubic::hermite(z_e + h, -v, z_e + brake, -v, (h - brake) / v),
            Cubic::hermite(z_e + brake, -v, z_e, 0.0, 2.0 * brake / v),
        ]
    }
}

/// Everything that fixes one single-support phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleSupportSpec {
    /// Ts.
    pub ts: f64,
    /// T1: time of the hip's intermediate point x_h1.
    pub t1: f64,
    /// Tm: time of the swing apex.
    pub tm: f64,
    pub hip_x: HipX,
    pub hip_y: HipY,
    pub hip_z: HipZ,
    pub swing: Swing,
}

/// Eq. 16-17: the cubic with initial position, velocity and acceleration a0 that reaches x_h1
/// at T1, then the Hermite segment from (x_h1, v_xh1) to (x_he, v_xhe) at Ts, so that the
/// velocity is continuous at T1.
pub fn hip_x(c: &HipX, ts: f64, t1: f64) -> Axis {
    let first = Cubic::with_initial_acceleration(c.x_hs, c.v_xhs, c.a0, c.x_h1, t1);
    let v_xh1 = first.end().v;
    Axis::new(first).then(Cubic::hermite(c.x_h1, v_xh1, c.x_he, c.v_xhe, ts - t1))
}

/// Eq. 22-23 (corrected): y_hs with v_yhs -> y_he at rest at T2 = Ts/2 -> y_hs at rest at Ts.
pub fn hip_y(c: &HipY, ts: f64) -> Axis {
    let t2 = 0.5 * ts;
    Axis::new(Cubic::hermite(c.y_hs, c.v_yhs, c.y_he, 0.0, t2)).then(Cubic::hermite(
        c.y_he,
        0.0,
        c.y_hs,
        0.0,
        ts - t2,
    ))
}

/// Eq. 13-15.
pub fn hip_z(c: &HipZ, ts: f64) -> Axis {
    Axis::new(Cubic::hermite(c.z_hs, c.v_zhs, c.z_he, c.v_zhe, ts))
}

/// Eq. 18-21: x (and y) by Eq. 20, z by Eq. 21 in two segments through the apex at Tm; with an
/// approach, x and y reach the landing when it begins and hold, and Eq. 21's second segment
/// ends at the approach's start with its speed.
pub fn swing(c: &Swing, ts: f64, tm: f64) -> Traj3 {
    let (s, e) = (c.start, c.end);
    let ta = c.approach.duration();
    let horizontal = |p: f64, q: f64| {
        let axis = Axis::new(Cubic::hermite(p, 0.0, q, 0.0, ts - ta));
        if ta > 0.0 {
            axis.then(Cubic::constant(q, ta))
        } else {
            axis
        }
    };
    let up = Axis::new(Cubic::hermite(s.z(), 0.0, c.z_fm, 0.0, tm));
    let z = if ta > 0.0 {
        let (h, v) = (c.approach.height, c.approach.speed);
        let [cruise, brake] = c.approach.pieces(e.z());
        up.then(Cubic::hermite(c.z_fm, 0.0, e.z() + h, -v, ts - tm - ta))
            .then(cruise)
            .then(brake)
    } else {
        up.then(Cubic::hermite(c.z_fm, 0.0, e.z(), 0.0, ts - tm))
    };
    Traj3::new(horizontal(s.x(), e.x()), horizontal(s.y(), e.y()), z)
}

/// The hip and swing-foot trajectories of one single-support phase.
pub fn single_support(spec: &SingleSupportSpec) -> (Traj3, Traj3) {
    let hip = Traj3::new(
        hip_x(&spec.hip_x, spec.ts, spec.t1),
        hip_y(&spec.hip_y, spec.ts),
        hip_z(&spec.hip_z, spec.ts),
    );
    (hip, swing(&spec.swing, spec.ts, spec.tm))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    fn spec() -> SingleSupportSpec {
        SingleSupportSpec {
            ts: 2.0,
            t1: 0.9,
            tm: 1.1,
            hip_x: HipX {
                x_hs: -0.012,
                v_xhs: 0.015,
                a0: 0.02,
                x_h1: 0.003,
                x_he: 0.018,
                v_xhe: 0.011,
            },
            hip_y: HipY {
                y_hs: 0.05,
                v_yhs: 0.02,
                y_he: 0.062,
            },
            hip_z: HipZ {
                z_hs: 0.215,
                v_zhs: 0.001,
                z_he: 0.225,
                v_zhe: -0.002,
            },
            swing: Swing {
                start: Point3::new(-0.1, -0.112, 0.0),
                end: Point3::new(0.1, -0.1, 0.01),
                z_fm: 0.04,
                approach: Approach::NONE,
            },
        }
    }

    #[test]
    fn eq16_hip_x_conditions() {
        let s = spec();
        let x = hip_x(&s.hip_x, s.ts, s.t1);
        let a = x.eval(0.0);
        assert!((a.p - s.hip_x.x_hs).abs() < EPS);
        assert!((a.v - s.hip_x.v_xhs).abs() < EPS);
        assert!((a.a - s.hip_x.a0).abs() < EPS);
        let before = x.eval(s.t1 - 1e-10);
        let after = x.eval(s.t1 + 1e-10);
        assert!((x.eval(s.t1).p - s.hip_x.x_h1).abs() < 1e-12);
        assert!(
            (before.v - after.v).abs() < 1e-8,
            "velocity continuous at T1"
        );
        let e = x.end();
        assert!((e.p - s.hip_x.x_he).abs() < EPS && (e.v - s.hip_x.v_xhe).abs() < EPS);
        assert!((x.duration() - s.ts).abs() < EPS);
    }

    #[test]
    fn eq13_14_hip_z_conditions() {
        let s = spec();
        let z = hip_z(&s.hip_z, s.ts);
        let (a, e) = (z.eval(0.0), z.end());
        assert!((a.p - s.hip_z.z_hs).abs() < EPS && (a.v - s.hip_z.v_zhs).abs() < EPS);
        assert!((e.p - s.hip_z.z_he).abs() < EPS && (e.v - s.hip_z.v_zhe).abs() < EPS);
    }

    #[test]
    fn eq22_23_hip_y_out_and_back() {
        let s = spec();
        let y = hip_y(&s.hip_y, s.ts);
        let t2 = s.ts / 2.0;
        let a = y.eval(0.0);
        assert!((a.p - s.hip_y.y_hs).abs() < EPS && (a.v - s.hip_y.v_yhs).abs() < EPS);
        let m = y.eval(t2);
        assert!(
            (m.p - s.hip_y.y_he).abs() < EPS && m.v.abs() < EPS,
            "y_h(T2) = y_he at rest"
        );
        let e = y.end();
        assert!(
            (e.p - s.hip_y.y_hs).abs() < EPS && e.v.abs() < EPS,
            "y_h(Ts) = y_hs at rest"
        );
    }

    #[test]
    fn eq18_21_swing_conditions() {
        let s = spec();
        let f = swing(&s.swing, s.ts, s.tm);
        let a = f.eval(0.0);
        let e = f.end();
        assert!((a.p - s.swing.start).coords.norm() < EPS);
        assert!((e.p - s.swing.end).coords.norm() < EPS);
        assert!(
            a.v.coords.norm() < EPS && e.v.coords.norm() < EPS,
            "zero velocity at lift-off and touchdown"
        );
        let apex = f.eval(s.tm);
        assert!((apex.p.z() - s.swing.z_fm).abs() < EPS && apex.v.z().abs() < EPS);
        // Eq. 20 in closed form.
        let (xs, xe) = (s.swing.start.x(), s.swing.end.x());
        for i in 0..=20 {
            let t = s.ts * i as f64 / 20.0;
            let eq20 =
                xs + 3.0 * (xe - xs) * (t / s.ts).powi(2) - 2.0 * (xe - xs) * (t / s.ts).powi(3);
            assert!((f.eval(t).p.x() - eq20).abs() < 1e-12);
        }
    }

    #[test]
    fn eq15_closed_form() {
        let s = spec();
        let z = hip_z(&s.hip_z, s.ts);
        let HipZ {
            z_hs,
            v_zhs,
            z_he,
            v_zhe,
        } = s.hip_z;
        let ts = s.ts;
        for i in 0..=20 {
            let t = ts * i as f64 / 20.0;
            let eq15 = z_hs
                + v_zhs * t
                + (3.0 * (z_he - z_hs) - 2.0 * v_zhs * ts - v_zhe * ts) / ts.powi(2) * t * t
                + (2.0 * (z_hs - z_he) + (v_zhs + v_zhe) * ts) / ts.powi(3) * t.powi(3);
            assert!((z.eval(t).p - eq15).abs() < 1e-12);
        }
    }

    fn with_approach() -> (SingleSupportSpec, Approach) {
        let mut s = spec();
        let approach = Approach::fitted(0.004, 0.01, s.ts - s.tm);
        s.swing.approach = approach;
        (s, approach)
    }

    #[test]
    fn approach_keeps_eq18_boundary_conditions_and_is_c1() {
        let (s, a) = with_approach();
        let f = swing(&s.swing, s.ts, s.tm);
        let (start, end) = (f.eval(0.0), f.end());
        assert!((start.p - s.swing.start).coords.norm() < EPS);
        assert!((end.p - s.swing.end).coords.norm() < EPS);
        assert!(start.v.coords.norm() < EPS && end.v.coords.norm() < EPS);
        let apex = f.eval(s.tm);
        assert!((apex.p.z() - s.swing.z_fm).abs() < EPS && apex.v.z().abs() < EPS);
        for axis in &f.axes {
            assert!((axis.duration() - s.ts).abs() < 1e-12);
            let mut prev: Option<(f64, &Cubic)> = None;
            for (t0, c) in axis.pieces() {
                if let Some((p0, pc)) = prev {
                    let (e, b) = (pc.end(), c.eval(0.0));
                    assert!((p0 + pc.duration() - t0).abs() < 1e-12);
                    assert!((e.p - b.p).abs() < 1e-12 && (e.v - b.v).abs() < 1e-12);
                }
                prev = Some((t0, c));
            }
        }
        // The horizontal motion is over when the approach begins.
        let ta = a.duration();
        let begin = f.eval(s.ts - ta);
        assert!((begin.p.x() - s.swing.end.x()).abs() < EPS);
        assert!((begin.p.y() - s.swing.end.y()).abs() < EPS);
        assert!((begin.p.z() - (s.swing.end.z() + a.height)).abs() < EPS);
        assert!((begin.v.z() + a.speed).abs() < EPS);
        for i in 0..=50 {
            let m = f.eval(s.ts - ta + ta * i as f64 / 50.0);
            assert!(m.v.x().abs() < EPS && m.v.y().abs() < EPS);
        }
    }

    #[test]
    fn approach_bounds_the_speed_at_any_height_error_within_it() {
        // A sole delta lower than planned touches where the plan is delta above the landing:
        // with the approach its descent speed there is at most the approach speed for every
        // delta up to the approach height; without it, (2 / T) sqrt(3 h delta).
        let (s, a) = with_approach();
        let with = swing(&s.swing, s.ts, s.tm);
        let mut plain = s;
        plain.swing.approach = Approach::NONE;
        let without = swing(&plain.swing, s.ts, s.tm);
        let speed_at = |f: &Traj3, delta: f64| {
            let n = 200_000;
            (0..=n)
                .map(|i| f.eval(s.tm + (s.ts - s.tm) * i as f64 / n as f64))
                .find(|m| m.p.z() <= s.swing.end.z() + delta)
                .map(|m| -m.v.z())
                .unwrap_or(0.0)
        };
        for k in 1..=40 {
            let delta = a.height * k as f64 / 40.0;
            let v = speed_at(&with, delta);
            assert!(v <= a.speed + 1e-9, "delta {delta}: {v} m/s");
        }
        // Without it the same 4 mm error meets the ground at several times the speed.
        assert!(speed_at(&without, a.height) > 3.0 * a.speed);
    }

    #[test]
    fn approach_is_sped_up_to_fit_half_the_descent() {
        let a = Approach::fitted(0.004, 0.01, 1.0);
        assert!((a.duration() - 0.5).abs() < 1e-12 && (a.speed - 0.01).abs() < 1e-15);
        let short = Approach::fitted(0.004, 0.01, 0.5);
        assert!((short.duration() - 0.25).abs() < 1e-12 && (short.speed - 0.02).abs() < 1e-12);
        assert_eq!(Approach::fitted(0.0, 0.01, 1.0), Approach::NONE);
        assert_eq!(Approach::NONE.duration(), 0.0);
    }
}
