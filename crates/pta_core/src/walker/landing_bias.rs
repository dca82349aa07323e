//! How much lower than commanded each swing foot really is when it lands, learned from where
//! its touchdowns happen, so that the next landing is commanded that much higher and the foot
//! arrives on the ground at rest however far the servos' stiffness or the link masses are from
//! the model.
//!
//! A sole that runs `e` below its command touches the ground `G` when the command is at
//! `G + e`: the commanded height at the touchdown (an early one, or one found by the late
//! descent, `e < 0`) minus the expected ground is a measurement of `e`. The error is a property
//! of the robot and the pose (servo sag the compensation does not cancel): it repeats step
//! after step, per foot. Terrain does not repeat: a measurement farther than
//! `contact.landing_bias_max` from zero is ground (a block, a hole) and teaches nothing, and one
//! within it moves the bias by `contact.landing_bias_gain` of the difference, so that a single
//! plate shifts it only partly. Sensors only (no joint_states needed).

use crate::config::ContactParams;
use crate::frames::Side;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LandingBias {
    /// Per foot [left, right]: how much higher than the expected ground the landing is
    /// commanded [m].
    bias: [f64; 2],
    /// Per foot: the ground its scheduled landing expects (the planned height without the
    /// bias) [m].
    expected: [Option<f64>; 2],
}

impl LandingBias {
    /// The bias the next landing of `side` is commanded with [m].
    pub fn bias(&self, side: Side) -> f64 {
        self.bias[side.index()]
    }

    /// A landing of `side` is scheduled on ground at `ground`.
    pub(super) fn expect(&mut self, side: Side, ground: f64) {
        self.expected[side.index()] = Some(ground);
    }

    /// The scheduled landing of `side` found no ground: nothing to learn from.
    pub(super) fn forget(&mut self, side: Side) {
        self.expected[side.index()] = None;
    }

    /// `side` touched down with its command at height `z`: learns from it and returns the
    /// measured error, the commanded height at touchdown minus the expected ground (None when no
    /// landing was expected).
    pub(super) fn learn(&mut self, c: &ContactParams, side: Side, z: f64) -> Option<f64> {
        let ground = self.expected[side.index()].take()?;
        let error = z - ground;
        if c.landing_bias_gain > 0.0 && error.abs() <= c.landing_bias_max {
            let b = &mut self.bias[side.index()];
            *b += c.landing_bias_gain * (error - *b);
        }
        Some(error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Params;

    fn contact() -> ContactParams {
        let mut c = Params::built_in().contact;
        c.landing_bias_gain = 0.5;
        c.landing_bias_max = 0.01;
        c
    }

    #[test]
    fn a_repeated_error_is_learned_and_terrain_is_not() {
        let c = contact();
        let mut b = LandingBias::default();
        // The left sole runs 5 mm low: it touches with the command 5 mm above the ground, then
        // (commanded 5 mm higher once learned) at the ground plus its bias.
        for _ in 0..12 {
            b.expect(Side::Left, 0.1);
            let z = 0.1 + 0.005;
            b.learn(&c, Side::Left, z);
        }
        assert!((b.bias(Side::Left) - 0.005).abs() < 1e-5);
        assert_eq!(b.bias(Side::Right), 0.0);
        // A 2 cm block is ground, not error.
        b.expect(Side::Left, 0.1);
        assert!((b.learn(&c, Side::Left, 0.12).unwrap_or(0.0) - 0.02).abs() < 1e-12);
        assert!((b.bias(Side::Left) - 0.005).abs() < 1e-5);
        // Stiffer than modelled: found below the expected ground by the late descent.
        for _ in 0..20 {
            b.expect(Side::Right, 0.0);
            b.learn(&c, Side::Right, -0.002);
        }
        assert!((b.bias(Side::Right) + 0.002).abs() < 1e-5);
    }

    #[test]
    fn nothing_is_learned_without_an_expected_landing_or_when_off() {
        let mut c = contact();
        let mut b = LandingBias::default();
        assert_eq!(b.learn(&c, Side::Left, 0.004), None);
        c.landing_bias_gain = 0.0;
        b.expect(Side::Left, 0.0);
        // Off: the touchdown's height error is still measured, and nothing is learned.
        assert_eq!(b.learn(&c, Side::Left, 0.004), Some(0.004));
        assert_eq!(b, LandingBias::default());
    }
}
