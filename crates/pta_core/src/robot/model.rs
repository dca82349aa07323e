//! The robot model built from a URDF: the link tree with masses and centres of mass, the two
//! legs the walker drives (with the lengths the analytic IK needs), joint limits, and the sole
//! and force-sensor geometry. Nothing about a particular robot is written here.

use super::leg::LegGeometry;
use crate::frames::{Side, Sole};
use nalgebra::{Rotation3, Vector3};
use std::sync::Arc;

/// Why a URDF cannot drive the walker.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: not a valid URDF: {reason}")]
    Parse { file: String, reason: String },
    #[error("{file}: link {link:?} ({role}) is not in the URDF")]
    MissingLink {
        file: String,
        link: String,
        role: &'static str,
    },
    #[error("{file}: joint {joint:?} ({role}) is not in the URDF")]
    MissingJoint {
        file: String,
        joint: String,
        role: &'static str,
    },
    #[error("{file}: the URDF tree is rooted at {found:?}, but robot.base_link is {expected:?}")]
    Root {
        file: String,
        expected: String,
        found: String,
    },
    #[error("{file}: {reason}")]
    Tree { file: String, reason: String },
    #[error("{file}: joint {joint:?} must be revolute with limits: {reason}")]
    Joint {
        file: String,
        joint: String,
        reason: String,
    },
    #[error("{file}: {leg} leg: {reason}")]
    Leg {
        file: String,
        leg: Side,
        reason: String,
    },
    #[error("{file}: link {link:?}: {reason}")]
    Link {
        file: String,
        link: String,
        reason: String,
    },
}

/// How a link is attached to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attachment {
    /// Rigidly, or by a joint the walker does not drive (held at its zero position).
    Fixed,
    /// By a revolute joint the walker drives: index into the model's driven joints.
    Revolute { joint: usize, axis: Vector3<f64> },
}

/// A link of the tree, in an order where every parent comes before its children.
#[derive(Clone, Debug)]
pub struct Link {
    pub name: Arc<str>,
    pub parent: Option<usize>,
    /// Transform from the parent link's frame to this link's joint frame (URDF joint origin).
    pub origin_xyz: Vector3<f64>,
    pub origin_rot: Rotation3<f64>,
    pub attachment: Attachment,
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub com: Vector3<f64>,
}

/// A joint the walker drives, with its URDF limits.
#[derive(Clone, Debug)]
pub struct JointInfo {
    pub name: Arc<str>,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
    /// The link this joint moves.
    pub link: usize,
}

/// An axis-aligned rectangle in a sole frame: the sole's contact area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleRect {
    pub min_x: f64,
    pub max_x: f64,
    pub min_y: f64,
    pub max_y: f64,
}

impl SoleRect {
    pub fn half_length(&self) -> f64 {
        0.5 * (self.max_x - self.min_x)
    }
    pub fn half_width(&self) -> f64 {
        0.5 * (self.max_y - self.min_y)
    }
    pub fn centre(&self) -> (f64, f64) {
        (
            0.5 * (self.min_x + self.max_x),
            0.5 * (self.min_y + self.max_y),
        )
    }
}

/// A leg the walker drives.
#[derive(Clone, Debug)]
pub struct Leg {
    pub side: Side,
    /// Driven-joint indices: hip roll, hip pitch, knee, ankle pitch, ankle roll.
    pub joints: [usize; 5],
    pub geometry: LegGeometry,
    /// The sole frame's link index.
    pub sole_link: usize,
    pub sole: SoleRect,
    /// Force-sensor positions in the sole frame, in the parameter order.
    pub sensors: Vec<crate::frames::Point3<Sole>>,
}

/// Everything the walker knows about the robot.
#[derive(Clone, Debug)]
pub struct RobotModel {
    pub name: String,
    /// The file the model came from (for messages).
    pub source: String,
    pub links: Vec<Link>,
    /// The driven joints: left leg then right leg, pelvis to foot.
    pub joints: Vec<JointInfo>,
    /// Left and right leg.
    pub legs: [Leg; 2],
    pub total_mass: f64,
}

impl RobotModel {
    /// Index of a link by name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| &*l.name == name)
    }

    pub fn leg(&self, side: Side) -> &Leg {
        &self.legs[side.index()]
    }

    /// Names of the driven joints, in the order of every joint vector of this crate.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| &*j.name)
    }

    /// Lateral distance between the two sole frames in the zero pose.
    pub fn foot_separation(&self) -> f64 {
        let l = self.legs[0].geometry.hip.y;
        let r = self.legs[1].geometry.hip.y;
        (l - r).abs()
    }
}
