//! The step sequence: where the swing foot lands, and how one step (a double support, or the
//! first weight shift, followed by a single support) is assembled from Hermite segments and the
//! PTA of [`super::pta`]. What the paper leaves open is decided here:
//!
//! * Double support of duration Td between single supports: both feet still, the hip moves by
//!   Hermite segments from the single-support end state (x_he, v_xhe, ...) to the next start
//!   state (x_hs, v_xhs, y_hs, v_yhs, ...), so every coordinate is C1 across both boundaries.
//!   The lateral weight shift happens here: the robot walks far slower than its pendulum time
//!   constant, so the CoM must already be over the stance foot when single support begins.
//! * Start from a stand: the same weight shift, from rest. Stop: a double support that ends at
//!   rest with the hip over the middle of the feet.
//! * Footsteps: the swing foot lands `length` ahead of the stance foot, at the nominal lateral
//!   separation; a lateral step moves the leading foot out by twice the lateral step and the
//!   other foot closes, so the feet never come closer than the nominal separation.
//! * Hip x in single support travels a share (`hip_travel_ratio`) of the step around a centre
//!   offset from the stance foot, with v_x = min(v_xhs, |length| / T) along the walking
//!   direction at both single-support boundaries; the centre offset, the
//!   intermediate point x_h1, the lateral shift and the sway are the free choices
//!   ([`StepDesign`]) the ZMP optimiser makes.

use super::dispatch;
pub use super::footstep::{footstep, StepCommand, StepStart};
use super::generator::{self, StepFrame};
use super::hermite::Cubic;
use super::pta::{self, Approach, HipX, HipY, HipZ, SingleSupportSpec, Swing};
use super::trajectory::{load_on, Axis, Phase, PhaseKind, Traj3, LOAD_EVEN};
use crate::config::GaitParams;
use crate::frames::Motion;
use crate::frames::{Odom, Point3, Side, Support};

/// The free choices of one step, made by the ZMP optimiser.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepDesign {
    /// Centre of the hip's single-support x travel, relative to the stance foot [m].
    pub hip_offset_x: f64,
    /// Where x_h1 lies between x_hs (0) and x_he (1).
    pub x_h1_ratio: f64,
    /// Hip y at single-support start, from the centre line towards the stance foot [m].
    pub lateral_shift: f64,
    /// y_he - y_hs, outwards [m].
    pub lateral_sway: f64,
}

/// Bounds of the free choices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignBounds {
    pub hip_offset_x: (f64, f64),
    pub x_h1_ratio: (f64, f64),
    pub lateral_shift: (f64, f64),
    pub lateral_sway: (f64, f64),
}

impl DesignBounds {
    pub fn new(gait: &GaitParams, sole_half_length: f64) -> DesignBounds {
        DesignBounds {
            hip_offset_x: (-0.6 * sole_half_length, 0.6 * sole_half_length),
            x_h1_ratio: (0.1, 0.9),
            lateral_shift: (0.0, gait.lateral_shift_max),
            lateral_sway: (0.0, gait.lateral_sway_max),
        }
    }

    /// The starting point of the search: hip centred, uniform progress, half the allowed shift,
    /// no sway.
    pub fn initial(&self, gait: &GaitParams) -> StepDesign {
        StepDesign {
            hip_offset_x: 0.0,
            x_h1_ratio: gait.tv_ratio.clamp(self.x_h1_ratio.0, self.x_h1_ratio.1),
            lateral_shift: 0.5 * (self.lateral_shift.0 + self.lateral_shift.1),
            lateral_sway: self.lateral_sway.0,
        }
    }
}

/// Hip speed along the walking direction at the single-support boundaries for a step of
/// `length`: v_xhs, but never more than the mean walking speed.
pub fn boundary_speed(gait: &GaitParams, length: f64) -> f64 {
    let period = gait.single_support_duration + gait.double_support_duration;
    gait.hip_velocity_x.min(length.abs() / period) * signum0(length)
}

fn signum0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The single-support spec of one step.
pub fn single_support_spec(
    gait: &GaitParams,
    start: &StepStart,
    cmd: StepCommand,
    separation: f64,
    design: &StepDesign,
) -> SingleSupportSpec {
    let ts = gait.single_support_duration;
    let tv = gait.tv_ratio * ts;
    let stance_pos = start.feet[start.stance.index()].end().p;
    let swing_pos = start.feet[start.stance.other().index()].end().p;
    let mut landing = footstep(start.stance, stance_pos, separation, cmd);
    landing.coords.z += start.landing_bias;
    let s = start.stance.sign();
    let v = boundary_speed(gait, cmd.length);
    let travel = gait.hip_travel_ratio * cmd.length;
    let x_hs = stance_pos.x() + design.hip_offset_x - 0.5 * travel;
    let x_he = stance_pos.x() + design.hip_offset_x + 0.5 * travel;
    let y_centre = stance_pos.y() - s * 0.5 * separation;
    let y_hs = y_centre + s * design.lateral_shift;
    // The hip keeps its height above the lower foot: at lift-off the lower of stance and swing
    // start, at touchdown the lower of stance and landing. On a step up or down both legs stay
    // bent (above the stance foot alone, the lower leg would have to reach the step's height
    // further, towards a straight knee).
    let z_hs = stance_pos.z().min(swing_pos.z()) + gait.hip_height;
    let z_he = stance_pos.z().min(landing.z()) + gait.hip_height;
    SingleSupportSpec {
        ts,
        t1: tv,
        tm: tv,
        hip_x: HipX {
            x_hs,
            v_xhs: v,
            a0: gait.hip_acceleration_x * signum0(cmd.length),
            x_h1: x_hs + design.x_h1_ratio * (x_he - x_hs),
            x_he,
            v_xhe: v,
        },
        hip_y: HipY {
            y_hs,
            v_yhs: s * gait.hip_velocity_y,
            y_he: y_hs + s * design.lateral_sway,
        },
        hip_z: HipZ {
            z_hs,
            v_zhs: 0.0,
            z_he,
            v_zhe: 0.0,
        },
        swing: Swing {
            start: swing_pos,
            end: landing,
            z_fm: swing_pos.z().max(landing.z()) + gait.swing_height,
            approach: Approach::fitted(gait.approach_height, gait.approach_speed, ts - tv),
        },
    }
}

