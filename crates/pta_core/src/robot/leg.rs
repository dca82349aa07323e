//! Closed-form inverse kinematics of a 5-DOF leg (hip roll, hip pitch, knee, ankle pitch, ankle
//! roll) with the pelvis upright and the foot flat, including joint velocities and
//! accelerations. No numeric solver.
//!
//! Geometry (from the URDF, checked by the model builder): the hip roll and pitch axes meet at
//! the hip point H, the ankle pitch and roll axes at the ankle point A; knee and ankle lie
//! straight below H in the zero pose, at the thigh and shank lengths; the sole frame lies
//! `ankle_height` below A. With the foot parallel to the pelvis, the rolls cancel
//! (ankle roll = -hip roll) and the pitches sum to zero (ankle pitch = -(hip pitch + knee)).
//!
//! For the ankle relative to the hip, p = A - H = Rx(phi) (u, 0, w) with the planar two-link
//! u = -l_t sin(th) - l_s sin(th + tk), w = -l_t cos(th) - l_s cos(th + tk).

use nalgebra::Vector3;

/// The lengths and axis signs the IK needs, read from the URDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegGeometry {
    /// Hip point in the base frame.
    pub hip: Vector3<f64>,
    /// Hip to knee [m].
    pub thigh: f64,
    /// Knee to ankle [m].
    pub shank: f64,
    /// Ankle axes above the sole frame [m].
    pub ankle_height: f64,
    /// +1 where the URDF axis is +x / +y as the IK assumes, -1 where it is reversed.
    pub signs: [f64; 5],
}

/// Position, velocity and acceleration of the five leg joints (URDF sign conventions).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegJoints {
    pub q: [f64; 5],
    pub qd: [f64; 5],
    pub qdd: [f64; 5],
}

/// The target cannot be reached by the leg at all.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LegIkError {
    #[error("ankle {distance:.4} m from the hip, beyond the leg's reach {reach:.4} m")]
    TooFar { distance: f64, reach: f64 },
    #[error("ankle {distance:.4} m from the hip, closer than the folded leg allows ({min:.4} m)")]
    TooClose { distance: f64, min: f64 },
    #[error("knee straight (singular): {knee:.2e} rad")]
    Singular { knee: f64 },
    #[error("ankle level with or above the hip")]
    AboveHip,
}

impl LegGeometry {
    /// Full leg length hip to ankle.
    pub fn reach(&self) -> f64 {
        self.thigh + self.shank
    }

    /// Joint positions, velocities and accelerations that put the sole frame at `sole` with
    /// velocity `v` and acceleration `a` relative to the base (base frame; the base does not
    /// rotate).
    pub fn solve(
        &self,
        sole: Vector3<f64>,
        v: Vector3<f64>,
        a: Vector3<f64>,
    ) -> Result<LegJoints, LegIkError> {
        let (lt, ls) = (self.thigh, self.shank);
        let p = sole + Vector3::new(0.0, 0.0, self.ankle_height) - self.hip;
        // Roll: p_y = r sin(phi), p_z = -r cos(phi).
        let (py, b) = (p.y, -p.z);
        let r2 = py * py + b * b;
        if b <= 0.0 {
            return Err(LegIkError::AboveHip);
        }
        let r = r2.sqrt();
        let phi = py.atan2(b);
        let (vy, vb) = (v.y, -v.z);
        let (ay, ab) = (a.y, -a.z);
        let phid = (b * vy - py * vb) / r2;
        let rd = (py * vy + b * vb) / r;
        let phidd = (b * ay - py * ab) / r2 - 2.0 * phid * rd / r;
        let rdd = (vy * vy + vb * vb + py * ay + b * ab) / r - rd * rd / r;

        // Planar two-link in the rolled plane: target (u, w) = (p_x, -r).
        let (u, w) = (p.x, -r);
        let d2 = u * u + w * w;
        let d = d2.sqrt();
        let c = (d2 - lt * lt - ls * ls) / (2.0 * lt * ls);
        if c > 1.0 {
            return Err(LegIkError::TooFar {
                distance: d,
                reach: lt + ls,
            });
        }
        if c < -1.0 {
            return Err(LegIkError::TooClose {
                distance: d,
                min: (lt - ls).abs(),
            });
        }
        let tk = c.acos();
        let sk = tk.sin();
        if sk.abs() < 1e-9 {
            return Err(LegIkError::Singular { knee: tk });
        }
        let th = (-u).atan2(-w) - (ls * sk).atan2(lt + ls * c);
        let (s1, c1) = th.sin_cos();
        let (s12, c12) = (th + tk).sin_cos();
        // J [thd, tkd] = [ud, wd].
        let j11 = -lt * c1 - ls * c12;
        let j12 = -ls * c12;
        let j21 = lt * s1 + ls * s12;
        let j22 = ls * s12;
        let det = j11 * j22 - j12 * j21;
        let solve = |x: f64, y: f64| ((j22 * x - j12 * y) / det, (-j21 * x + j11 * y) / det);
        let (ud, wd) = (v.x, -rd);
        let (thd, tkd) = solve(ud, wd);
        let t12d = thd + tkd;
        let (udd, wdd) = (a.x, -rdd);
        let cu = lt * s1 * thd * thd + ls * s12 * t12d * t12d;
        let cw = lt * c1 * thd * thd + ls * c12 * t12d * t12d;
        let (thdd, tkdd) = solve(udd - cu, wdd - cw);

        let angles = [phi, th, tk, -(th + tk), -phi];
        let rates = [phid, thd, tkd, -(thd + tkd), -phid];
        let accels = [phidd, thdd, tkdd, -(thdd + tkdd), -phidd];
        let s = self.signs;
        Ok(LegJoints {
            q: std::array::from_fn(|k| s[k] * angles[k]),
            qd: std::array::from_fn(|k| s[k] * rates[k]),
            qdd: std::array::from_fn(|k| s[k] * accels[k]),
        })
    }

