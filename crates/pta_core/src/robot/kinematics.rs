//! Forward kinematics over the whole URDF tree, with link velocities and accelerations, and
//! the joint-limit checks. General: it knows nothing of legs, and is the independent check of
//! the closed-form leg IK.

use super::model::{Attachment, RobotModel};
use crate::frames::Motion;
use nalgebra::{Rotation3, Unit, Vector3};
use std::sync::Arc;

/// One link's frame and motion in odom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkFrame {
    pub p: Vector3<f64>,
    pub r: Rotation3<f64>,
    pub omega: Vector3<f64>,
    pub alpha: Vector3<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
    /// Centre of mass position and acceleration in odom.
    pub com: Vector3<f64>,
    pub com_a: Vector3<f64>,
}

impl Default for LinkFrame {
    fn default() -> Self {
        LinkFrame {
            p: Vector3::zeros(),
            r: Rotation3::identity(),
            omega: Vector3::zeros(),
            alpha: Vector3::zeros(),
            v: Vector3::zeros(),
            a: Vector3::zeros(),
            com: Vector3::zeros(),
            com_a: Vector3::zeros(),
        }
    }
}

/// A joint axis, with the common axis-aligned cases rotated in closed form.
#[derive(Clone, Copy, Debug)]
enum JointAxis {
    X(f64),
    Y(f64),
    Z(f64),
    General(Unit<Vector3<f64>>),
}

impl JointAxis {
    fn new(axis: Vector3<f64>) -> JointAxis {
        let a = Unit::new_normalize(axis);
        let exact = |v: f64| v == 1.0 || v == -1.0;
        if exact(a.x) && a.y == 0.0 && a.z == 0.0 {
            JointAxis::X(a.x)
        } else if exact(a.y) && a.x == 0.0 && a.z == 0.0 {
            JointAxis::Y(a.y)
        } else if exact(a.z) && a.x == 0.0 && a.y == 0.0 {
            JointAxis::Z(a.z)
        } else {
            JointAxis::General(a)
        }
    }

    fn vector(&self) -> Vector3<f64> {
        match *self {
            JointAxis::X(s) => Vector3::new(s, 0.0, 0.0),
            JointAxis::Y(s) => Vector3::new(0.0, s, 0.0),
            JointAxis::Z(s) => Vector3::new(0.0, 0.0, s),
            JointAxis::General(a) => a.into_inner(),
        }
    }

    /// Rotation by `q` about the axis (a negative axis turns the other way).
    #[inline]
    fn rotation(&self, q: f64) -> Rotation3<f64> {
        use nalgebra::Matrix3;
        let rot = |m: Matrix3<f64>| Rotation3::from_matrix_unchecked(m);
        match *self {
            JointAxis::X(s) => {
                let (sn, c) = (s * q).sin_cos();
                rot(Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -sn, 0.0, sn, c))
            }
            JointAxis::Y(s) => {
                let (sn, c) = (s * q).sin_cos();
                rot(Matrix3::new(c, 0.0, sn, 0.0, 1.0, 0.0, -sn, 0.0, c))
            }
            JointAxis::Z(s) => {
                let (sn, c) = (s * q).sin_cos();
                rot(Matrix3::new(c, -sn, 0.0, sn, c, 0.0, 0.0, 0.0, 1.0))
            }
            JointAxis::General(a) => Rotation3::from_axis_angle(&a, q),
        }
    }
}

/// Per link, what the update needs to know once.
#[derive(Clone, Copy, Debug)]
struct LinkPlan {
    axis: Option<(usize, JointAxis)>,
    /// The joint origin has no rotation.
    straight: bool,
    /// Computed at all (see [`Kinematics::for_dynamics`]).
    needed: bool,
}

/// Preallocated link frames, so that a control tick does not allocate.
#[derive(Clone, Debug)]
pub struct Kinematics {
    pub frames: Vec<LinkFrame>,
    plan: Vec<LinkPlan>,
}

impl Kinematics {
    /// Every link's frame.
    pub fn new(model: &RobotModel) -> Kinematics {
        Self::build(model, false)
    }

    /// Only the links that carry mass or have descendants that do: what the model ZMP needs.
    /// The frames of the others (sole and sensor frames) are left at their defaults.
    pub fn for_dynamics(model: &RobotModel) -> Kinematics {
        Self::build(model, true)
    }

    fn build(model: &RobotModel, massive_only: bool) -> Kinematics {
        let n = model.links.len();
        let mut needed = vec![!massive_only; n];
        if massive_only {
            // Children come after parents: walk backwards, marking parents of needed links.
            for i in (0..n).rev() {
                if model.links[i].mass > 0.0 {
                    needed[i] = true;
                }
                if needed[i] {
                    if let Some(p) = model.links[i].parent {
                        needed[p] = true;
                    }
                }
            }
        }
        let plan = model
            .links
            .iter()
            .zip(needed)
            .map(|(l, needed)| LinkPlan {
                axis: match l.attachment {
                    Attachment::Revolute { joint, axis } => Some((joint, JointAxis::new(axis))),
                    Attachment::Fixed => None,
                },
                straight: l.origin_rot == Rotation3::identity(),
                needed,
            })
            .collect();
        Kinematics {
            frames: vec![LinkFrame::default(); n],
            plan,
        }
    }

