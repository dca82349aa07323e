//! A 6-axis force/torque sensor under a sole as the walker's sole sensors: the centre of
//! pressure from the wrench, and the normal forces at the sole's sensor points that have that
//! centre of pressure and that total force (what the walker's touchdown logic and CoP read).
//!
//! Convention: the wrench is the one the ground exerts on the foot (a loaded sole has a
//! positive `force.z`), in a frame parallel to the sole frame whose origin lies `height` above
//! the middle of the sole (0: the sole frame itself). On the sole plane the wrench reduces to
//! the force at the centre of pressure p plus a moment about z only, so
//! `p_x = (-tau_y - height * F_x) / F_z` and `p_y = (tau_x - height * F_y) / F_z`.

use crate::config::MAX_SENSORS;
use crate::frames::{Point2, Point3, Sole};
use nalgebra::{Matrix3, Vector3};

/// Why a wrench is refused.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WrenchReject {
    #[error("not a finite wrench")]
    NotFinite,
}

/// The centre of pressure on the sole plane (sole frame) and the normal force; None when the
/// sole carries no load (`F_z <= 0`).
pub fn wrench_cop(
    force: [f64; 3],
    torque: [f64; 3],
    height: f64,
) -> Result<Option<(Point2<Sole>, f64)>, WrenchReject> {
    if !force.iter().chain(&torque).all(|v| v.is_finite()) {
        return Err(WrenchReject::NotFinite);
    }
    let fz = force[2];
    if fz <= 0.0 {
        return Ok(None);
    }
    let px = (-torque[1] - height * force[0]) / fz;
    let py = (torque[0] - height * force[1]) / fz;
    if !(px.is_finite() && py.is_finite()) {
        return Err(WrenchReject::NotFinite);
    }
    Ok(Some((Point2::new(px, py), fz)))
}

/// Normal forces at `sensors` (sole frame; at most [`MAX_SENSORS`]) that sum to `fz` and whose
/// centre of pressure is `cop`: the smallest such forces (least squares), with negative ones
/// set to zero and the rest scaled to `fz` (a CoP outside the sensors' hull comes out on it).
/// Fewer than three sensors, or all on one line, share `fz` equally. Returns the forces and
/// how many of the array are used.
pub fn forces_for_cop(
    sensors: &[Point3<Sole>],
    cop: Point2<Sole>,
    fz: f64,
) -> ([f64; MAX_SENSORS], usize) {
    let n = sensors.len().min(MAX_SENSORS);
    let mut out = [0.0; MAX_SENSORS];
    if n == 0 || fz <= 0.0 {
        return (out, n);
    }
    // A f = b with rows (1, x_i, y_i); f = A^T (A A^T)^-1 b.
    let mut aat = Matrix3::zeros();
    for s in &sensors[..n] {
        let r = Vector3::new(1.0, s.x(), s.y());
        aat += r * r.transpose();
    }
    let b = Vector3::new(fz, fz * cop.x(), fz * cop.y());
    let solved = if n >= 3 { aat.try_inverse() } else { None };
    let Some(inv) = solved.filter(|_| aat.determinant().abs() > 1e-12) else {
        for f in &mut out[..n] {
            *f = fz / n as f64;
        }
        return (out, n);
    };
    let lambda = inv * b;
    let mut sum = 0.0;
    for (f, s) in out.iter_mut().zip(&sensors[..n]) {
        *f = (lambda.x + lambda.y * s.x() + lambda.z * s.y()).max(0.0);
        sum += *f;
    }
    if sum > 0.0 {
        for f in &mut out[..n] {
            *f *= fz / sum;
        }
    }
    (out, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> [Point3<Sole>; 3] {
        [
            Point3::new(0.04, 0.03, 0.0),
            Point3::new(0.04, -0.03, 0.0),
            Point3::new(-0.04, 0.0, 0.0),
        ]
    }

    fn cop_of(sensors: &[Point3<Sole>], f: &[f64]) -> (f64, f64, f64) {
        let sum: f64 = f.iter().sum();
        let x = sensors.iter().zip(f).map(|(s, f)| s.x() * f).sum::<f64>() / sum;
        let y = sensors.iter().zip(f).map(|(s, f)| s.y() * f).sum::<f64>() / sum;
        (x, y, sum)
    }

    #[test]
    fn cop_from_a_point_force_on_the_sole() {
        // 10 N straight up at (0.02, -0.01) on the sole, sensor 0.03 m above the sole: the
        // moment about the sensor origin is r x F with r = (0.02, -0.01, -0.03).
        let (r, f) = (
            Vector3::new(0.02, -0.01, -0.03),
            Vector3::new(1.0, 2.0, 10.0),
        );
        let tau = r.cross(&f);
        let (p, fz) = wrench_cop([f.x, f.y, f.z], [tau.x, tau.y, tau.z], 0.03)
            .unwrap()
            .unwrap();
        assert!((p.x() - 0.02).abs() < 1e-12 && (p.y() + 0.01).abs() < 1e-12);
        assert_eq!(fz, 10.0);
        assert_eq!(wrench_cop([0.0, 0.0, -1.0], [0.0; 3], 0.0), Ok(None));
        assert_eq!(
            wrench_cop([0.0, 0.0, f64::NAN], [0.0; 3], 0.0),
            Err(WrenchReject::NotFinite)
        );
    }

    #[test]
    fn sensor_forces_reproduce_the_cop_inside_the_triangle() {
        let s = triangle();
        let (f, n) = forces_for_cop(&s, Point2::new(0.01, 0.005), 12.0);
        assert_eq!(n, 3);
        let (x, y, sum) = cop_of(&s, &f[..3]);
        assert!((x - 0.01).abs() < 1e-12 && (y - 0.005).abs() < 1e-12 && (sum - 12.0).abs() < 1e-9);
        // Outside: no negative force, the total kept.
        let (f, _) = forces_for_cop(&s, Point2::new(0.2, 0.0), 5.0);
        assert!(f.iter().all(|&v| v >= 0.0));
        assert!((f.iter().sum::<f64>() - 5.0).abs() < 1e-9);
    }
}