    /// Where the sole frame is for joint angles `q` (base frame), by the same closed-form
    /// geometry. The general tree FK in `kinematics` is the independent check of both.
    pub fn sole_position(&self, q: &[f64; 5]) -> Vector3<f64> {
        let s = self.signs;
        let (phi, th, tk) = (s[0] * q[0], s[1] * q[1], s[2] * q[2]);
        let u = -self.thigh * th.sin() - self.shank * (th + tk).sin();
        let w = -self.thigh * th.cos() - self.shank * (th + tk).cos();
        let ankle = Vector3::new(u, -w * phi.sin(), w * phi.cos());
        self.hip + ankle - Vector3::new(0.0, 0.0, self.ankle_height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leg() -> LegGeometry {
        LegGeometry {
            hip: Vector3::new(0.0, 0.056, 0.0),
            thigh: 0.11,
            shank: 0.11,
            ankle_height: 0.03,
            signs: [1.0; 5],
        }
    }

    #[test]
    fn ik_then_closed_form_fk_round_trips() {
        let l = leg();
        for &(x, y, z) in &[
            (0.0, 0.056, -0.215),
            (0.08, 0.02, -0.2),
            (-0.09, 0.1, -0.19),
            (0.03, 0.056, -0.15),
        ] {
            let target = Vector3::new(x, y, z);
            let j = l
                .solve(target, Vector3::zeros(), Vector3::zeros())
                .expect("reachable");
            assert!((l.sole_position(&j.q) - target).norm() < 1e-12);
            assert!((j.q[0] + j.q[4]).abs() < 1e-15 && (j.q[1] + j.q[2] + j.q[3]).abs() < 1e-15);
        }
    }

    #[test]
    fn velocities_and_accelerations_match_finite_differences() {
        let l = leg();
        // A smooth target path p(t) with known derivatives.
        let path = |t: f64| {
            Vector3::new(
                0.05 * t.sin(),
                0.056 + 0.02 * (2.0 * t).cos(),
                -0.2 + 0.01 * t * t,
            )
        };
        let vel = |t: f64| Vector3::new(0.05 * t.cos(), -0.04 * (2.0 * t).sin(), 0.02 * t);
        let acc = |t: f64| Vector3::new(-0.05 * t.sin(), -0.08 * (2.0 * t).cos(), 0.02);
        let h = 1e-5;
        for i in 0..10 {
            let t = 0.1 + 0.2 * i as f64;
            let j = l.solve(path(t), vel(t), acc(t)).expect("reachable");
            let jp = l
                .solve(path(t + h), vel(t + h), acc(t + h))
                .expect("reachable");
            let jm = l
                .solve(path(t - h), vel(t - h), acc(t - h))
                .expect("reachable");
            for k in 0..5 {
                let fd_v = (jp.q[k] - jm.q[k]) / (2.0 * h);
                let fd_a = (jp.qd[k] - jm.qd[k]) / (2.0 * h);
                assert!(
                    (fd_v - j.qd[k]).abs() < 1e-7,
                    "joint {k} velocity {fd_v} vs {}",
                    j.qd[k]
                );
                assert!(
                    (fd_a - j.qdd[k]).abs() < 1e-6,
                    "joint {k} acceleration {fd_a} vs {}",
                    j.qdd[k]
                );
            }
        }
    }

    #[test]
    fn unreachable_targets_are_reported() {
        let l = leg();
        let far = l.solve(
            Vector3::new(0.0, 0.056, -0.4),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        assert!(matches!(far, Err(LegIkError::TooFar { .. })));
        let up = l.solve(
            Vector3::new(0.0, 0.056, 0.1),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        assert!(matches!(up, Err(LegIkError::AboveHip)));
    }
}
