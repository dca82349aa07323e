//! The legged odometry as ROS messages: `sensor_msgs/JointState` onto the model's joint order,
//! and the estimate as `/tf` (`odom -> base_link`, the planned sole targets if asked for) and
//! `nav_msgs/Odometry`. No DDS.

use crate::msgs::{
    Covariance, Header, JointState, Odometry, Point, Pose, PoseWithCovariance, Quaternion,
    TFMessage, Time, Transform, TransformStamped, Twist, TwistWithCovariance, Vector3,
};
use pta_core::{OdometryEstimate, RobotModel, Status, DRIVEN_JOINTS};

/// Why a JointState message is not used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum JointStateReject {
    #[error("{names} names but {positions} positions")]
    Lengths { names: usize, positions: usize },
    #[error("no position for joint {0}")]
    Missing(String),
    #[error("joint {name}: position {value} is not finite")]
    NotFinite { name: String, value: f64 },
}

/// The positions of the model's driven joints (model order) in a JointState message, which
/// may name them in any order and name other joints too.
pub fn joint_positions(
    model: &RobotModel,
    msg: &JointState,
) -> Result<[f64; DRIVEN_JOINTS], JointStateReject> {
    if msg.position.len() != msg.name.len() {
        return Err(JointStateReject::Lengths {
            names: msg.name.len(),
            positions: msg.position.len(),
        });
    }
    let mut q = [0.0; DRIVEN_JOINTS];
    for (slot, j) in q.iter_mut().zip(&model.joints) {
        let k = msg
            .name
            .iter()
            .position(|n| n.as_str() == &*j.name)
            .ok_or_else(|| JointStateReject::Missing(j.name.to_string()))?;
        let v = msg.position[k];
        if !v.is_finite() {
            return Err(JointStateReject::NotFinite {
                name: j.name.to_string(),
                value: v,
            });
        }
        *slot = v;
    }
    Ok(q)
}

fn quaternion(e: &OdometryEstimate) -> Quaternion {
    let q = &e.pose.rotation;
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

/// `/tf` of one tick: `odom_frame -> base_frame`, and with `sole_targets` the walker's planned
/// soles as `<sole frame>_target` under `odom_frame` (the walker keeps them flat, no yaw).
pub fn tf_message(
    now: Time,
    odom_frame: &str,
    base_frame: &str,
    e: &OdometryEstimate,
    sole_targets: Option<(&Status, [&str; 2])>,
) -> TFMessage {
    let header = Header {
        stamp: now,
        frame_id: odom_frame.to_string(),
    };
    let p = e.pose.position;
    let mut transforms = vec![TransformStamped {
        header: header.clone(),
        child_frame_id: base_frame.to_string(),
        transform: Transform {
            translation: Vector3 {
                x: p.x(),
                y: p.y(),
                z: p.z(),
            },
            rotation: quaternion(e),
        },
    }];
    if let Some((status, names)) = sole_targets {
        for (foot, name) in status.targets.feet.iter().zip(names) {
            transforms.push(TransformStamped {
                header: header.clone(),
                child_frame_id: format!("{name}_target"),
                transform: Transform {
                    translation: Vector3 {
                        x: foot.p.x(),
                        y: foot.p.y(),
                        z: foot.p.z(),
                    },
                    rotation: Quaternion::default(),
                },
            });
        }
    }
    TFMessage { transforms }
}

/// `nav_msgs/Odometry` of the estimate: pose in `odom_frame`, twist in `base_frame`.
pub fn odometry_message(
    now: Time,
    odom_frame: &str,
    base_frame: &str,
    e: &OdometryEstimate,
) -> Odometry {
    let p = e.pose.position;
    let v = |x: [f64; 3]| Vector3 {
        x: x[0],
        y: x[1],
        z: x[2],
    };
    Odometry {
        header: Header {
            stamp: now,
            frame_id: odom_frame.to_string(),
        },
        child_frame_id: base_frame.to_string(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: p.x(),
                    y: p.y(),
                    z: p.z(),
                },
                orientation: quaternion(e),
            },
            covariance: Covariance(e.pose_covariance),
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: v(e.linear.into()),
                angular: v(e.angular.into()),
            },
            covariance: Covariance(e.twist_covariance),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_states_in_any_order_with_extra_joints() {
        let model = crate::bridge::load_model(&crate::bridge::params::bundled().unwrap()).unwrap();
        let mut names: Vec<String> = model.joint_names().map(String::from).collect();
        names.reverse();
        names.push("head_pan".into());
        let position: Vec<f64> = (0..names.len()).map(|i| i as f64 * 0.01).collect();
        let msg = JointState {
            name: names.clone(),
            position: position.clone(),
            ..JointState::default()
        };
        let q = joint_positions(&model, &msg).unwrap();
        for (i, n) in model.joint_names().enumerate() {
            let k = names.iter().position(|x| x == n).unwrap();
            assert_eq!(q[i], position[k]);
        }
        let mut short = msg.clone();
        short.position.pop();
        assert!(matches!(
            joint_positions(&model, &short),
            Err(JointStateReject::Lengths { .. })
        ));
        let mut nan = msg.clone();
        nan.position[0] = f64::NAN;
        assert!(matches!(
            joint_positions(&model, &nan),
            Err(JointStateReject::NotFinite { .. })
        ));
        let mut missing = msg;
        missing.name[0] = "other".into();
        assert!(matches!(
            joint_positions(&model, &missing),
            Err(JointStateReject::Missing(_))
        ));
    }
}
