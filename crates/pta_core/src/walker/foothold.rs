//! Judging a foothold before trusting it with the weight (blind: the walker feels the ground
//! only through the sole's force sensors).
//!
//! As the double support after a touchdown brings the weight onto the landed sole, a sole
//! resting on ground under all of it carries that weight near its centre, shifted inward
//! (during a double support the inner edges carry more: on flat ground the bundled robot's
//! landed-sole CoP stays 1.2 cm behind to 0.7 cm ahead of the centre and 1.0-1.7 cm inward
//! of it until it carries half the weight). A sole resting across an edge (a
//! block under its toe, its heel on a plate, a corner under one side) carries it where it is
//! supported: its CoP stays at the toe, the heel or one side. A CoP that stays outside the
//! ellipse of half-axes `contact.foothold_cop_x` / `_y` about a point
//! `contact.foothold_cop_inward` inward of the centre for
//! `contact.foothold_time` while the sole carries less than `contact.foothold_load` of the
//! weight rejects the foothold; reaching that load with the CoP inside accepts it.
//!
//! Where to put the foot instead ([`replacement_shift`]): the supported part lies towards the
//! CoP. Modelling the support as the part of the sole beyond a line across it, perpendicular
//! to the CoP's offset `c` (unit direction `u`), at distance `e` from the centre, a uniform
//! pressure on that part puts the CoP at `(e + h)/2` with `h` the sole's extent along `u`, so
//! `e = 2|c| - h`. Moving the sole by `s = h - e + margin = 2h - 2|c| + margin` against `u`
//! takes all of it off the supported part (onto the ground beside the edge, the level the
//! rest of the sole was over); moving it by `e + h + margin = 2|c| + margin` along `u` puts
//! all of it on the supported part. The sensors cannot report a CoP outside their triangle,
//! so `|c|` is an under-estimate and `s` errs towards moving further.

use super::contact::Contact;
use crate::config::ContactParams;
use crate::frames::{Odom, Point2, Side, Sole, Vector2};
use crate::robot::{RobotModel, SoleRect};

/// Standard gravity [m/s^2].
const G: f64 = 9.81;

/// What the check concluded this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Not enough load yet, or the CoP has not stayed out long enough.
    Judging,
    /// The sole carries `contact.foothold_load` of the weight with its CoP inside the bounds.
    Accepted,
    /// The CoP stayed beyond the bounds: only part of the sole is supported, towards `cop`.
    Rejected { cop: Point2<Sole> },
}

/// The judgment of one landed sole, between ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootholdCheck {
    side: Side,
    /// Since when the CoP has been beyond the bounds without a break.
    beyond_since: Option<f64>,
    /// The verdict once it is final (accepted).
    accepted: bool,
}

impl FootholdCheck {
    pub fn new(side: Side) -> FootholdCheck {
        FootholdCheck {
            side,
            beyond_since: None,
            accepted: false,
        }
    }

    /// The foot being judged.
    pub fn side(&self) -> Side {
        self.side
    }

    /// One tick's judgment at `t` from the sensor state.
    pub fn judge(
        &mut self,
        t: f64,
        model: &RobotModel,
        sensors: &Contact,
        c: &ContactParams,
    ) -> Verdict {
        if self.accepted {
            return Verdict::Accepted;
        }
        let force = sensors.sole_force(self.side);
        let cop = sole_cop(model, self.side, sensors.forces(self.side));
        let beyond = match cop {
            Some(p) if force >= c.touchdown_force => {
                let (cx, cy) = model.leg(self.side).sole.centre();
                // Inward: towards the other foot, -y for the left sole.
                let cy = cy - self.side.sign() * c.foothold_cop_inward;
                let (ex, ey) = (
                    (p.x() - cx) / c.foothold_cop_x,
                    (p.y() - cy) / c.foothold_cop_y,
                );
                ex * ex + ey * ey > 1.0
            }
            _ => false,
        };
        if !beyond {
            self.beyond_since = None;
            if force >= c.foothold_load * model.total_mass * G {
                self.accepted = true;
                return Verdict::Accepted;
            }
            return Verdict::Judging;
        }
        let since = *self.beyond_since.get_or_insert(t);
        match cop {
            Some(cop) if t - since >= c.foothold_time - 1e-9 => Verdict::Rejected { cop },
            _ => Verdict::Judging,
        }
    }

