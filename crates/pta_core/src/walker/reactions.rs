//! What the walker does each tick, before the mode's own decisions, about what the IMU shows:
//! a fall predicted halts the walk; a push recognised is reported and, while it lasts and its
//! capture point is beyond the stance sole, caught with a step.

use super::events::Event;
use super::push::Push;
use super::{capture, Walker};

impl Walker {
    /// While walking: a predicted fall halts the walk (see [`super::fall`],
    /// [`super::planning::plan_halt`]). The measured ZMP's margin is the last tick's.
    pub(super) fn predict_fall(&mut self, t: f64) {
        if self.mode.is_standing() || self.mode.is_halting() {
            self.fall.reset();
            return;
        }
        let trunk = self.trunk.live(t, self.params.fall.imu_timeout);
        let margin = (self.contact.live() && self.status.zmp_measured.is_some())
            .then_some(self.status.margin);
        let catching = self.mode.is_catching();
        let Some(cause) = self
            .fall
            .check(t, &self.params.fall, trunk, margin, catching)
        else {
            return;
        };
        self.halted = Some(cause);
        self.counters.falls_predicted += 1;
        self.events.push(Event::FallPredicted(cause));
        let (mode, ctx, mut st) = self.parts(t);
        *mode = std::mem::take(mode).halt(&ctx, &mut st);
    }

    /// While walking: a push recognised (see [`super::push`]) is reported; while it lasts and
    /// the swing foot is in the air, a capture point beyond the stance sole is caught with a
    /// step (see [`capture`]), whose landing then follows the capture point.
    pub(super) fn react_to_push(&mut self, t: f64) {
        let trunk = self.trunk.live(t, self.params.fall.imu_timeout).copied();
        let recognised = self.push.check(&self.params.push, trunk.as_ref());
        let Some(sample) = trunk.filter(|_| self.params.push.enabled) else {
            return;
        };
        if self.mode.is_catching() {
            let (mode, ctx, mut st) = self.parts(t);
            mode.follow_catch(&ctx, &mut st, &Push::of(&sample));
            return;
        }
        if self.mode.is_standing() || self.mode.is_halting() {
            return;
        }
        if let Some(push) = recognised {
            self.push.record(push);
            let c = &mut self.counters;
            *if push.is_push() {
                &mut c.pushes_recognised
            } else {
                &mut c.tippings_recognised
            } += 1;
            self.events.push(Event::PushRecognised(push));
        }
        let Some(swing) = self.mode.swing_in_the_air().filter(|_| self.push.active()) else {
            return;
        };
        let push = Push::of(&sample);
        let (mode, ctx, mut st) = self.parts(t);
        if !capture::needs_step(&ctx, &st, swing, &push) {
            return;
        }
        let (next, step) = std::mem::take(mode).catch(&ctx, &mut st, swing, &push);
        *mode = next;
        self.counters.catch_steps += 1;
        // Reported after the phase change it caused.
        self.events.push(Event::CatchStep { side: swing, step });
    }
}
