//! pta_walker: walking trajectories for small bipeds after Cuevas, Zaldivar, Perez-Cisneros and
//! Ramirez, "Polynomial Trajectory Algorithm for a Biped Robot".
//!
//! The walking core is pure and deterministic: time and inputs are arguments.
//! * [`gait`]: Hermite segments, the PTA phases, the step sequence (math only).
//! * [`robot`]: the model built from the URDF, forward kinematics, closed-form leg IK.
//! * [`zmp`]: model ZMP, centre of pressure, support polygon, stability margin.
//! * [`walker`]: the per-tick controller: state machine, sensor feedback, setpoint window.
//! * [`params`]: the node's parameters, typed and validated.
//! * [`offline`]: an open-loop walk sampled tick by tick (the `plan` command).
//! * [`record`]: rosbag2 (MCAP) recording, off the control thread.
//! * [`replay`]: a recorded bag's inputs through the walking core, outputs compared.
//! * [`report`]: plots and a summary of a recorded bag.
//! * [`ros_args`]: ROS 2 conventions, pure: `--ros-args`, names and remaps, parameter files.
//! * [`ros`]: the only code that touches DDS, clocks and the process: the ROS 2 node.

pub mod frames;
pub mod gait;
pub mod offline;
pub mod params;
pub mod record;
pub mod replay;
pub mod report;
pub mod robot;
pub mod ros;
pub mod ros_args;
pub mod walker;
pub mod zmp;

pub use frames::{Side, Support};
pub use params::{ParamError, ParamValue, Params};
pub use robot::{ModelError, RobotModel};
pub use walker::Walker;
