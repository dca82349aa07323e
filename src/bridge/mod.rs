//! Between ROS and the walking core, with no DDS: the ROS parameter table and parameter files
//! onto the core's configuration, the robot model a node loads, and the walker as the
//! runtime's controller (cmd_vel, walk-on-start, the restart on a backward clock jump), which
//! the node and `pta_walker replay` share; and what to say about another node with the node's
//! name in the graph (`name_clash`).

pub mod controller;
pub mod generator_gate;
pub mod markers;
pub mod name_clash;
pub mod odometry;
pub mod param_table;
pub mod params;
pub mod robot;
pub mod walker_controller;

pub use controller::{Controller, Inputs, Latest, Outputs, TickInfo};
pub use param_table::{ParamSet, ParamSpec, ParamTable, Validator};
pub use params::{LoadError, BUNDLED_PARAMS, DEFAULT_NODE_FQN};
pub use robot::{load_model, BUNDLED_URDF};
pub use walker_controller::{CollectLog, WalkerController, WalkerLog};
