//! Both legs at once: the joint targets that put the base and the two soles where the walk
//! wants them, checked against the URDF limits.

use super::kinematics::{check_limits, LimitError};
use super::leg::LegIkError;
use super::model::RobotModel;
use crate::config::GaitParams;
use crate::frames::Side;
use crate::frames::{Motion, Odom, Point3, Vector};

/// Number of driven joints: two legs of five.
pub const DRIVEN_JOINTS: usize = 10;

/// Positions, velocities and accelerations of the driven joints, in the model's joint order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointTargets {
    pub q: [f64; DRIVEN_JOINTS],
    pub qd: [f64; DRIVEN_JOINTS],
    pub qdd: [f64; DRIVEN_JOINTS],
}

/// Why a set of Cartesian targets has no valid joint targets.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BodyError {
    #[error("{side} leg: {source}")]
    Unreachable { side: Side, source: LegIkError },
    #[error(transparent)]
    Limit(#[from] LimitError),
    #[error("joint {joint}: knee bent {value:.3} rad, less than the planning minimum {min} rad (the IK is singular at a straight knee)")]
    KneeStraight {
        joint: std::sync::Arc<str>,
        value: f64,
        min: f64,
    },
    #[error("joint {joint}: position {value:.4} rad within {margin} rad of its limits [{lower}, {upper}] (the planning headroom)")]
    Headroom {
        joint: std::sync::Arc<str>,
        value: f64,
        lower: f64,
        upper: f64,
        margin: f64,
    },
}

/// What planned motions keep away from, beyond the URDF's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanningLimits {
    /// Least knee bend [rad].
    pub knee_bend_min: f64,
    /// Headroom inside every joint's position limits [rad].
    pub joint_margin: f64,
}

impl GaitParams {
    /// What planned motions keep away from.
    pub fn planning_limits(&self) -> PlanningLimits {
        PlanningLimits {
            knee_bend_min: self.knee_bend_min,
            joint_margin: self.joint_limit_margin,
        }
    }
}

impl RobotModel {
    /// Closed-form IK of both legs for the base (upright, no yaw) and the two sole frames, all
    /// in odom; the result is inside the URDF's position and velocity limits or an error.
    pub fn solve_legs(
        &self,
        base: &Motion,
        soles: &[Motion; 2],
    ) -> Result<JointTargets, BodyError> {
        let out = self.solve_legs_unchecked(base, soles)?;
        check_limits(self, &out.q, &out.qd)?;
        Ok(out)
    }

    /// [`RobotModel::solve_legs`] for planning: also keeps both knees bent (away from the
    /// IK's singularity, where joint rates and the model ZMP blow up) and every joint some
    /// headroom inside its limits (for the servo compensation and the ZMP feedback, which add
    /// to the plan at run time).
    pub fn solve_legs_for_planning(
        &self,
        base: &Motion,
        soles: &[Motion; 2],
        limits: &PlanningLimits,
    ) -> Result<JointTargets, BodyError> {
        let out = self.solve_legs(base, soles)?;
        for leg in &self.legs {
            let k = leg.joints[2];
            let bend = out.q[k] * leg.geometry.signs[2];
            if bend < limits.knee_bend_min {
                return Err(BodyError::KneeStraight {
                    joint: self.joints[k].name.clone(),
                    value: bend,
                    min: limits.knee_bend_min,
                });
            }
        }
        let m = limits.joint_margin;
        for (j, info) in self.joints.iter().enumerate() {
            if out.q[j] < info.lower + m || out.q[j] > info.upper - m {
                return Err(BodyError::Headroom {
                    joint: info.name.clone(),
                    value: out.q[j],
                    lower: info.lower,
                    upper: info.upper,
                    margin: m,
                });
            }
        }
        Ok(out)
    }

    /// The IK without the limit check (for reporting how far outside a target is).
    pub fn solve_legs_unchecked(
        &self,
        base: &Motion,
        soles: &[Motion; 2],
    ) -> Result<JointTargets, BodyError> {
        let mut out = JointTargets::default();
        for leg in &self.legs {
            let s = &soles[leg.side.index()];
            let j = leg
                .geometry
                .solve(
                    (s.p - base.p).coords,
                    (s.v - base.v).coords,
                    (s.a - base.a).coords,
                )
                .map_err(|source| BodyError::Unreachable {
                    side: leg.side,
                    source,
                })?;
            for (k, &ji) in leg.joints.iter().enumerate() {
                out.q[ji] = j.q[k];
                out.qd[ji] = j.qd[k];
                out.qdd[ji] = j.qdd[k];
            }
        }
        Ok(out)
    }

    /// How the joints of [`RobotModel::solve_legs_unchecked`] change as the base moves in
    /// odom x and in y with the soles held: `[d q / d x, d q / d y]` (per metre), the legs'
    /// analytic Jacobian at that pose.
    pub fn base_shift_jacobian(
        &self,
        base: &Point3<Odom>,
        soles: &[Point3<Odom>; 2],
    ) -> Result<[[f64; DRIVEN_JOINTS]; 2], BodyError> {
        let soles = soles.map(Motion::at_rest);
        let mut out = [[0.0; DRIVEN_JOINTS]; 2];
        for (axis, rates) in out.iter_mut().enumerate() {
            let mut v = Vector::<Odom>::default();
            v.coords[axis] = 1.0;
            let moving = Motion {
                p: *base,
                v,
                a: Vector::default(),
            };
            *rates = self.solve_legs_unchecked(&moving, &soles)?.qd;
        }
        Ok(out)
    }

    /// Clamps joint targets into the URDF limits: positions to the range (with the velocity
    /// and acceleration of a clamped joint set to zero), velocities to the velocity limit.
    /// Returns how many joints had to be changed.
    pub fn clamp_to_limits(&self, t: &mut JointTargets) -> usize {
        let mut changed = 0;
        for (j, info) in self.joints.iter().enumerate() {
            let mut c = false;
            if !t.q[j].is_finite() {
                t.q[j] = 0.5 * (info.lower + info.upper);
                t.qd[j] = 0.0;
                t.qdd[j] = 0.0;
                c = true;
            }
            if t.q[j] < info.lower || t.q[j] > info.upper {
                t.q[j] = t.q[j].clamp(info.lower, info.upper);
                t.qd[j] = 0.0;
                t.qdd[j] = 0.0;
                c = true;
            }
            if !t.qd[j].is_finite() || t.qd[j].abs() > info.velocity {
                t.qd[j] = if t.qd[j].is_finite() {
                    t.qd[j].clamp(-info.velocity, info.velocity)
                } else {
                    0.0
                };
                t.qdd[j] = 0.0;
                c = true;
            }
            if !t.qdd[j].is_finite() {
                t.qdd[j] = 0.0;
                c = true;
            }
            changed += usize::from(c);
        }
        changed
    }
}
