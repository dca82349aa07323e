//! Legged odometry: where `base_link` is in `odom`, from the stance foot held fixed on the
//! ground and the forward kinematics of the leg joints (the commanded ones, or the measured
//! ones when a joint-state source is live).
//!
//! Model. The stance sole does not slip: its pose in odom (the anchor) stays where it was when
//! it became the stance foot, and the base is `anchor * inverse(base -> stance sole)` with the
//! kinematics of this tick's joints. The anchor passes to the other foot when it lands (the
//! walker's single support on one side gives way to double support: the landed sole takes the
//! anchor while the old stance foot still stands flat under the full weight), or when single
//! support begins on the other side without that; the new anchor is the pose the kinematics
//! give the sole then, laid flat on the ground (its roll and pitch dropped, its yaw and height
//! kept).
//! The first anchor is the walker's own sole target, so with the commanded joints the estimate
//! is the walker's planned hip (its IK inverted by the FK). The twist is the change of pose
//! over the tick, in `base_link` (nav_msgs/Odometry's convention for the twist).
//!
//! Covariance (a model, not a measurement, see [`CovarianceModel`]): the pose's x/y/z/yaw
//! variances grow with each change of stance foot in proportion to how far the anchor moved;
//! roll and pitch have a constant variance (the walker keeps the base upright; there is no IMU
//! here to say otherwise).
//!
//! Pure and allocation-free per update: the kinematics buffers are made once.

use crate::frames::{Odom, Point3, Side, Support};
use crate::robot::{Kinematics, RobotModel, DRIVEN_JOINTS};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The pose of `base_link` in odom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasePose {
    pub position: Point3<Odom>,
    pub rotation: UnitQuaternion<f64>,
}

impl BasePose {
    fn from_isometry(iso: &Isometry3<f64>) -> BasePose {
        BasePose {
            position: Point3::from_coords(iso.translation.vector),
            rotation: iso.rotation,
        }
    }
}

/// The growth of the pose uncertainty per change of stance foot, as standard deviations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CovarianceModel {
    /// Horizontal error per metre the anchor moved (x and y alike) [m/m].
    pub xy_per_metre: f64,
    /// Vertical error per change of stance [m].
    pub z_per_step: f64,
    /// Yaw error per change of stance [rad].
    pub yaw_per_step: f64,
    /// Roll and pitch (constant) [rad].
    pub roll_pitch: f64,
    /// Linear velocity (constant) [m/s].
    pub linear_velocity: f64,
    /// Angular velocity (constant) [rad/s].
    pub angular_velocity: f64,
}

impl Default for CovarianceModel {
    /// Sized to bound the drift measured in the simulator (README, Legged odometry): 5 % of
    /// the distance walked horizontally, 2 mm and 0.005 rad of yaw per step.
    fn default() -> Self {
        CovarianceModel {
            xy_per_metre: 0.05,
            z_per_step: 0.002,
            yaw_per_step: 0.005,
            roll_pitch: 0.02,
            linear_velocity: 0.01,
            angular_velocity: 0.05,
        }
    }
}

/// One update's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryEstimate {
    pub time: f64,
    pub pose: BasePose,
    /// Linear and angular velocity of the base, in the base frame.
    pub linear: Vector3<f64>,
    pub angular: Vector3<f64>,
    /// Row-major 6x6 covariances (x, y, z, roll, pitch, yaw) of the pose and of the twist.
    pub pose_covariance: [f64; 36],
    pub twist_covariance: [f64; 36],
    /// The foot held fixed, and how many times the stance foot changed.
    pub stance: Side,
    pub stance_changes: u32,
}

/// The estimator: fed one joint vector per tick.
#[derive(Clone, Debug)]
pub struct LeggedOdometry {
    kin: Kinematics,
    sole_links: [usize; 2],
    model: CovarianceModel,
    /// The stance foot and its pose in odom.
    anchor: Option<(Side, Isometry3<f64>)>,
    last: Option<(f64, Isometry3<f64>)>,
    last_support: Option<Support>,
    var_xy: f64,
    var_z: f64,
    var_yaw: f64,
    stance_changes: u32,
    estimate: Option<OdometryEstimate>,
}

