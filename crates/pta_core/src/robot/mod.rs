//! The robot, built from its URDF: link tree, masses, leg chains and limits, sole and sensor
//! geometry ([`model`]); forward kinematics over the tree ([`kinematics`]); closed-form leg
//! IK ([`leg`]) and both legs together within the limits ([`body`]). Pure: the only I/O is
//! reading the URDF file when asked to.

pub mod body;
pub mod kinematics;
pub mod leg;
pub mod model;
pub mod statics;
mod urdf;

pub use body::{BodyError, JointTargets, PlanningLimits, DRIVEN_JOINTS};
pub use kinematics::{check_limits, Kinematics, LimitError, LinkFrame};
pub use leg::{LegGeometry, LegIkError, LegJoints};
pub use model::{JointInfo, Leg, ModelError, RobotModel, SoleRect};
