//! The pelvis's attitude from an optional IMU (orientation and gyro rate of the base link):
//! how far it is tilted from upright, which way and how fast. Fall prediction and push
//! recognition read it; the walk itself does not need it.

use crate::frames::{Odom, Vector2};

/// Why an IMU sample was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ImuReject {
    #[error("a value is not finite")]
    NotFinite,
    #[error("the orientation quaternion is not of unit length (|q| off 1 by more than 0.1)")]
    NotUnit,
}

/// The latest accepted sample, reduced to what fall prediction needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrunkSample {
    /// When it arrived (the walker's time base).
    pub at: f64,
    /// The pelvis's up axis in the world, projected on the ground plane: its length is the
    /// sine of the tilt, its direction the way the pelvis leans (odom's x, y axes up to the
    /// yaw, which the IMU's heading does not give; only lengths are used).
    pub lean: Vector2<Odom>,
    /// The pelvis's up axis's vertical component: cos(tilt) (negative: beyond horizontal).
    pub up_z: f64,
    /// The rate of `lean` [1/s], from the gyro.
    pub lean_rate: Vector2<Odom>,
    /// The pelvis's forward (x) axis projected on the ground plane, of unit length, in the
    /// same axes as `lean` (+x where the pelvis points straight down or up).
    pub heading: Vector2<Odom>,
}

impl TrunkSample {
    /// From the base link's orientation `q` = (x, y, z, w) in a world frame with z up and
    /// its angular velocity `w` in the base link's frame [rad/s].
    pub fn new(at: f64, q: [f64; 4], w: [f64; 3]) -> Result<TrunkSample, ImuReject> {
        if !q.iter().chain(w.iter()).all(|v| v.is_finite()) {
            return Err(ImuReject::NotFinite);
        }
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (n - 1.0).abs() > 0.1 {
            return Err(ImuReject::NotUnit);
        }
        let [x, y, z, s] = q.map(|v| v / n);
        // Rotation matrix R (body -> world); the body's up axis is R's third column.
        let up = [
            2.0 * (x * z + s * y),
            2.0 * (y * z - s * x),
            1.0 - 2.0 * (x * x + y * y),
        ];
        // d(up)/dt = R (w x e_z) = R (w_y, -w_x, 0): R's first two columns.
        let c0 = [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + s * z),
            2.0 * (x * z - s * y),
        ];
        let c1 = [
            2.0 * (x * y - s * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + s * x),
        ];
        let (a, b) = (w[1], -w[0]);
        let h = c0[0].hypot(c0[1]);
        let heading = if h > 1e-6 {
            Vector2::new(c0[0] / h, c0[1] / h)
        } else {
            Vector2::new(1.0, 0.0)
        };
        Ok(TrunkSample {
            at,
            lean: Vector2::new(up[0], up[1]),
            up_z: up[2],
            lean_rate: Vector2::new(a * c0[0] + b * c1[0], a * c0[1] + b * c1[1]),
            heading,
        })
    }

    /// `v` (in the axes of `lean`) in the pelvis's heading frame: (forward, left). The walk
    /// plans without turning, so these are the axes of its plan (odom up to the yaw the
    /// robot has drifted).
    fn in_heading(&self, v: Vector2<Odom>) -> Vector2<Odom> {
        let (h, v) = (self.heading.coords, v.coords);
        Vector2::new(h.x * v.x + h.y * v.y, -h.y * v.x + h.x * v.y)
    }

    /// Which way and how far the pelvis leans, in its heading frame (sine of the tilt).
    pub fn heading_lean(&self) -> Vector2<Odom> {
        self.in_heading(self.lean)
    }

    /// The rate of [`TrunkSample::heading_lean`] [1/s] (the heading's own turning left out).
    pub fn heading_lean_rate(&self) -> Vector2<Odom> {
        self.in_heading(self.lean_rate)
    }

    /// The tilt from upright [rad].
    pub fn tilt(&self) -> f64 {
        self.lean.coords.norm().atan2(self.up_z)
    }

    /// The tilt `horizon` seconds ahead at the present rate (never less than now's).
    pub fn predicted_tilt(&self, horizon: f64) -> f64 {
        let ahead = self.lean.coords + self.lean_rate.coords * horizon;
        let now = self.tilt();
        if self.up_z <= 0.0 {
            return now;
        }
        // Ahead on the unit sphere: the horizontal part grows, the vertical one shrinks.
        let s = ahead.norm().min(1.0);
        s.asin().max(now)
    }
}

/// The trunk as the IMU last showed it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Trunk {
    last: Option<TrunkSample>,
    pub accepted: u64,
    pub rejected: u64,
}

impl Trunk {
    /// Takes one IMU sample; a bad one is refused, counted, and changes nothing.
    pub fn accept(&mut self, at: f64, q: [f64; 4], w: [f64; 3]) -> Result<(), ImuReject> {
        match TrunkSample::new(at, q, w) {
            Ok(s) => {
                self.accepted += 1;
                if self.last.is_none_or(|l| l.at <= at) {
                    self.last = Some(s);
                }
                Ok(())
            }
            Err(e) => {
                self.rejected += 1;
                Err(e)
            }
        }
    }

