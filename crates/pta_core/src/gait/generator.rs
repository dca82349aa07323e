//! The hip pattern generators: PTA (the default, [`super::pta`]) and the paper's four comparison
//! systems (Tables 2-4), behind one interface. Every generator gets the same step: the same
//! footsteps, swing-foot trajectory, hip height (Eq. 13-15), durations, and afterwards the same
//! IK, limits, windows, touchdown handling and feedback. Only the hip's horizontal pattern
//! (x and y of the double and the single support) differs.
//!
//! * `ohishi_ipm` ([`super::ohishi_ipm`]): the 3-D linear inverted pendulum [11], mass at the hip.
//! * `park_gcipm` ([`super::park_gcipm`]): the gravity-compensated inverted pendulum [10], the
//!   body and the swing leg as two masses.
//! * `kajita_preview` ([`super::kajita_preview`]): preview control of the ZMP on the cart-table
//!   model [17].
//! * `vanderpol` ([`super::vanderpol`]): a Van der Pol oscillator for the lateral rhythm [15].
//!
//! The mass model the IPM and preview generators share (a choice: the sources have a point mass,
//! or two): the base's mass at the hip (base_link origin), each leg's mass `leg_mass_share` of the
//! robot's at the horizontal midpoint of the hip and its sole. The whole robot's centre of mass
//! is then c = (1 - mu) h + mu (f_l + f_r) / 2, and its height (1 - mu) times the hip's.
//!
//! The generators' trajectories are not polynomial; each is stored as [`KNOTS`] Hermite pieces
//! through its exact position and velocity at knots that crowd towards the phase's ends (where
//! a pendulum moves fastest). The tests bound the interpolation error.

use super::footstep::StepStart;
use super::hermite::Cubic;
use super::trajectory::{Axis, PhaseKind, Traj3};
use crate::config::GaitParams;
use crate::frames::{Odom, Point3};

/// Gravity [m/s^2].
pub const G: f64 = 9.81;

/// Pieces per axis of a generated hip trajectory over one phase (a late descent appends one
/// more to x, within [`super::trajectory::MAX_PIECES`]).
pub const KNOTS: usize = 8;

/// What a generator plans one step from: the step's start, the phases' durations, and what PTA's
/// planner fixed for everyone (footsteps, swing, hip height).
#[derive(Clone, Copy, Debug)]
pub struct StepFrame<'a> {
    pub gait: &'a GaitParams,
    pub start: &'a StepStart,
    /// The double support (or first weight shift) before the single support [s].
    pub ds_duration: f64,
    /// Ts.
    pub ts: f64,
    /// The stance sole during the single support.
    pub stance: Point3<Odom>,
    /// Where the swing foot lands.
    pub landing: Point3<Odom>,
    /// The swing foot over the single support (shared by every generator).
    pub swing: &'a Traj3,
    /// The lateral distance between the feet at the start pose [m].
    pub separation: f64,
    /// Forward distance per step [m].
    pub length: f64,
    /// Lateral step [m].
    pub lateral: f64,
}

impl StepFrame<'_> {
    /// +1 when the stance foot is the left one (the hip's lateral excursion is towards +y).
    pub fn stance_sign(&self) -> f64 {
        self.start.stance.sign()
    }

    /// `foot` of the robot's `side`, moved `zmp_inset_y` towards the other foot.
    pub fn inset(&self, foot: Point3<Odom>, side: crate::frames::Side) -> Point3<Odom> {
        Point3::new(
            foot.x(),
            foot.y() - side.sign() * self.gait.zmp_inset_y,
            foot.z(),
        )
    }

    /// The foot that carried the weight before this step's double support (the one about to
    /// swing), or the middle of both feet when starting from a stand.
    pub fn previous_support(&self) -> Point3<Odom> {
        let other = self.start.feet[self.start.stance.other().index()].end().p;
        match self.start.kind {
            PhaseKind::Start => {
                let s = self.start.feet[self.start.stance.index()].end().p;
                Point3::new(0.5 * (s.x() + other.x()), 0.5 * (s.y() + other.y()), s.z())
            }
            _ => other,
        }
    }
}

