//! Zero-moment point and stability margin.
//!
//! * Model ZMP (paper Eq. 2-3) over every URDF link: each link's mass at its centre of mass,
//!   positions from the forward kinematics, accelerations of the planned motion; rotational
//!   inertia is neglected as in the paper.
//! * Measured ZMP: the centre of pressure of the loaded force sensors.
//! * Support polygon (one sole in single support, the convex hull of both in double support)
//!   and the signed distance from a ZMP to its edge, positive inside.
//!
//! All fixed-capacity: nothing here allocates.

use crate::frames::{Odom, Point2, GRAVITY};
use crate::robot::{LinkFrame, RobotModel, SoleRect};

/// Most vertices of a support polygon (two rectangles).
pub const MAX_VERTICES: usize = 8;

/// Raw ground-plane coordinates (x, y) in odom, inside this file's geometry only.
type Xy = [f64; 2];

/// The model ZMP on the horizontal plane z = `ground_z` (Eq. 2-3 generalised to every link):
///
/// x_zmp = (sum m (z'' + g) x - sum m x'' (z - z_g)) / sum m (z'' + g), likewise y.
///
/// None when the robot is in free fall (the vertical force is not positive).
pub fn model_zmp(model: &RobotModel, frames: &[LinkFrame], ground_z: f64) -> Option<Point2<Odom>> {
    let (mut fz, mut mx, mut my) = (0.0, 0.0, 0.0);
    for (l, f) in model.links.iter().zip(frames) {
        if l.mass == 0.0 {
            continue;
        }
        let w = l.mass * (f.com_a.z + GRAVITY);
        let h = f.com.z - ground_z;
        fz += w;
        mx += w * f.com.x - l.mass * f.com_a.x * h;
        my += w * f.com.y - l.mass * f.com_a.y * h;
    }
    (fz > 0.0).then(|| Point2::new(mx / fz, my / fz))
}

/// A convex polygon, counter-clockwise, fixed capacity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polygon {
    pts: [Xy; MAX_VERTICES],
    n: usize,
}

impl Polygon {
    /// A sole rectangle placed with its sole frame at `at` (feet are kept flat and without
    /// yaw, so the rectangle stays axis-aligned).
    pub fn sole(rect: &SoleRect, at: Point2<Odom>) -> Polygon {
        let (x, y) = (at.x(), at.y());
        let mut pts = [[0.0; 2]; MAX_VERTICES];
        pts[0] = [x + rect.min_x, y + rect.min_y];
        pts[1] = [x + rect.max_x, y + rect.min_y];
        pts[2] = [x + rect.max_x, y + rect.max_y];
        pts[3] = [x + rect.min_x, y + rect.max_y];
        Polygon { pts, n: 4 }
    }

    /// The convex hull of two polygons.
    pub fn hull_of(a: &Polygon, b: &Polygon) -> Polygon {
        let mut all = [[0.0; 2]; 2 * MAX_VERTICES];
        let mut k = 0;
        for p in a.pts[..a.n].iter().chain(&b.pts[..b.n]) {
            all[k] = *p;
            k += 1;
        }
        Polygon::hull(&mut all[..k])
    }

    /// Convex hull (Andrew's monotone chain) of at most 2 * MAX_VERTICES points; the slice is
    /// reordered.
    fn hull(points: &mut [Xy]) -> Polygon {
        // Insertion sort by (x, y): tiny n, no allocation.
        for i in 1..points.len() {
            let mut j = i;
            while j > 0 && lex_less(points[j], points[j - 1]) {
                points.swap(j, j - 1);
                j -= 1;
            }
        }
        let mut out = [[0.0; 2]; 2 * MAX_VERTICES + 1];
        let mut k = 0usize;
        for &p in points.iter() {
            while k >= 2 && cross(out[k - 2], out[k - 1], p) <= 0.0 {
                k -= 1;
            }
            out[k] = p;
            k += 1;
        }
        let lower = k + 1;
        for &p in points.iter().rev().skip(1) {
            while k >= lower && cross(out[k - 2], out[k - 1], p) <= 0.0 {
                k -= 1;
            }
            out[k] = p;
            k += 1;
        }
        let n = k.saturating_sub(1).min(MAX_VERTICES);
        let mut pts = [[0.0; 2]; MAX_VERTICES];
        pts[..n].copy_from_slice(&out[..n]);
        Polygon { pts, n }
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> impl Iterator<Item = Point2<Odom>> + '_ {
        self.pts[..self.n].iter().map(|&p| Point2::from_xy(p))
    }

