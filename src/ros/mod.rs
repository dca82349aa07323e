//! The only code that knows DDS: QoS, clock, the node, its parameter services and the
//! runtime. See `design.md` §5 for the interface this implements. What it uses without DDS:
//! the command line and parameter files ([`ros_args`]), the message types ([`crate::msgs`]),
//! the parameter table and the controller interface ([`crate::bridge`]).
//!
//! | module | what | I/O |
//! |---|---|---|
//! | [`qos`] | the QoS of every topic | none |
//! | [`clock`] | sim clock, tick grid, wall/sim ticker with timing statistics | sleeps |
//! | [`logging`] | the `log` backend: dependencies' records to stderr and `/rosout`, rate-limited | a thread |
//! | [`node`] | participant, node, topics, `/rosout`, `/clock`, executor thread | DDS |
//! | [`name_watch`] | another node with this node's name in the graph (`ros_discovery_info`) | DDS |
//! | [`param_requests`] | the parameter services' answers from a decoded request and the table | none |
//! | [`param_services`] | the six parameter services and `/parameter_events` | DDS |
//! | [`realtime`] | real-time mode: SCHED_FIFO for the loop and the DDS receive thread, locked memory | syscalls |
//! | [`runtime`] | the fixed-rate loop around a pure [`crate::bridge::Controller`] | DDS |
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
pub mod error;
pub mod input_wake;
pub mod logger;
pub mod logging;
pub mod name_watch;
pub mod node;
pub mod param_requests;
pub mod param_services;
pub mod param_wire;
pub mod qos;
pub mod realtime;
pub mod runtime;
pub mod walker_node;
