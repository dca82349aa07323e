//! Why the node could not start or create an entity: a message for the user.

use std::fmt;

/// Something that stops the node from starting, with a message for the user.
#[derive(Debug)]
pub struct NodeError(pub String);

impl fmt::Display for NodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NodeError {}
