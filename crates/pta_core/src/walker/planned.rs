//! The window's reusable points: a point as the plan gives it, with the derivatives that
//! carry the feedback hip offset to it, kept between windows while the plan at its time is
//! unchanged.

use crate::gait::hermite::Sample;
use crate::robot::{BodyError, JointTargets, DRIVEN_JOINTS};

/// A window point as the plan gives it, before the feedback offset, the servo sag and the
/// rate limits: its joint setpoint and servo-sag offset, and how both change with the feedback
/// hip offset (the legs' Jacobian; a finite difference of the statics), computed once and
/// reused by the windows after while the plan at its time is unchanged (same phase revision,
/// period and stiffness). Each window adds the feedback offset at the point's time through
/// those derivatives: the offset is re-planned every tick in single support, and a point that
/// had to be computed again for it would make every window a full recomputation. What
/// computing it counted is counted again at each reuse, so the stream and the counters are
/// those of a full recomputation, bit for bit.
#[derive(Clone, Debug)]
pub(super) struct PlannedPoint {
    /// Grid index: the point is at `grid * dt`.
    pub(super) grid: f64,
    /// Revision of the timeline phase it was evaluated from.
    pub(super) revision: u64,
    pub(super) joints: JointTargets,
    /// d joints / d (hip offset x, y) [rad/m]; zero for a point held from the one before, and
    /// while the feedback is off with its offset at zero ([`PlannedKey`]'s `derivatives`).
    pub(super) jac: [[f64; DRIVEN_JOINTS]; 2],
    /// Servo-sag offset (unused without a stiffness).
    pub(super) offset: [f64; DRIVEN_JOINTS],
    /// d offset / d (hip offset x, y) [rad/m] (zero where `jac` is).
    pub(super) offset_jac: [[f64; DRIVEN_JOINTS]; 2],
    /// The fault when the IK had to be clamped.
    pub(super) clamped: Option<BodyError>,
}

impl PlannedPoint {
    /// The joints and the servo-sag offset with the hip offset by `o` (x, y).
    pub(super) fn shifted(&self, o: &[Sample; 2]) -> (JointTargets, [f64; DRIVEN_JOINTS]) {
        let (mut j, mut offset) = (self.joints, self.offset);
        for ((col, ocol), s) in self.jac.iter().zip(&self.offset_jac).zip(o) {
            for i in 0..DRIVEN_JOINTS {
                j.q[i] += col[i] * s.p;
                j.qd[i] += col[i] * s.v;
                j.qdd[i] += col[i] * s.a;
                offset[i] += ocol[i] * s.p;
            }
        }
        (j, offset)
    }
}

/// Hip shift of the finite difference that gives the servo sag's derivative [m]: about the
/// feedback's bound, so that the linear term is the secant over the range it is used on.
pub(super) const SAG_STEP: f64 = 0.005;

/// What every planned point of a window was computed with besides its phase.
#[derive(Clone, Debug)]
pub(super) struct PlannedKey {
    pub(super) dt: f64,
    pub(super) stiffness: f64,
    /// Whether the points carry the derivatives (not needed while the feedback is off and its
    /// offset zero).
    pub(super) derivatives: bool,
}

impl PlannedKey {
    pub(super) fn matches(&self, other: &PlannedKey) -> bool {
        self.dt.to_bits() == other.dt.to_bits()
            && self.stiffness.to_bits() == other.stiffness.to_bits()
            && self.derivatives == other.derivatives
    }
}

/// The last window's planned point `g` if it was computed from the phase revision `revision`.
pub(super) fn find(planned: &[PlannedPoint], g: f64, revision: u64) -> Option<&PlannedPoint> {
    let i = planned.binary_search_by(|p| p.grid.total_cmp(&g)).ok()?;
    Some(&planned[i]).filter(|p| p.revision == revision)
}

/// The inputs of one servo-sag evaluation, bit for bit: the base, the joints, the soles, the
/// load shares and the stiffness. The next point's sag, solved exactly in one window, is the
/// sag "now" of the next tick when the inputs are the same (the feedback offset is re-planned
/// C1, from its position then): kept under this key, it is reused only on an exact match.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct SagKey([u64; 3 + DRIVEN_JOINTS + 6 + 2 + 1]);

impl SagKey {
    pub(super) fn new(
        hip: &nalgebra::Vector3<f64>,
        q: &[f64; DRIVEN_JOINTS],
        soles: &[nalgebra::Vector3<f64>; 2],
        load: [f64; 2],
        stiffness: f64,
    ) -> SagKey {
        let values = hip
            .iter()
            .chain(q)
            .chain(soles.iter().flat_map(|s| s.iter()))
            .chain(&load)
            .chain(std::iter::once(&stiffness));
        let mut key = [0; 3 + DRIVEN_JOINTS + 6 + 2 + 1];
        for (k, v) in key.iter_mut().zip(values) {
            *k = v.to_bits();
        }
        SagKey(key)
    }
}