impl LeggedOdometry {
    pub fn new(model: &RobotModel) -> LeggedOdometry {
        LeggedOdometry {
            kin: Kinematics::new(model),
            sole_links: [model.legs[0].sole_link, model.legs[1].sole_link],
            model: CovarianceModel::default(),
            anchor: None,
            last: None,
            last_support: None,
            var_xy: 0.0,
            var_z: 0.0,
            var_yaw: 0.0,
            stance_changes: 0,
            estimate: None,
        }
    }

    /// Starts again: the next update anchors at the soles it is given.
    pub fn reset(&mut self) {
        self.anchor = None;
        self.last = None;
        self.last_support = None;
        self.var_xy = 0.0;
        self.var_z = 0.0;
        self.var_yaw = 0.0;
        self.stance_changes = 0;
        self.estimate = None;
    }

    /// The last estimate.
    pub fn estimate(&self) -> Option<&OdometryEstimate> {
        self.estimate.as_ref()
    }

    /// The sole of `side` relative to the base for the joints of the last update.
    fn base_to_sole(&self, side: Side) -> Isometry3<f64> {
        let f = &self.kin.frames[self.sole_links[side.index()]];
        Isometry3::from_parts(
            Translation3::from(f.p),
            UnitQuaternion::from_rotation_matrix(&f.r),
        )
    }

