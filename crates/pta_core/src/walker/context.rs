//! What a tick hands to the modes and the planner: its inputs, borrowed read-only, and the
//! state outside the mode that they may change.

use super::contact::Contact;
use super::events::{Counters, Event};
use super::plan::Planner;
use super::request::Request;
use crate::config::{GaitParams, Params};
use crate::robot::{Kinematics, RobotModel};

/// The tick's inputs.
pub struct TickContext<'a> {
    /// The tick's time (the walker's time base).
    pub t: f64,
    pub model: &'a RobotModel,
    /// The parameters in effect (staged gait changes already applied where due).
    pub params: &'a Params,
    /// The gait the search for the next step is made for: the staged one, if any.
    pub next_gait: &'a GaitParams,
    /// The sensor state as updated for this tick.
    pub sensors: &'a Contact,
}

/// What the modes and the planner may change besides the mode itself.
pub struct TickState<'a> {
    /// The phases planned so far and the step-design searches.
    pub plan: &'a mut Planner,
    /// The walking request (a walk that finds no ground ends it; planned steps count down).
    pub request: &'a mut Request,
    /// Scratch kinematics for the design search.
    pub kin: &'a mut Kinematics,
    pub counters: &'a mut Counters,
    pub events: &'a mut Vec<Event>,
}
