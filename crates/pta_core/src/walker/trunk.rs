//! The pelvis's attitude from an optional IMU (orientation and gyro rate of the base link):
//! how far it is tilted from upright, which way and how fast. Fall prediction and push
//! recognition read it; the walk itself does not need it.

use crate::frames::{Odom, Vector2};
use nalgebra::{Quaternion, UnitQuaternion};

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

/// The gyro's bias, from the IMU's own orientation: over each interval of at least
/// `GyroBias::BASELINE` the orientation turns by what the gyro's mean rate says, unless the
/// gyro is biased; the difference, averaged over `GyroBias::TIME`, is its bias, taken off every
/// rate the walker uses. An IMU's orientation keeps its pitch and roll from the accelerometer,
/// so it does not drift with the gyro's bias; a consumer MEMS gyro's bias wanders with
/// temperature, by far more than a start-up calibration leaves (a push is recognised at
/// 0.9 / s, a fall predicted from the rate).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GyroBias {
    /// The estimate [rad/s, base link axes].
    bias: [f64; 3],
    /// The interval's start: arrival time and orientation.
    start: Option<(f64, UnitQuaternion<f64>)>,
    /// The gyro readings since then: their sum and count.
    sum: [f64; 3],
    count: u32,
}

impl GyroBias {
    /// The shortest interval compared [s]: long against the IMU's orientation noise
    /// (0.002 rad gives 0.06 rad/s over it) and the jitter of arrival times.
    const BASELINE: f64 = 0.05;
    /// The averaging time [s].
    const TIME: f64 = 2.0;
    /// An interval longer than this [s] (the IMU was silent) starts afresh.
    const GAP: f64 = 0.5;
    /// No estimate beyond this [rad/s] per axis (an orientation that jumps, a filter reset,
    /// moves it by at most BASELINE / TIME of this).
    const MAX: f64 = 5.0;

    /// The present estimate [rad/s].
    pub fn get(&self) -> [f64; 3] {
        self.bias
    }

    /// One accepted sample: orientation `q` = (x, y, z, w), raw gyro `w`, arrived at `at`.
    fn update(&mut self, at: f64, q: [f64; 4], w: [f64; 3]) {
        let q = UnitQuaternion::new_normalize(Quaternion::new(q[3], q[0], q[1], q[2]));
        let Some((t0, q0)) = self.start else {
            self.restart(at, q);
            return;
        };
        let dt = at - t0;
        if !(0.0..=Self::GAP).contains(&dt) {
            self.restart(at, q);
            return;
        }
        for (s, v) in self.sum.iter_mut().zip(w) {
            *s += v;
        }
        self.count += 1;
        if dt < Self::BASELINE {
            return;
        }
        // The rotation between the two orientations, in the body frame: axis times angle.
        let turned = (q0.inverse() * q).scaled_axis();
        let a = (dt / Self::TIME).min(1.0);
        let n = f64::from(self.count);
        for ((b, s), r) in self.bias.iter_mut().zip(self.sum).zip(turned.iter()) {
            let e = s / n - r / dt;
            *b = (*b + a * (e - *b)).clamp(-Self::MAX, Self::MAX);
        }
        self.restart(at, q);
    }

    fn restart(&mut self, at: f64, q: UnitQuaternion<f64>) {
        self.start = Some((at, q));
        self.sum = [0.0; 3];
        self.count = 0;
    }
}

/// The trunk as the IMU last showed it, its rates corrected by the gyro's estimated bias.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Trunk {
    last: Option<TrunkSample>,
    pub gyro_bias: GyroBias,
    pub accepted: u64,
    pub rejected: u64,
}