/// A generated hip pattern: x and y over the double support and over the single support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HipPattern {
    pub ds: [Axis; 2],
    pub ss: [Axis; 2],
}

impl HipPattern {
    /// The single support `ss`, joined from the step's start by [`hermite_ds`].
    pub fn after_hermite_ds(frame: &StepFrame, ss: [Axis; 2]) -> HipPattern {
        HipPattern {
            ds: hermite_ds(frame, &ss),
            ss,
        }
    }
}

/// Knot `i` of `n` over `duration`, crowded towards both ends (Chebyshev-Lobatto spacing).
pub fn knot(i: usize, n: usize, duration: f64) -> f64 {
    0.5 * duration * (1.0 - (std::f64::consts::PI * i as f64 / n as f64).cos())
}

/// The Hermite pieces through (position, velocity) = `f(t)` at the [`KNOTS`] + 1 knots.
pub fn sampled_axis(duration: f64, mut f: impl FnMut(f64) -> (f64, f64)) -> Axis {
    let mut prev = (0.0, f(0.0));
    let mut axis: Option<Axis> = None;
    for i in 1..=KNOTS {
        let t = knot(i, KNOTS, duration);
        let s = f(t);
        let piece = Cubic::hermite(prev.1 .0, prev.1 .1, s.0, s.1, t - prev.0);
        axis = Some(match axis {
            None => Axis::new(piece),
            Some(a) => a.then(piece),
        });
        prev = (t, s);
    }
    axis.unwrap_or_else(|| Axis::hold(prev.1 .0))
}

/// `axis` moved by `d`.
pub fn shifted(axis: &Axis, d: f64) -> Axis {
    let mut out: Option<Axis> = None;
    for (_, c) in axis.pieces() {
        let l = c.duration();
        let (a, b) = (c.eval(0.0), c.eval(l));
        let piece = Cubic::hermite(a.p + d, a.v, b.p + d, b.v, l);
        out = Some(match out {
            None => Axis::new(piece),
            Some(x) => x.then(piece),
        });
    }
    out.unwrap_or(*axis)
}

/// The centre of mass of the shared mass model, for a hip at `h` and soles at `fl`, `fr`.
pub fn com_of(mu: f64, h: f64, fl: f64, fr: f64) -> f64 {
    (1.0 - mu) * h + 0.5 * mu * (fl + fr)
}

/// The hip under a centre of mass at `c` (inverse of [`com_of`]).
pub fn hip_of(mu: f64, c: f64, fl: f64, fr: f64) -> f64 {
    (c - 0.5 * mu * (fl + fr)) / (1.0 - mu)
}

/// The pendulum height: `pendulum_height`, or `model` when that is 0.
pub fn pendulum_height(gait: &GaitParams, model: f64) -> f64 {
    if gait.pendulum_height > 0.0 {
        gait.pendulum_height
    } else {
        model
    }
}

/// The double support's x and y as Hermite segments from the step's start to the single
/// support's start (the IPM generators' double support, and PTA's).
pub fn hermite_ds(frame: &StepFrame, ss: &[Axis; 2]) -> [Axis; 2] {
    let h = &frame.start.hip;
    let axis = |i: usize| {
        let s = ss[i].start();
        Axis::new(Cubic::hermite(
            h.p.coords[i],
            h.v.coords[i],
            s.p,
            s.v,
            frame.ds_duration,
        ))
    };
    [axis(0), axis(1)]
}

/// Test support: a step of the bundled gait (walking, after a first step on the left foot).
#[cfg(test)]
pub mod fixture {
    use super::super::planner::{self, StepCommand, StepDesign, StepStart};
    use super::super::trajectory::{PhaseKind, Traj3};
    use super::StepFrame;
    use crate::config::GaitParams;
    use crate::config::Generator;
    use crate::frames::{Motion, Odom, Point3, Side};

    pub struct Fixture {
        pub gait: GaitParams,
        pub start: StepStart,
        pub swing: Traj3,
        pub separation: f64,
        pub cmd: StepCommand,
    }

