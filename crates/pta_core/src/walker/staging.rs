//! Parameter changes that wait for a step boundary: gait and command parameters are applied
//! when the next step is planned (at once when standing).

use super::events::Event;
use crate::config::Params;

/// A parameter set waiting to become the active one.
#[derive(Clone, Debug, Default)]
pub struct ParamStaging {
    pending: Option<Params>,
}

impl ParamStaging {
    /// The parameters as they will be after the staged set is applied.
    pub fn requested<'a>(&'a self, active: &'a Params) -> &'a Params {
        self.pending.as_ref().unwrap_or(active)
    }

    /// Stages `new` (replacing what was staged), or nothing if it would change nothing that
    /// waits for a step boundary.
    pub fn stage(&mut self, new: Params, active: &Params) {
        if new.gait != active.gait || new.command != active.command {
            self.pending = Some(new);
        } else {
            self.pending = None;
        }
    }

    /// Makes the staged set the active one, if there is one.
    pub fn apply(&mut self, active: &mut Params, events: &mut Vec<Event>) {
        if let Some(p) = self.pending.take() {
            *active = p;
            events.push(Event::ParamsApplied);
        }
    }
}
