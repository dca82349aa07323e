//! Pure trajectory math, no I/O: the Hermite segment (Eq. 8-12), the PTA phases (Eq. 13-23),
//! the trajectory types a walk is made of, the footstep sequence, and the paper's four
//! comparison systems as hip pattern generators beside PTA ([`generator`]).

pub mod dispatch;
pub mod footstep;
pub mod generator;
pub mod hermite;
pub mod kajita_preview;
pub mod ohishi_ipm;
pub mod park_gcipm;
pub mod pendulum;
pub mod planner;
pub mod pta;
pub mod trajectory;
pub mod vanderpol;