    pub const DESIGN: StepDesign = StepDesign {
        hip_offset_x: 0.0,
        x_h1_ratio: 0.5,
        lateral_shift: 0.03,
        lateral_sway: 0.0,
    };

    pub fn fixture(generator: Generator, kind: PhaseKind) -> Fixture {
        let mut gait = crate::testing::bundled_params()
            .expect("bundled params")
            .gait;
        gait.generator = generator;
        let separation = 0.1;
        let left = Point3::<Odom>::new(0.0, 0.05, 0.0);
        let right = Point3::<Odom>::new(0.1, -0.05, 0.0);
        let start = StepStart {
            hip: Motion {
                p: Point3::new(0.05, 0.0, gait.hip_height),
                v: crate::frames::Vector::new(0.02, -0.01, 0.0),
                a: crate::frames::Vector::default(),
            },
            feet: [Traj3::hold(left), Traj3::hold(right)],
            kind,
            stance: Side::Right,
            step: 2,
            landing_bias: 0.0,
        };
        let cmd = StepCommand {
            length: gait.step_length,
            lateral: 0.0,
        };
        let (_, ss) = planner::plan_step(&gait, &start, cmd, separation, &DESIGN);
        let swing = ss.feet[Side::Left.index()];
        Fixture {
            gait,
            start,
            swing,
            separation,
            cmd,
        }
    }

