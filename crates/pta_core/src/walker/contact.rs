//! The foot-pressure input: each sole's latest reading, whether the data is live (fresh on both
//! soles), and each sole's contact state with hysteresis.

use super::events::{Counters, Event};
use crate::config::Params;
use crate::config::MAX_SENSORS;
use crate::frames::Side;
use crate::robot::RobotModel;

/// Why a foot-pressure reading was dropped.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PressureReject {
    #[error("{got} forces where the {side} sole has {expected} sensors")]
    WrongLength {
        side: Side,
        expected: usize,
        got: usize,
    },
    #[error("force {index} is not a finite number")]
    NotFinite { index: usize },
    #[error("force {index} is negative ({value} N)")]
    Negative { index: usize, value: f64 },
}

impl PressureReject {
    /// A short machine-readable reason, for counters.
    pub fn key(&self) -> &'static str {
        match self {
            PressureReject::WrongLength { .. } => "wrong_length",
            PressureReject::NotFinite { .. } => "not_finite",
            PressureReject::Negative { .. } => "negative_force",
        }
    }
}

/// A sole's contact state after a reading of `total` force: set at the touchdown force,
/// cleared at the release force (hysteresis).
fn next_contact(loaded: bool, total: f64, c: &crate::config::ContactParams) -> bool {
    if loaded {
        total > c.release_force
    } else {
        total >= c.touchdown_force
    }
}

/// One sole's latest accepted reading.
#[derive(Clone, Copy, Debug)]
struct SoleInput {
    forces: [f64; MAX_SENSORS],
    /// Sensors in `forces` (the model's count for this sole once a reading arrived).
    n: usize,
    /// When it was received (the walker's time base).
    received: f64,
    /// A reading has arrived.
    valid: bool,
}

impl SoleInput {
    const NONE: SoleInput = SoleInput {
        forces: [0.0; MAX_SENSORS],
        n: 0,
        received: f64::NEG_INFINITY,
        valid: false,
    };
}

/// The sensor state between ticks.
#[derive(Clone, Debug)]
pub struct Contact {
    soles: [SoleInput; 2],
    /// Per sole (left, right): loaded, with hysteresis (set at the touchdown force, cleared at
    /// the release force); false while the data is not live.
    contact: [bool; 2],
    /// Both soles' latest readings are within the sensor timeout (as of the last tick).
    live: bool,
}

impl Default for Contact {
    fn default() -> Contact {
        Contact {
            soles: [SoleInput::NONE; 2],
            contact: [false; 2],
            live: false,
        }
    }
}

impl Contact {
    /// Takes one sole's force readings received at `now`; a bad reading is refused, counted,
    /// and changes nothing.
    pub fn accept(
        &mut self,
        model: &RobotModel,
        side: Side,
        now: f64,
        forces: &[f64],
        counters: &mut Counters,
    ) -> Result<(), PressureReject> {
        let expected = model.leg(side).sensors.len();
        let check = || {
            if forces.len() != expected {
                return Err(PressureReject::WrongLength {
                    side,
                    expected,
                    got: forces.len(),
                });
            }
            for (index, &f) in forces.iter().enumerate() {
                if !f.is_finite() {
                    return Err(PressureReject::NotFinite { index });
                }
                if f < 0.0 {
                    return Err(PressureReject::Negative { index, value: f });
                }
            }
            Ok(())
        };
        if let Err(e) = check() {
            match e {
                PressureReject::WrongLength { .. } => counters.rejected_wrong_length += 1,
                PressureReject::NotFinite { .. } => counters.rejected_not_finite += 1,
                PressureReject::Negative { .. } => counters.rejected_negative += 1,
            }
            return Err(e);
        }
        let s = &mut self.soles[side.index()];
        s.forces[..expected].copy_from_slice(forces);
        s.n = expected;
        s.received = now;
        s.valid = true;
        counters.accepted_pressure += 1;
        Ok(())
    }

    /// Age of the older of the two soles' latest readings (infinite before any).
    pub fn sensor_age(&self, now: f64) -> f64 {
        self.soles
            .iter()
            .map(|s| {
                if s.valid {
                    now - s.received
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max)
    }

    /// The tick's update at `t`: live or not (an event when that changes), then each sole's
    /// contact state.
    pub fn update(&mut self, t: f64, params: &Params, events: &mut Vec<Event>) {
        let timeout = params.sensors.timeout;
        let live = self
            .soles
            .iter()
            .all(|s| s.valid && t - s.received <= timeout);
        if live != self.live {
            self.live = live;
            events.push(Event::SensorsLive(live));
        }
        let c = &params.contact;
        for (i, s) in self.soles.iter().enumerate() {
            if !live {
                self.contact[i] = false;
                continue;
            }
            let total: f64 = s.forces[..s.n].iter().sum();
            self.contact[i] = next_contact(self.contact[i], total, c);
        }
    }

    /// Whether a reading of `forces` on `side` would flip that sole's contact state (a
    /// touchdown or a release), the data being live as of the last update.
    pub fn would_change(&self, side: Side, forces: &[f64], params: &Params) -> bool {
        let i = side.index();
        let total: f64 = forces.iter().sum();
        self.live && next_contact(self.contact[i], total, &params.contact) != self.contact[i]
    }

    /// Fresh data on both soles.
    pub fn live(&self) -> bool {
        self.live
    }

    /// One sole is loaded (hysteresis state).
    pub fn loaded(&self, side: Side) -> bool {
        self.contact[side.index()]
    }

    /// Total force of one sole's latest reading.
    pub fn sole_force(&self, side: Side) -> f64 {
        let s = &self.soles[side.index()];
        s.forces[..s.n].iter().sum()
    }

    /// One sole's latest forces, one per sensor of the model (empty before any reading).
    pub fn forces(&self, side: Side) -> &[f64] {
        let s = &self.soles[side.index()];
        &s.forces[..s.n]
    }
}