    /// Signed distance from `p` to the polygon's edge: positive inside (distance to the nearest
    /// edge), negative outside (distance to the polygon).
    pub fn signed_distance(&self, p: Point2<Odom>) -> f64 {
        let p = p.xy();
        let n = self.n;
        if n < 3 {
            return f64::NEG_INFINITY;
        }
        let mut inside = f64::INFINITY;
        let mut outside = f64::INFINITY;
        let mut is_inside = true;
        for i in 0..n {
            let a = self.pts[i];
            let b = self.pts[(i + 1) % n];
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = (ex * ex + ey * ey).sqrt();
            let d = (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len;
            if d < 0.0 {
                is_inside = false;
            }
            inside = inside.min(d);
            // Distance to the segment.
            let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (len * len)).clamp(0.0, 1.0);
            let (qx, qy) = (a[0] + t * ex - p[0], a[1] + t * ey - p[1]);
            outside = outside.min((qx * qx + qy * qy).sqrt());
        }
        if is_inside {
            inside
        } else {
            -outside
        }
    }
}

fn lex_less(a: Xy, b: Xy) -> bool {
    a[0] < b[0] || (a[0] == b[0] && a[1] < b[1])
}

fn cross(o: Xy, a: Xy, b: Xy) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Accumulates a centre of pressure over any number of sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CopAccumulator {
    sum_f: f64,
    sum_x: f64,
    sum_y: f64,
}

/// A centre of pressure and the total normal force behind it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cop {
    pub at: Point2<Odom>,
    pub force: f64,
}

impl CopAccumulator {
    /// Adds a sensor at `at` reading `force`; forces below `min_force` are left out.
    pub fn add(&mut self, at: Point2<Odom>, force: f64, min_force: f64) {
        let (x, y) = (at.x(), at.y());
        if force >= min_force && force > 0.0 {
            self.sum_f += force;
            self.sum_x += force * x;
            self.sum_y += force * y;
        }
    }

    /// Total force of the sensors that counted.
    pub fn force(&self) -> f64 {
        self.sum_f
    }

    pub fn cop(&self) -> Option<Cop> {
        (self.sum_f > 0.0).then(|| Cop {
            at: Point2::new(self.sum_x / self.sum_f, self.sum_y / self.sum_f),
            force: self.sum_f,
        })
    }

    pub fn merge(&mut self, other: &CopAccumulator) {
        self.sum_f += other.sum_f;
        self.sum_x += other.sum_x;
        self.sum_y += other.sum_y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> SoleRect {
        SoleRect {
            min_x: -0.05,
            max_x: 0.05,
            min_y: -0.04,
            max_y: 0.04,
        }
    }

    #[test]
    fn margin_of_the_eq1_rectangle() {
        let p = Polygon::sole(&rect(), Point2::new(0.0, 0.0));
        assert!((p.signed_distance(Point2::new(0.0, 0.0)) - 0.04).abs() < 1e-15);
        assert!((p.signed_distance(Point2::new(0.045, 0.0)) - 0.005).abs() < 1e-15);
        assert!((p.signed_distance(Point2::new(0.06, 0.0)) + 0.01).abs() < 1e-15);
        // Outside a corner: Euclidean distance to it.
        assert!((p.signed_distance(Point2::new(0.08, 0.08)) + (0.03f64.hypot(0.04))).abs() < 1e-15);
    }

    #[test]
    fn hull_of_two_soles() {
        let a = Polygon::sole(&rect(), Point2::new(0.0, 0.056));
        let b = Polygon::sole(&rect(), Point2::new(0.1, -0.056));
        let h = Polygon::hull_of(&a, &b);
        assert_eq!(h.vertices().count(), 6);
        // The midpoint between the feet is inside the hull but in neither sole.
        assert!(h.signed_distance(Point2::new(0.05, 0.0)) > 0.0);
        assert!(
            a.signed_distance(Point2::new(0.05, 0.0)) < 0.0
                && b.signed_distance(Point2::new(0.05, 0.0)) < 0.0
        );
        // The hull contains both soles.
        for v in a.vertices().chain(b.vertices()) {
            assert!(h.signed_distance(v) > -1e-12);
        }
    }

    #[test]
    fn cop_is_the_force_weighted_mean() {
        let mut c = CopAccumulator::default();
        c.add(Point2::new(0.04, 0.03), 2.0, 0.1);
        c.add(Point2::new(0.04, -0.03), 2.0, 0.1);
        c.add(Point2::new(-0.04, 0.0), 4.0, 0.1);
        c.add(Point2::new(1.0, 1.0), 0.05, 0.1); // below the threshold: left out
        let cop = c.cop().expect("loaded");
        assert!((cop.at.x() - 0.0).abs() < 1e-15 && cop.at.y().abs() < 1e-15);
        assert_eq!(cop.force, 8.0);
        assert!(CopAccumulator::default().cop().is_none());
    }
}
