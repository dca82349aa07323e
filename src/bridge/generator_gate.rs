//! What the parameter validator needs to know of the walk to refuse a `gait.generator` change
//! while walking: the generator in effect and whether the walker stands, published by the
//! controller after every tick (the validator runs outside the control thread).

use pta_core::Generator;
use pta_core::Params;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

const WALKING: u8 = 0x80;

/// Shared between the controller (writer) and the validator (reader).
#[derive(Clone, Debug, Default)]
pub struct GeneratorGate(Arc<AtomicU8>);

impl GeneratorGate {
    /// Records the walker's requested generator and whether it stands.
    pub fn publish(&self, generator: Generator, standing: bool) {
        let code = generator as u8 | if standing { 0 } else { WALKING };
        self.0.store(code, Ordering::Relaxed);
    }

    /// Refuses a candidate set that changes the generator while the walker walks.
    pub fn check(&self, candidate: &Params) -> Result<(), String> {
        let code = self.0.load(Ordering::Relaxed);
        let current = Generator::ALL[usize::from(code & !WALKING).min(Generator::ALL.len() - 1)];
        if code & WALKING != 0 && candidate.gait.generator != current {
            return Err(format!(
                "gait.generator: changes only while standing (the walker is walking with {}); stop, then set {}",
                current.name(),
                candidate.gait.generator.name()
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_a_change_only_while_walking() {
        let gate = GeneratorGate::default();
        let mut p = crate::bridge::params::bundled().expect("bundled");
        p.gait.generator = Generator::KajitaPreview;
        gate.publish(Generator::Pta, true);
        assert!(gate.check(&p).is_ok());
        gate.publish(Generator::Pta, false);
        let e = gate.check(&p).unwrap_err();
        assert!(
            e.contains("gait.generator") && e.contains("standing"),
            "{e}"
        );
        gate.publish(Generator::KajitaPreview, false);
        assert!(gate.check(&p).is_ok(), "no change");
    }
}