    impl Fixture {
        pub fn frame(&self) -> StepFrame<'_> {
            let stance = self.start.feet[self.start.stance.index()].end().p;
            StepFrame {
                gait: &self.gait,
                start: &self.start,
                ds_duration: match self.start.kind {
                    PhaseKind::Start => self.gait.start_duration,
                    _ => self.gait.double_support_duration,
                },
                ts: self.gait.single_support_duration,
                stance,
                landing: self.swing.end().p,
                swing: &self.swing,
                separation: self.separation,
                length: self.cmd.length,
                lateral: self.cmd.lateral,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::planner::plan_step;
    use super::super::trajectory::PhaseKind;
    use super::fixture::{fixture, DESIGN};
    use super::*;
    use crate::config::Generator;

    #[test]
    fn every_generator_plans_a_c1_step_with_the_shared_parts() {
        for kind in [PhaseKind::Start, PhaseKind::Double] {
            let pta = fixture(Generator::Pta, kind);
            let (pds, pss) = plan_step(&pta.gait, &pta.start, pta.cmd, pta.separation, &DESIGN);
            for g in Generator::ALL {
                let f = fixture(g, kind);
                let (ds, ss) = plan_step(&f.gait, &f.start, f.cmd, f.separation, &DESIGN);
                // Same feet, durations and hip height as PTA's.
                assert_eq!(ds.feet, pds.feet, "{g:?}");
                assert_eq!(ss.feet, pss.feet, "{g:?}");
                assert_eq!((ds.duration, ss.duration), (pds.duration, pss.duration));
                assert_eq!(ss.hip.axes[2], pss.hip.axes[2]);
                // C1 from the step's start through the support exchange.
                let s = ds.hip.start();
                assert!((s.p - f.start.hip.p).coords.norm() < 1e-9, "{g:?} {kind:?}");
                assert!((s.v - f.start.hip.v).coords.norm() < 1e-9, "{g:?} {kind:?}");
                let (e, b) = (ds.hip.end(), ss.hip.start());
                assert!((e.p - b.p).coords.norm() < 1e-9, "{g:?} {kind:?}");
                assert!((e.v - b.v).coords.norm() < 1e-9, "{g:?} {kind:?}");
                for axis in ss.hip.axes.iter().chain(ds.hip.axes.iter()) {
                    let mut prev: Option<(f64, &Cubic)> = None;
                    for (t0, c) in axis.pieces() {
                        if let Some((p0, pc)) = prev {
                            let (x, y) = (pc.end(), c.eval(0.0));
                            assert!((p0 + pc.duration() - t0).abs() < 1e-12);
                            assert!((x.p - y.p).abs() < 1e-12 && (x.v - y.v).abs() < 1e-12);
                        }
                        prev = Some((t0, c));
                    }
                }
                // The hip stays within reach: over the feet, not beyond them.
                for i in 0..=40 {
                    let h = ss.hip.eval(ss.duration * i as f64 / 40.0).p;
                    assert!(h.x().is_finite() && h.y().abs() < 0.12, "{g:?}: {h:?}");
                }
            }
        }
    }

    #[test]
    fn the_start_up_check_on_the_bundled_robot_passes_all_but_vanderpol() -> Result<(), String> {
        let mut p = crate::testing::bundled_params()?;
        let m = crate::testing::bundled_model(&p).map_err(|e| e.to_string())?;
        for g in Generator::ALL {
            p.gait.generator = g;
            let checked = crate::check_params(&m, &p);
            if g == Generator::VanDerPol {
                // The measured state of things (README "Comparison systems"): at the bundled
                // gait the oscillator's sway leaves the model ZMP at the stance sole's edge
                // late in single support, and the check refuses it, saying so.
                let e = checked
                    .err()
                    .ok_or("vanderpol passes the check now: update README")?;
                assert!(e.to_string().contains("outside the stance sole"), "{e}");
            } else {
                checked.map_err(|e| format!("{}: {e}", g.name()))?;
            }
        }
        Ok(())
    }

    #[test]
    fn names_round_trip() {
        for g in Generator::ALL {
            assert_eq!(Generator::from_name(g.name()), Some(g));
        }
        assert_eq!(Generator::from_name("ipm"), None);
        assert_eq!(Generator::default(), Generator::Pta);
    }

    #[test]
    fn knots_span_the_phase_and_crowd_at_the_ends() {
        assert_eq!(knot(0, KNOTS, 2.0), 0.0);
        assert!((knot(KNOTS, KNOTS, 2.0) - 2.0).abs() < 1e-12);
        assert!(
            knot(1, KNOTS, 2.0) < knot(KNOTS / 2, KNOTS, 2.0) - knot(KNOTS / 2 - 1, KNOTS, 2.0)
        );
    }

    #[test]
    fn mass_model_inverts() {
        let (mu, h, l, r) = (0.39, 0.03, 0.1, -0.05);
        let c = com_of(mu, h, l, r);
        assert!((hip_of(mu, c, l, r) - h).abs() < 1e-15);
    }

    #[test]
    fn com_offset_of_the_bundled_urdf_at_rest() -> Result<(), String> {
        // The bundled robot's centre of mass is 2 cm ahead of the hip at rest: what
        // `gait.com_offset_x` would be set to for the mass models to place it; the default 0
        // leaves it out (its description says why).
        use crate::frames::{Motion, Point3};
        let p = crate::testing::bundled_params()?;
        let m = crate::testing::bundled_model(&p).map_err(|e| e.to_string())?;
        let sep = m.foot_separation();
        let feet = [
            Motion::at_rest(Point3::new(0.0, 0.5 * sep, 0.0)),
            Motion::at_rest(Point3::new(0.0, -0.5 * sep, 0.0)),
        ];
        let hip = Motion::at_rest(Point3::new(0.0, 0.0, p.gait.hip_height));
        let j = m
            .solve_legs_for_planning(&hip, &feet, &p.gait.planning_limits())
            .map_err(|e| e.to_string())?;
        let mut kin = crate::robot::Kinematics::new(&m);
        kin.update(&m, &hip, &j.q, &j.qd, &j.qdd);
        let c = kin.centre_of_mass(&m);
        assert!((c.x - 0.0203).abs() < 0.0005, "{}", c.x);
        assert_eq!(p.gait.com_offset_x, 0.0);
        Ok(())
    }

    #[test]
    fn leg_mass_share_is_the_bundled_urdfs() -> Result<(), String> {
        let p = crate::testing::bundled_params()?;
        let m = crate::testing::bundled_model(&p).map_err(|e| e.to_string())?;
        let base = m.links[m.link_index("base_link").ok_or("no base_link")?].mass;
        let share = 0.5 * (m.total_mass - base) / m.total_mass;
        assert!((p.gait.leg_mass_share - share).abs() < 0.005, "{share}");
        Ok(())
    }
}
