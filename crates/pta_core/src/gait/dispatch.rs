//! Which generator plans the hip's pattern of a step ([`hip_pattern`]), and what each holds
//! while it plans ([`working_state_bytes`]): the one place that knows all five.

use super::generator::{HipPattern, StepFrame};
use super::trajectory::Axis;
use crate::config::Generator;

/// The hip's x and y for one step by `generator`, or None for PTA (whose pattern the planner
/// has made already).
pub fn hip_pattern(generator: Generator, frame: &StepFrame) -> Option<HipPattern> {
    match generator {
        Generator::Pta => None,
        Generator::OhishiIpm => Some(super::ohishi_ipm::pattern(frame)),
        Generator::ParkGcipm => Some(super::park_gcipm::pattern(frame)),
        Generator::KajitaPreview => Some(super::kajita_preview::pattern(frame)),
        Generator::VanDerPol => Some(super::vanderpol::pattern(frame)),
    }
}

/// The working state `generator`'s planning of one step holds in this implementation [bytes]
/// (`size_of` of what it computes the hip pattern from; the README's compute table): PTA its
/// boundary conditions (Eq. 16, 22-23), the pendulums their two solved boundary value problems
/// (Park's with its forcing), the preview controller its gains and reference ZMP and the
/// cart's state, the oscillator its state and its limit cycle's period, amplitude and phase.
/// The stored result, the hip's Hermite pieces, is the same type for every generator.
pub fn working_state_bytes(generator: Generator) -> usize {
    use std::mem::size_of;
    let bvp = size_of::<super::pendulum::PendulumBvp>();
    match generator {
        Generator::Pta => size_of::<super::pta::HipX>() + size_of::<super::pta::HipY>(),
        Generator::OhishiIpm => 2 * bvp,
        Generator::ParkGcipm => 2 * (bvp + size_of::<Axis>()),
        Generator::KajitaPreview => {
            size_of::<super::kajita_preview::Preview>()
                + size_of::<super::kajita_preview::ZmpReference>()
                + size_of::<nalgebra::Vector3<f64>>()
        }
        Generator::VanDerPol => size_of::<(f64, f64)>() + size_of::<(f64, f64, f64)>(),
    }
}
