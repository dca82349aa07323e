//! A step's command, its start, and where its swing foot lands: what the planner and the
//! generators that look ahead (`kajita_preview`) share.

use super::trajectory::{PhaseKind, Traj3};
use crate::frames::{Motion, Odom, Point3, Side};

/// What one step should do, already clamped to the allowed range.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepCommand {
    /// Forward distance of the landing foot from the stance foot [m] (negative: backwards).
    pub length: f64,
    /// Lateral displacement per step [m], positive to the left.
    pub lateral: f64,
}

impl StepCommand {
    pub fn is_zero(&self) -> bool {
        self.length == 0.0 && self.lateral == 0.0
    }
}

/// What a step starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStart {
    /// Hip state at the start of the double support (C1 continuation of what came before).
    pub hip: Motion,
    /// The feet during the double support (usually held; a foot that touched down early may
    /// still be settling). Their end positions are the stance and swing start positions.
    pub feet: [Traj3; 2],
    /// Start (first weight shift from a stand) or Double.
    pub kind: PhaseKind,
    /// Stance side of the coming single support.
    pub stance: Side,
    /// Index the coming single support will have.
    pub step: u32,
    /// How much higher than the expected ground the landing is commanded [m]: what the walker
    /// learned of how low this foot runs (0 for a plan on the model alone).
    pub landing_bias: f64,
}

/// Where the swing foot lands for a step from `stance_pos` with the swing foot at `swing_pos`.
pub fn footstep(
    stance: Side,
    stance_pos: Point3<Odom>,
    separation: f64,
    cmd: StepCommand,
) -> Point3<Odom> {
    let swing = stance.other();
    // The swing foot's nominal place beside the stance foot.
    let mut y = stance_pos.y() + swing.sign() * separation;
    // Lateral steps: the foot on the side of motion steps out by twice the lateral step, the
    // other foot closes to the nominal separation.
    if cmd.lateral * swing.sign() > 0.0 {
        y += 2.0 * cmd.lateral;
    }
    Point3::new(stance_pos.x() + cmd.length, y, stance_pos.z())
}