    /// One tick: `t` the walker's time, `support` its support, `q` the joint positions in the
    /// model's joint order, `soles` where the walker puts the soles in odom (used only for the
    /// first anchor).
    pub fn update(
        &mut self,
        model: &RobotModel,
        t: f64,
        support: Support,
        q: &[f64; DRIVEN_JOINTS],
        soles: [Point3<Odom>; 2],
    ) -> &OdometryEstimate {
        self.kin.update_positions(model, Vector3::zeros(), q);
        // The foot that carries the robot from now on: the one that just landed, or the one
        // single support is on.
        let carrying = match (self.last_support, support) {
            (Some(Support::Single(was)), Support::Both) => Support::Single(was.other()),
            (_, s) => s,
        };
        self.last_support = Some(support);
        let (stance, anchor) = match (self.anchor, carrying) {
            (None, s) => {
                let side = match s {
                    Support::Single(side) => side,
                    Support::Both => Side::Left,
                };
                let a = Isometry3::from_parts(
                    Translation3::from(soles[side.index()].coords),
                    UnitQuaternion::identity(),
                );
                (side, a)
            }
            (Some((cur, a)), Support::Single(side)) if side != cur => {
                // The other foot carries the robot now: anchor it where this tick's kinematics
                // put it (the base still held by the old stance foot), flat on the ground.
                let base = a * self.base_to_sole(cur).inverse();
                let sole = base * self.base_to_sole(side);
                let (_, _, yaw) = sole.rotation.euler_angles();
                let new = Isometry3::from_parts(
                    sole.translation,
                    UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
                );
                let moved = new.translation.vector - a.translation.vector;
                let m = &self.model;
                self.var_xy += (m.xy_per_metre * moved.xy().norm()).powi(2);
                self.var_z += m.z_per_step.powi(2);
                self.var_yaw += m.yaw_per_step.powi(2);
                self.stance_changes += 1;
                (side, new)
            }
            (Some(cur), _) => cur,
        };
        self.anchor = Some((stance, anchor));
        let base = anchor * self.base_to_sole(stance).inverse();
        let (linear, angular) = match self.last {
            Some((t0, prev)) if t > t0 => {
                let dt = t - t0;
                let v =
                    base.rotation.inverse() * (base.translation.vector - prev.translation.vector);
                let rel = prev.rotation.inverse() * base.rotation;
                (v / dt, rel.scaled_axis() / dt)
            }
            _ => (Vector3::zeros(), Vector3::zeros()),
        };
        self.last = Some((t, base));
        let m = &self.model;
        let rp = m.roll_pitch.powi(2);
        let mut pose_cov = [0.0; 36];
        for (i, v) in [self.var_xy, self.var_xy, self.var_z, rp, rp, self.var_yaw]
            .into_iter()
            .enumerate()
        {
            pose_cov[i * 7] = v;
        }
        let mut twist_cov = [0.0; 36];
        let (lv, av) = (m.linear_velocity.powi(2), m.angular_velocity.powi(2));
        for (i, v) in [lv, lv, lv, av, av, av].into_iter().enumerate() {
            twist_cov[i * 7] = v;
        }
        self.estimate.insert(OdometryEstimate {
            time: t,
            pose: BasePose::from_isometry(&base),
            linear,
            angular,
            pose_covariance: pose_cov,
            twist_covariance: twist_cov,
            stance,
            stance_changes: self.stance_changes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{bundled_model, bundled_params};
    use crate::Walker;
    use std::sync::Arc;

    /// With the commanded joints the estimate is the walker's own hip target (IK inverted by
    /// the FK), through every change of stance foot of a walk of four steps.
    #[test]
    fn commanded_joints_give_the_planned_hip() {
        let mut params = bundled_params().expect("params");
        params.command.walk_on_start = true;
        params.command.steps = 4;
        let model = Arc::new(bundled_model(&params).expect("model"));
        let mut w = Walker::new(model.clone(), params.clone(), 0.0).expect("walker");
        w.walk_steps(
            crate::StepCommand {
                length: params.gait.step_length,
                lateral: 0.0,
            },
            4,
        );
        let mut odo = LeggedOdometry::new(&model);
        let dt = params.control_period();
        let mut worst: f64 = 0.0;
        let mut changes = 0;
        for k in 0..(20.0 / dt) as usize {
            let t = k as f64 * dt;
            let s = w.tick(t).clone();
            let e = odo.update(
                &model,
                t,
                s.support,
                &s.joints.q,
                [s.targets.feet[0].p, s.targets.feet[1].p],
            );
            worst = worst.max((e.pose.position.coords - s.targets.hip.p.coords).norm());
            assert!(e.pose.rotation.angle() < 1e-9, "the base stays upright");
            changes = e.stance_changes;
        }
        assert!(changes >= 3, "{changes} changes of stance foot");
        assert!(worst < 1e-9, "estimate {worst} m from the planned hip");
        let e = odo.estimate().expect("estimate");
        assert!(e.pose.position.x() > 0.3, "walked {}", e.pose.position.x());
        assert!(e.pose_covariance[0] > 0.0 && e.pose_covariance[35] > 0.0);
    }

    /// A stance foot that is held fixed while the joints move: the base moves by the
    /// kinematics, and the twist is the finite difference in the base frame.
    #[test]
    fn twist_is_the_change_of_pose_in_the_base_frame() {
        let params = bundled_params().expect("params");
        let model = bundled_model(&params).expect("model");
        let mut odo = LeggedOdometry::new(&model);
        let mut q = [0.0; DRIVEN_JOINTS];
        q[2] = 0.4; // left knee
        q[1] = -0.2;
        q[3] = -0.2;
        let soles = [Point3::new(0.0, 0.056, 0.0), Point3::new(0.0, -0.056, 0.0)];
        let a = odo
            .update(&model, 0.0, Support::Single(Side::Left), &q, soles)
            .pose;
        q[1] -= 0.01;
        q[3] += 0.01;
        let e = *odo.update(&model, 0.01, Support::Single(Side::Left), &q, soles);
        let d = e.pose.rotation.inverse() * (e.pose.position.coords - a.position.coords) / 0.01;
        assert!((e.linear - d).norm() < 1e-12);
        assert!(e.linear.norm() > 0.0);
        assert_eq!(e.stance_changes, 0);
        assert_eq!(e.pose_covariance[0], 0.0, "no step, no growth");
    }
}
