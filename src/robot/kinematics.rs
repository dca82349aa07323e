//! Forward kinematics over the whole URDF tree, with link velocities and accelerations, and
//! the joint-limit checks. General: it knows nothing of legs, and is the independent check of
//! the closed-form leg IK.

use super::model::{Attachment, RobotModel};
use nalgebra::{Rotation3, Unit, Vector3};
use std::sync::Arc;

/// Position, velocity and acceleration of a point in odom: the base link's origin (the walker
/// keeps the base upright and without yaw, so it does not rotate) or a sole frame's origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointMotion {
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
}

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

/// Preallocated link frames, so that a control tick does not allocate.
#[derive(Clone, Debug)]
pub struct Kinematics {
    pub frames: Vec<LinkFrame>,
    axes: Vec<Option<(usize, Unit<Vector3<f64>>)>>,
}

impl Kinematics {
    pub fn new(model: &RobotModel) -> Kinematics {
        let axes = model
            .links
            .iter()
            .map(|l| match l.attachment {
                Attachment::Revolute { joint, axis } => Some((joint, Unit::new_normalize(axis))),
                Attachment::Fixed => None,
            })
            .collect();
        Kinematics {
            frames: vec![LinkFrame::default(); model.links.len()],
            axes,
        }
    }

    /// Computes every link frame for the base motion and the driven joints' positions,
    /// velocities and accelerations (in the model's joint order).
    pub fn update(
        &mut self,
        model: &RobotModel,
        base: &PointMotion,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) {
        for (i, l) in model.links.iter().enumerate() {
            let parent = match l.parent {
                Some(p) => self.frames[p],
                None => LinkFrame {
                    p: base.p,
                    v: base.v,
                    a: base.a,
                    ..LinkFrame::default()
                },
            };
            let joint_rot = parent.r * l.origin_rot;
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
            if let Some((j, axis)) = self.axes[i] {
                let axis_w = joint_rot * axis.into_inner();
                f.r = joint_rot * Rotation3::from_axis_angle(&axis, q[j]);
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
            &PointMotion {
                p: base,
                ..PointMotion::default()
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
