//! pta_walker: the ROS 2 node around the walking core [`pta_core`], and its offline tools.
//!
//! * [`bridge`]: ROS parameters and parameter files onto the core's configuration, the robot
//!   model a node loads, the walker as the runtime's controller. No DDS.
//! * [`msgs`]: the ROS message types the node uses, and their CDR encoding.
//! * [`ros`]: the only code that touches DDS, clocks and the process: the ROS 2 node.
//! * [`offline`]: an open-loop walk sampled tick by tick (the `plan` command).
//! * [`replay`]: a recorded bag's inputs through the walking core, outputs compared.
//! * [`report`]: plots and a summary of a recorded bag.
//!
//! The command-line and parameter-file grammar is the crate [`ros_args`]; bags are
//! [`rosbag2_mcap`]'s.

pub mod bridge;
pub mod msgs;
pub mod offline;
pub mod replay;
pub mod report;
pub mod ros;

pub use pta_core::{ConfigError, Params, RobotModel, Side, Support, Walker};
