//! The first weight shift from a stand onto the first stance foot. Its trajectory is all in
//! the plan; nothing is decided during it (the search for the step after the first runs on).

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Starting;