    /// Computes every link frame for the base motion and the driven joints' positions,
    /// velocities and accelerations (in the model's joint order).
    pub fn update(
        &mut self,
        model: &RobotModel,
        base: &Motion,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) {
        for (i, l) in model.links.iter().enumerate() {
            let plan = self.plan[i];
            if !plan.needed {
                continue;
            }
            let parent = match l.parent {
                Some(p) => self.frames[p],
                None => LinkFrame {
                    p: base.p.coords,
                    v: base.v.coords,
                    a: base.a.coords,
                    ..LinkFrame::default()
                },
            };
            let joint_rot = if plan.straight {
                parent.r
            } else {
                parent.r * l.origin_rot
            };
            let p = parent.p + parent.r * l.origin_xyz;
            let rr = p - parent.p;
            let mut f = LinkFrame {
                p,
                r: joint_rot,
                omega: parent.omega,
                alpha: parent.alpha,
                v: parent.v + parent.omega.cross(&rr),
                a: parent.a
                    + parent.alpha.cross(&rr)
                    + parent.omega.cross(&parent.omega.cross(&rr)),
                com: Vector3::zeros(),
                com_a: Vector3::zeros(),
            };
            if let Some((j, axis)) = plan.axis {
                let axis_w = joint_rot * axis.vector();
                f.r = joint_rot * axis.rotation(q[j]);
                f.omega = parent.omega + axis_w * qd[j];
                f.alpha = parent.alpha + parent.omega.cross(&(axis_w * qd[j])) + axis_w * qdd[j];
            }
            let rc = f.r * l.com;
            f.com = f.p + rc;
            f.com_a = f.a + f.alpha.cross(&rc) + f.omega.cross(&f.omega.cross(&rc));
            self.frames[i] = f;
        }
    }

    /// Positions only (velocities and accelerations zero).
    pub fn update_positions(&mut self, model: &RobotModel, base: Vector3<f64>, q: &[f64]) {
        let zeros = [0.0; 64];
        let n = q.len();
        self.update(
            model,
            &Motion {
                p: crate::frames::Point3::from_coords(base),
                ..Motion::default()
            },
            q,
            &zeros[..n],
            &zeros[..n],
        );
    }

    /// The whole robot's centre of mass in odom.
    pub fn centre_of_mass(&self, model: &RobotModel) -> Vector3<f64> {
        let mut s = Vector3::zeros();
        for (l, f) in model.links.iter().zip(&self.frames) {
            s += f.com * l.mass;
        }
        s / model.total_mass
    }
}

/// A joint value outside the URDF's limits.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitError {
    #[error("joint {joint}: position {value:.4} rad outside [{lower}, {upper}]")]
    Position {
        joint: Arc<str>,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("joint {joint}: velocity {value:.4} rad/s beyond the limit {limit}")]
    Velocity {
        joint: Arc<str>,
        value: f64,
        limit: f64,
    },
}

/// Checks positions and velocities against the URDF limits; the first violation is returned.
pub fn check_limits(model: &RobotModel, q: &[f64], qd: &[f64]) -> Result<(), LimitError> {
    for (j, info) in model.joints.iter().enumerate() {
        if !(q[j] >= info.lower && q[j] <= info.upper) {
            return Err(LimitError::Position {
                joint: info.name.clone(),
                value: q[j],
                lower: info.lower,
                upper: info.upper,
            });
        }
        if qd[j].is_nan() || qd[j].abs() > info.velocity {
            return Err(LimitError::Velocity {
                joint: info.name.clone(),
                value: qd[j],
                limit: info.velocity,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_axis_rotations_match_the_general_one() {
        for axis in [
            Vector3::x(),
            -Vector3::y(),
            Vector3::z(),
            Vector3::new(0.3, -0.2, 0.9),
        ] {
            let j = JointAxis::new(axis);
            for q in [-2.0, -0.3, 0.0, 0.7, 3.0] {
                let general = Rotation3::from_axis_angle(&Unit::new_normalize(axis), q);
                assert!(
                    (j.rotation(q).matrix() - general.matrix()).norm() < 1e-15,
                    "{axis:?} {q}"
                );
            }
        }
    }

    #[test]
    fn dynamics_only_frames_agree_with_the_full_ones() {
        let p = crate::testing::bundled_params().expect("params");
        let m = crate::testing::bundled_model(&p).expect("model");
        let base = Motion {
            p: crate::frames::Point3::new(0.01, -0.02, 0.2),
            v: crate::frames::Vector::new(0.1, 0.0, -0.02),
            a: crate::frames::Vector::new(0.0, 0.3, 0.1),
        };
        let q: Vec<f64> = (0..10).map(|i| 0.1 * i as f64 - 0.3).collect();
        let qd: Vec<f64> = (0..10).map(|i| 0.5 - 0.07 * i as f64).collect();
        let qdd: Vec<f64> = (0..10).map(|i| 0.2 * i as f64 - 1.0).collect();
        let mut full = Kinematics::new(&m);
        let mut lean = Kinematics::for_dynamics(&m);
        full.update(&m, &base, &q, &qd, &qdd);
        lean.update(&m, &base, &q, &qd, &qdd);
        let mut computed = 0;
        for (i, l) in m.links.iter().enumerate() {
            if l.mass > 0.0 {
                assert_eq!(full.frames[i], lean.frames[i], "{}", l.name);
                computed += 1;
            }
        }
        assert_eq!(computed, 11);
        assert_eq!(full.centre_of_mass(&m), lean.centre_of_mass(&m));
    }
}
