//! The only code that knows DDS: command line, names, messages, QoS, parameters, clock and
//! the node runtime. See `design.md` §5 for the interface this implements.
//!
//! | module | what | I/O |
//! |---|---|---|
//! | [`crate::ros_args`] (top level, pure) | `--ros-args` (rcl-compatible), name expansion and remapping, params-file YAML | none (files read only by `RosArgs::load_parameter_overrides`) |
//! | [`msgs`] | serde structs of every message used, with their ROS type names | none |
//! | [`qos`] | the QoS of every topic | none |
//! | [`params`] | parameter descriptors, values and change rules | none |
//! | [`clock`] | sim clock, tick grid, wall/sim ticker with timing statistics | sleeps |
//! | [`logging`] | the `log` backend: dependencies' records to stderr and `/rosout`, rate-limited | a thread |
//! | [`node`] | participant, node, topics, `/rosout`, `/clock`, executor thread | DDS |
//! | [`param_services`] | the six parameter services and `/parameter_events` | DDS |
//! | [`runtime`] | the fixed-rate loop around a pure [`runtime::Controller`] | DDS |
//! | [`walker_node`] | the pta_walker node: the walker as the runtime's controller | through the above |
//!
//! Building a node (as [`walker_node::run`] does; `tests/python/test_node.py` drives the
//! result over DDS):
//!
//! ```text
//! let (ros, rest) = ros_args::parse_args(std::env::args())?;      // rest goes to clap
//! let stop = runtime::Shutdown::install()?;                      // SIGINT/TERM/HUP/QUIT
//! let cfg = runtime::RuntimeConfig::default();                   // control.rate_hz etc.
//! let mut specs = cfg.param_specs();
//! specs.extend(my_specs());                                      // ParamSpec: description, range
//! let node = node::RosNode::new(node::NodeSetup {
//!     name: "pta_walker".into(), namespace: "/".into(), ros_args: ros,
//!     params: specs, validator: Some(Box::new(my_validator)),   // whole-set check
//! })?;
//! let mut rt = runtime::Runtime::new(node, cfg)?;                // topics of design.md §5
//! rt.run(&mut my_controller, &stop);                             // until a signal
//! ```

pub mod clock;
pub mod logging;
pub mod msgs;
pub mod node;
pub mod param_services;
pub mod params;
pub mod qos;
pub mod runtime;
pub mod walker_node;
