//! The catch after a push (see `walker::capture`): the swing foot steps to the capture point,
//! then the hip settles between the feet; a stand follows, from which a walk still requested
//! goes on. No touchdown is decided during it: a foot of a tilted robot meets the ground early
//! and its command goes on down to the planned ground (that is not higher ground). While the
//! step is under way its landing follows the capture point as the IMU shows it; only a fall
//! predicted meanwhile ends the catch, with a halt.

use super::super::capture::Catch;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Catching {
    /// The catch step under way; None in the double support after it.
    pub step: Option<Catch>,
}
