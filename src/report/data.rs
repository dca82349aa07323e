//! What a report is made of: the bag's contents reduced for the plots and the summary, and why
//! no report could be written.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

use crate::msgs::DiagnosticArray;
use crate::replay::ReplayError;

/// Why no report could be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{0}")]
    Bag(#[from] ReplayError),
    #[error("{0}")]
    Read(#[from] rosbag2_mcap::RecordError),
    #[error("{path}: {reason}")]
    Output { path: PathBuf, reason: String },
    #[error("{path}: {reason}")]
    Empty { path: PathBuf, reason: String },
}

/// One `~/state` message, reduced.
#[derive(Debug, Clone, Copy)]
pub struct StateSample {
    pub t: f64,
    pub phase: u8,
    pub support: u8,
    pub step: u32,
    pub time_in_phase: f64,
    pub phase_duration: f64,
    pub live: bool,
    pub contact: bool,
    pub zmp_measured: [f64; 2],
    pub zmp_model: [f64; 2],
    pub margin: f64,
    pub model_margin: f64,
    pub hip: [f64; 3],
    pub feet: [[f64; 3]; 2],
}

/// A touchdown derived from the state stream (see the module docs).
#[derive(Debug, Clone, Serialize)]
pub struct TouchdownEvent {
    pub foot: &'static str,
    pub t_s: f64,
    pub kind: &'static str,
    pub step: u32,
    /// Seconds into the single support at contact (or at its end without contact).
    pub time_in_swing_s: f64,
    pub planned_swing_s: f64,
}

/// A place a foot stood: its sole rectangle in odom (min x, max x, min y, max y).
#[derive(Debug, Clone, Copy)]
pub struct Footprint {
    pub side: usize,
    pub rect: [f64; 4],
}

/// Everything read from the bag that the plots and the summary use.
#[derive(Debug, Clone, Default)]
pub struct BagData {
    pub states: Vec<StateSample>,
    pub joint_names: Vec<String>,
    /// (t, positions) of the first point of every trajectory window.
    pub joints: Vec<(f64, Vec<f64>)>,
    /// (t, array) of every `/diagnostics` message.
    pub diagnostics: Vec<(f64, DiagnosticArray)>,
    pub counts: BTreeMap<String, u64>,
    pub forces: SoleForces,
    pub parameter_changes: u64,
    pub undecodable: u64,
    pub first_ns: Option<u64>,
}

/// Total force on each sole as the node took it: per side, (t, sum of the last sample taken
/// at that tick).
pub type SoleForces = [Vec<(f64, f64)>; 2];
