//! Double support between two steps: the weight shifts to the next stance foot as planned;
//! nothing is decided during it (the search for the next step runs on).

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DoubleSupport;
