//! Pure trajectory math, no I/O: the Hermite segment (Eq. 8-12), the PTA phases (Eq. 13-23),
//! the trajectory types a walk is made of, and the footstep sequence.

pub mod hermite;
pub mod planner;
pub mod pta;
pub mod trajectory;
