//! The halt after a predicted fall: the feet go down where they are, the hip lowers, the
//! weight goes onto both feet; a stand follows. Nothing is decided during it; the walk it
//! ended does not resume by itself (see `Walker::set_command`).

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Halting;