impl Trunk {
    /// Takes one IMU sample; a bad one is refused, counted, and changes nothing.
    pub fn accept(&mut self, at: f64, q: [f64; 4], w: [f64; 3]) -> Result<(), ImuReject> {
        let b = self.gyro_bias.get();
        match TrunkSample::new(at, q, [w[0] - b[0], w[1] - b[1], w[2] - b[2]]) {
            Ok(s) => {
                self.accepted += 1;
                if self.last.is_none_or(|l| l.at <= at) {
                    self.last = Some(s);
                    self.gyro_bias.update(at, q, w);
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

    /// A small deterministic noise in [-1, 1].
    fn noise(i: u64, k: u64) -> f64 {
        let x = i
            .wrapping_add(1)
            .wrapping_mul(6364136223846793005)
            .wrapping_add(k.wrapping_mul(1442695040888963407))
            >> 11;
        (x as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// Rotated by the small rotation vector `r` (body frame).
    fn perturb(q: [f64; 4], r: [f64; 3]) -> [f64; 4] {
        let a = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        if a == 0.0 {
            return q;
        }
        mul(q, q_axis([r[0] / a, r[1] / a, r[2] / a], a))
    }

    #[test]
    fn a_constant_gyro_bias_on_a_still_imu_is_learnt_and_taken_off() {
        // Still, upright, yawed; orientation noise 0.002 rad per axis, arrivals jittered by
        // up to 1 ms around 200 Hz; the gyro reads (2, -1.5, 0.3) rad/s plus noise.
        let bias = [2.0, -1.5, 0.3];
        let q = q_axis([0.0, 0.0, 1.0], 0.7);
        let mut t = Trunk::default();
        let mut first = None;
        for i in 0..2400u64 {
            let at = i as f64 * 0.005 + 0.001 * noise(i, 7);
            let qn = perturb(
                q,
                [
                    0.002 * noise(i, 1),
                    0.002 * noise(i, 2),
                    0.002 * noise(i, 3),
                ],
            );
            let w = [0, 1, 2].map(|k| bias[k] + 0.003 * noise(i, 4 + k as u64));
            t.accept(at, qn, w).unwrap();
            if i == 0 {
                first = t.live(at, 0.1).map(|s| s.lean_rate.coords.norm());
            }
        }
        // At first the rate is all bias; after 12 s (6 averaging times) it is gone.
        assert!(first.unwrap() > 2.4, "{first:?}");
        let b = t.gyro_bias.get();
        for k in 0..3 {
            assert!((b[k] - bias[k]).abs() < 0.03, "axis {k}: {b:?}");
        }
        let s = t.live(12.0, 0.1).unwrap();
        assert!(s.lean_rate.coords.norm() < 0.05, "{:?}", s.lean_rate);
    }

    #[test]
    fn the_estimate_keeps_a_real_rotation_and_a_push_as_they_are() {
        // Swaying (pitch and roll at 1 Hz, 0.05 rad) with a bias of (0.4, -0.3, 0) for 6 s,
        // then tipping forward at 2 rad/s for 0.1 s (a push): the bias is learnt from the
        // sway, and the push's rate comes through whole.
        let bias = [0.4, -0.3, 0.0];
        let mut t = Trunk::default();
        let dt = 0.005;
        let attitude = |time: f64| {
            let p = 0.05 * (std::f64::consts::TAU * time).sin();
            let r = 0.05 * (std::f64::consts::TAU * time).cos();
            mul(q_axis([0.0, 1.0, 0.0], p), q_axis([1.0, 0.0, 0.0], r))
        };
        let rate = |time: f64| {
            // The body rate of attitude(): finite difference, body frame.
            let h = 1e-6;
            let u = |q: [f64; 4]| {
                UnitQuaternion::new_normalize(Quaternion::new(q[3], q[0], q[1], q[2]))
            };
            let r = (u(attitude(time)).inverse() * u(attitude(time + h))).scaled_axis() / h;
            [r.x, r.y, r.z]
        };
        for i in 0..1200u64 {
            let time = i as f64 * dt;
            let w = rate(time);
            t.accept(time, attitude(time), [w[0] + bias[0], w[1] + bias[1], w[2]])
                .unwrap();
        }
        let b = t.gyro_bias.get();
        assert!(
            (b[0] - bias[0]).abs() < 0.02 && (b[1] - bias[1]).abs() < 0.02,
            "{b:?}"
        );
        let q0 = attitude(1200.0 * dt);
        for j in 0..20u64 {
            let time = (1200 + j) as f64 * dt;
            let q = mul(q0, q_axis([0.0, 1.0, 0.0], 2.0 * (j + 1) as f64 * dt));
            t.accept(time, q, [bias[0], 2.0 + bias[1], 0.0]).unwrap();
            let s = t.live(time, 0.1).unwrap();
            let truth = TrunkSample::new(time, q, [0.0, 2.0, 0.0]).unwrap();
            assert!(
                (s.lean_rate.coords - truth.lean_rate.coords).norm() < 0.03,
                "{j}: {:?} against {:?}",
                s.lean_rate,
                truth.lean_rate
            );
        }
    }
}