    /// The foothold is accepted or kept: nothing is left to judge.
    pub fn is_final(&self) -> bool {
        self.accepted
    }

    /// The verdict is final: the foothold is kept (accepted, or out of re-placements).
    pub fn keep(&mut self) {
        self.accepted = true;
    }
}

/// The centre of pressure of one sole's sensor readings, in its sole frame (None without load).
pub fn sole_cop(model: &RobotModel, side: Side, forces: &[f64]) -> Option<Point2<Sole>> {
    let sensors = &model.leg(side).sensors;
    let total: f64 = forces.iter().sum();
    if forces.len() != sensors.len() || total <= 0.0 {
        return None;
    }
    let (mut x, mut y) = (0.0, 0.0);
    for (f, s) in forces.iter().zip(sensors) {
        x += f * s.x();
        y += f * s.y();
    }
    Some(Point2::new(x / total, y / total))
}

/// How far to move a sole whose support lies towards `cop`, in odom (the walker keeps the
/// soles' axes along odom's): off the supported part (`onto` false) or all onto it (`onto`
/// true), see the module's notes. Zero for a CoP at the centre.
pub fn replacement_shift(
    sole: &SoleRect,
    cop: Point2<Sole>,
    margin: f64,
    onto: bool,
) -> Vector2<Odom> {
    let (cx, cy) = sole.centre();
    let (dx, dy) = (cop.x() - cx, cop.y() - cy);
    let r = dx.hypot(dy);
    if r < 1e-9 {
        return Vector2::new(0.0, 0.0);
    }
    let (ux, uy) = (dx / r, dy / r);
    let h = sole.half_length() * ux.abs() + sole.half_width() * uy.abs();
    let c = r.min(h);
    let s = if onto {
        2.0 * c + margin
    } else {
        2.0 * h - 2.0 * c + margin
    };
    let sign = if onto { 1.0 } else { -1.0 };
    Vector2::new(sign * s * ux, sign * s * uy)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sole() -> SoleRect {
        SoleRect {
            min_x: -0.05,
            max_x: 0.05,
            min_y: -0.04,
            max_y: 0.04,
        }
    }

    /// The CoP of a uniform pressure on the part of the sole with x > e.
    fn cop_of_support_beyond(e: f64) -> Point2<Sole> {
        Point2::new(0.5 * (e + 0.05), 0.0)
    }

    #[test]
    fn the_shift_takes_the_sole_just_off_or_all_onto_the_supported_part() {
        // Supported beyond x = 0.01 (the front 40 %): the CoP at 0.03.
        let (e, m) = (0.01, 0.005);
        let away = replacement_shift(&sole(), cop_of_support_beyond(e), m, false);
        // Moved back, the toe (0.05) ends m behind the edge.
        assert!((0.05 + away.x() - (e - m)).abs() < 1e-12, "{away:?}");
        assert!(away.y().abs() < 1e-12);
        let onto = replacement_shift(&sole(), cop_of_support_beyond(e), m, true);
        // Moved forward, the heel (-0.05) ends m beyond the edge.
        assert!((-0.05 + onto.x() - (e + m)).abs() < 1e-12, "{onto:?}");
    }

    #[test]
    fn a_heel_supported_sole_moves_forward_off_it_and_a_side_supported_one_sideways() {
        let back = replacement_shift(&sole(), Point2::new(-0.04, 0.0), 0.0, false);
        assert!(back.x() > 0.0 && back.y().abs() < 1e-12);
        let side = replacement_shift(&sole(), Point2::new(0.0, 0.03), 0.0, false);
        assert!(side.y() < 0.0 && side.x().abs() < 1e-12);
        // Supported beyond y = 0.02: the CoP at 0.03; off it, the left edge ends at 0.02.
        assert!((0.04 + side.y() - 0.02).abs() < 1e-12, "{side:?}");
        assert_eq!(
            replacement_shift(&sole(), Point2::new(0.0, 0.0), 0.01, false),
            Vector2::new(0.0, 0.0)
        );
    }
}
