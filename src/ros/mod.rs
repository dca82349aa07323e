//! The only code that knows DDS: command line, names, messages, QoS, parameters, clock and
//! the node runtime. See `design.md` §5 for the interface this implements.

pub mod args;
pub mod clock;
pub mod msgs;
pub mod node;
pub mod param_services;
pub mod params;
pub mod qos;
pub mod runtime;