/// One step: the double support (or first weight shift) and the single support after it.
pub fn plan_step(
    gait: &GaitParams,
    start: &StepStart,
    cmd: StepCommand,
    separation: f64,
    design: &StepDesign,
) -> (Phase, Phase) {
    let spec = single_support_spec(gait, start, cmd, separation, design);
    let (ss_hip, ss_swing) = pta::single_support(&spec);
    let ds_duration = match start.kind {
        PhaseKind::Start => gait.start_duration,
        _ => gait.double_support_duration,
    };
    // The weight moves from where it was (both feet when starting, the other foot after a
    // single support) onto the coming stance foot.
    let from = match start.kind {
        PhaseKind::Start => LOAD_EVEN,
        _ => load_on(start.stance.other()),
    };
    let ds = Phase {
        kind: start.kind,
        support: Support::Both,
        step: start.step.saturating_sub(1),
        duration: ds_duration,
        hip: Traj3::hermite(&start.hip, &ss_hip.start(), ds_duration),
        feet: start.feet,
        load: [from, load_on(start.stance)],
    };
    let stance = start.stance;
    let stance_pos = start.feet[stance.index()].end().p;
    let mut feet = [Traj3::hold(stance_pos); 2];
    feet[stance.other().index()] = ss_swing;
    let mut ds = ds;
    let mut ss_hip = ss_hip;
    // The comparison generators plan their mass point, `com_offset_x` ahead of the hip.
    let mut shifted = *start;
    shifted.hip.p.coords.x += gait.com_offset_x;
    let frame = StepFrame {
        gait,
        start: &shifted,
        ds_duration,
        ts: spec.ts,
        stance: stance_pos,
        landing: spec.swing.end,
        swing: &ss_swing,
        separation,
        length: cmd.length,
        lateral: cmd.lateral,
    };
    if let Some(p) = dispatch::hip_pattern(gait.generator, &frame) {
        // Only the hip's horizontal pattern differs between generators.
        ds.hip.axes[0] = generator::shifted(&p.ds[0], -gait.com_offset_x);
        ds.hip.axes[1] = p.ds[1];
        ss_hip.axes[0] = generator::shifted(&p.ss[0], -gait.com_offset_x);
        ss_hip.axes[1] = p.ss[1];
    }
    let ss = Phase {
        kind: PhaseKind::Single,
        support: Support::Single(stance),
        step: start.step,
        duration: spec.ts,
        hip: ss_hip,
        feet,
        load: [load_on(stance); 2],
    };
    (ds, ss)
}

/// The rest pose over two feet: hip over the middle of the soles, at the walking height above
/// the lower one.
pub fn rest_pose(gait: &GaitParams, feet: [Point3<Odom>; 2]) -> Point3<Odom> {
    let [l, r] = feet;
    Point3::new(
        0.5 * (l.x() + r.x()),
        0.5 * (l.y() + r.y()),
        l.z().min(r.z()) + gait.hip_height,
    )
}

/// The final double support from `hip` to rest, after a single support on `stance`.
pub fn plan_stop(
    gait: &GaitParams,
    hip: &Motion,
    feet: [Traj3; 2],
    step: u32,
    stance: Side,
) -> Phase {
    let rest = rest_pose(gait, [feet[0].end().p, feet[1].end().p]);
    let duration = gait.double_support_duration;
    Phase {
        kind: PhaseKind::Stop,
        support: Support::Both,
        step,
        duration,
        hip: Traj3::hermite(hip, &Motion::at_rest(rest), duration),
        feet,
        load: [load_on(stance), LOAD_EVEN],
    }
}

/// Standing still, forever.
pub fn stand(hip: Point3<Odom>, feet: [Point3<Odom>; 2], step: u32) -> Phase {
    Phase {
        kind: PhaseKind::Stand,
        support: Support::Both,
        step,
        duration: f64::INFINITY,
        hip: Traj3::hold(hip),
        feet: [Traj3::hold(feet[0]), Traj3::hold(feet[1])],
        load: [LOAD_EVEN; 2],
    }
}

/// A foot that touched down while still moving: brought to rest in `settle` seconds with
/// constant deceleration (Hermite from (p, v) to (p + v settle / 2, 0)), then held. It never
/// goes back up: the ground is where it stopped the foot, and lifting the command towards an
/// earlier estimate would lift the foot off again.
pub fn settle(foot: &Motion, settle: f64) -> Traj3 {
    let axis = |i: usize| {
        let s = foot.axis(i);
        Axis::new(Cubic::hermite(
            s.p,
            s.v,
            s.p + 0.5 * s.v * settle,
            0.0,
            settle,
        ))
    };
    Traj3::new(axis(0), axis(1), axis(2))
}