    /// The latest sample if it is at most `timeout` old at `now`.
    pub fn live(&self, now: f64, timeout: f64) -> Option<&TrunkSample> {
        self.last.as_ref().filter(|s| now - s.at <= timeout)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quaternion of a rotation by `angle` about the unit `axis`.
    fn q_axis(axis: [f64; 3], angle: f64) -> [f64; 4] {
        let (s, c) = (0.5 * angle).sin_cos();
        [axis[0] * s, axis[1] * s, axis[2] * s, c]
    }

    #[test]
    fn tilt_is_the_rotation_angle_about_a_horizontal_axis_whatever_the_yaw() {
        for (axis, angle) in [
            ([0.0, 1.0, 0.0], 0.3),
            ([1.0, 0.0, 0.0], -0.7),
            ([0.6, 0.8, 0.0], 1.2),
        ] {
            let s = TrunkSample::new(0.0, q_axis(axis, angle), [0.0; 3]).unwrap();
            assert!((s.tilt() - angle.abs()).abs() < 1e-12, "{axis:?} {angle}");
        }
        // A pure yaw is no tilt.
        let s = TrunkSample::new(0.0, q_axis([0.0, 0.0, 1.0], 2.0), [0.0; 3]).unwrap();
        assert!(s.tilt().abs() < 1e-12);
        // Pitching forward (about +y) leans the up axis towards +x.
        let s = TrunkSample::new(0.0, q_axis([0.0, 1.0, 0.0], 0.2), [0.0; 3]).unwrap();
        assert!(s.lean.x() > 0.19 && s.lean.y().abs() < 1e-12);
    }

    #[test]
    fn the_rate_of_the_lean_matches_a_finite_difference_of_the_orientation() {
        // Body pitched 0.3 about y and yawed 0.5, turning at w (body frame).
        let w: [f64; 3] = [0.4, -0.9, 0.3];
        let q0 = {
            let a = q_axis([0.0, 0.0, 1.0], 0.5);
            let b = q_axis([0.0, 1.0, 0.0], 0.3);
            mul(a, b)
        };
        let dt = 1e-6;
        let wn = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let dq = q_axis([w[0] / wn, w[1] / wn, w[2] / wn], wn * dt);
        let q1 = mul(q0, dq); // body-frame rate: right multiplication
        let s0 = TrunkSample::new(0.0, q0, w).unwrap();
        let s1 = TrunkSample::new(dt, q1, w).unwrap();
        let fd = (s1.lean.coords - s0.lean.coords) / dt;
        assert!(
            (fd - s0.lean_rate.coords).norm() < 1e-5,
            "{fd:?} {:?}",
            s0.lean_rate
        );
        // The prediction extrapolates that rate.
        let ahead = s0.predicted_tilt(0.1);
        let expect = (s0.lean.coords + 0.1 * s0.lean_rate.coords).norm().asin();
        assert!((ahead - expect.max(s0.tilt())).abs() < 1e-12);
    }

    #[test]
    fn the_lean_in_the_heading_frame_does_not_depend_on_the_yaw() {
        // Pitched forward 0.2 (about the body's y) and rolled left 0.1, leaning at 0.5 / s
        // forward; whatever the yaw, forward is +x and the roll to the left is +y... of the
        // pelvis's own heading.
        for yaw in [0.0, 0.7, -2.5, 3.1] {
            let q = mul(
                q_axis([0.0, 0.0, 1.0], yaw),
                mul(q_axis([0.0, 1.0, 0.0], 0.2), q_axis([1.0, 0.0, 0.0], -0.1)),
            );
            let s = TrunkSample::new(0.0, q, [0.0, 0.5, 0.0]).unwrap();
            let (lean, rate) = (s.heading_lean(), s.heading_lean_rate());
            assert!((s.heading.coords.norm() - 1.0).abs() < 1e-12);
            assert!(lean.x() > 0.19 && lean.x() < 0.2, "{yaw}: {lean:?}");
            assert!(lean.y() > 0.09 && lean.y() < 0.1, "{yaw}: {lean:?}");
            assert!(
                (rate.x() - 0.5 * 0.2f64.cos()).abs() < 0.02,
                "{yaw}: {rate:?}"
            );
            assert!(rate.y().abs() < 0.01, "{yaw}: {rate:?}");
        }
    }

    fn mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        let [ax, ay, az, aw] = a;
        let [bx, by, bz, bw] = b;
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    }

    #[test]
    fn bad_samples_are_refused_and_change_nothing() {
        let mut t = Trunk::default();
        t.accept(1.0, [0.0, 0.0, 0.0, 1.0], [0.0; 3]).unwrap();
        assert_eq!(
            t.accept(1.1, [0.0, 0.0, 0.0, 2.0], [0.0; 3]),
            Err(ImuReject::NotUnit)
        );
        assert_eq!(
            t.accept(1.1, [f64::NAN, 0.0, 0.0, 1.0], [0.0; 3]),
            Err(ImuReject::NotFinite)
        );
        assert_eq!((t.accepted, t.rejected), (1, 2));
        assert_eq!(t.live(1.05, 0.1).map(|s| s.at), Some(1.0));
        assert!(t.live(1.2, 0.1).is_none());
    }
}
