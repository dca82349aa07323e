//! The weight shift back onto both feet after the last step; a stand follows. Nothing is
//! decided during it.

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stopping;
