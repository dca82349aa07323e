//! Single support whose end is decided: the swing foot touched down (early, on time or late),
//! or no ground was found. Nothing is left to decide; the phase runs out at its (possibly
//! shortened) end.

use super::super::events::Touchdown;
use crate::frames::Side;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingEnded {
    swing: Side,
    how: Touchdown,
    height: Option<f64>,
}

impl SwingEnded {
    pub(super) fn new(swing: Side, how: Touchdown, height: Option<f64>) -> SwingEnded {
        SwingEnded { swing, how, height }
    }

    /// The side of the foot that swung.
    pub fn swing(&self) -> Side {
        self.swing
    }

    /// How the swing ended.
    pub fn how(&self) -> Touchdown {
        self.how
    }

    /// The touchdown's height above the ground the landing was planned on [m] (None without
    /// contact, or without a planned landing).
    pub fn height(&self) -> Option<f64> {
        self.height
    }
}
