//! Piecewise-cubic Cartesian trajectories and the phases of a walk built from them.
//!
//! Fixed capacity, no heap: a control tick evaluates these without allocating.

use super::hermite::{Cubic, Sample};
use crate::frames::{Motion, Odom, Point3, Support, Vector};

/// Most pieces one axis of one phase needs: the swing foot's z has two (Eq. 21) and two more
/// with an approach, a late touchdown adds a three-piece search descent, a touchdown during it
/// cuts the axis there, and a search that finds no ground adds the two-piece way back to the
/// lift-off spot.
pub const MAX_PIECES: usize = 10;

/// One coordinate over one phase: consecutive cubic pieces, C1 where they join when built by
/// this crate's constructors (the tests check it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pieces: [Cubic; MAX_PIECES],
    starts: [f64; MAX_PIECES],
    len: usize,
}

impl Axis {
    /// A single piece.
    pub fn new(first: Cubic) -> Axis {
        Axis {
            pieces: [first; MAX_PIECES],
            starts: [0.0; MAX_PIECES],
            len: 1,
        }
    }

    /// Stays at `p` forever.
    pub fn hold(p: f64) -> Axis {
        Axis::new(Cubic::constant(p, f64::INFINITY))
    }

    /// Appends a piece that starts where the previous one ends.
    pub fn then(mut self, next: Cubic) -> Axis {
        assert!(
            self.len < MAX_PIECES,
            "axis with more than {MAX_PIECES} pieces"
        );
        let last = self.len - 1;
        self.starts[self.len] = self.starts[last] + self.pieces[last].duration();
        self.pieces[self.len] = next;
        self.len += 1;
        self
    }

    /// Total duration (infinite for a hold).
    pub fn duration(&self) -> f64 {
        let last = self.len - 1;
        self.starts[last] + self.pieces[last].duration()
    }

    /// The pieces and their start times.
    pub fn pieces(&self) -> impl Iterator<Item = (f64, &Cubic)> {
        self.starts[..self.len]
            .iter()
            .copied()
            .zip(self.pieces[..self.len].iter())
    }

    /// Position, velocity and acceleration at `t` seconds into the phase. Before 0 it is the
    /// start state; at the end the end state; after the end, the end position at rest.
    #[inline]
    pub fn eval(&self, t: f64) -> Sample {
        if t <= 0.0 {
            return self.pieces[0].eval(0.0);
        }
        let mut i = self.len - 1;
        while i > 0 && t < self.starts[i] {
            i -= 1;
        }
        let local = t - self.starts[i];
        let piece = &self.pieces[i];
        if local > piece.duration() {
            return Sample::at_rest(piece.end().p);
        }
        piece.eval(local)
    }

    /// The state at the end of the last piece (velocity kept, unlike `eval` past the end).
    pub fn end(&self) -> Sample {
        let last = self.len - 1;
        self.pieces[last].end()
    }

    /// The state at the start.
    pub fn start(&self) -> Sample {
        self.pieces[0].eval(0.0)
    }

    /// Keeps the part up to `t` and continues with `next` from there.
    pub fn cut_at(&self, t: f64, next: Cubic) -> Axis {
        let mut out = *self;
        let mut i = self.len - 1;
        while i > 0 && t < self.starts[i] {
            i -= 1;
        }
        out.len = i + 1;
        let local = (t - self.starts[i]).max(0.0);
        if local <= 0.0 {
            // Replace piece i entirely.
            out.pieces[i] = next;
            return out;
        }
        // Truncate piece i at `local`: a cubic is fixed by its positions and velocities at two
        // instants, so this Hermite is exactly the original polynomial on [0, local].
        let a = self.pieces[i].eval(0.0);
        let b = self.pieces[i].eval(local);
        out.pieces[i] = Cubic::hermite(a.p, a.v, b.p, b.v, local);
        out.then(next)
    }
}

impl Motion {
    fn from_samples(x: Sample, y: Sample, z: Sample) -> Motion {
        Motion {
            p: Point3::new(x.p, y.p, z.p),
            v: Vector::new(x.v, y.v, z.v),
            a: Vector::new(x.a, y.a, z.a),
        }
    }
    pub fn axis(&self, i: usize) -> Sample {
        Sample {
            p: self.p.coords[i],
            v: self.v.coords[i],
            a: self.a.coords[i],
        }
    }
}

/// A point's trajectory in odom over one phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Traj3 {
    pub axes: [Axis; 3],
}

impl Traj3 {
    pub fn new(x: Axis, y: Axis, z: Axis) -> Traj3 {
        Traj3 { axes: [x, y, z] }
    }

    pub fn hold(p: Point3<Odom>) -> Traj3 {
        Traj3::new(Axis::hold(p.x()), Axis::hold(p.y()), Axis::hold(p.z()))
    }

    /// Hermite segments from state `a` to state `b` in `duration`, then held at `b`.
    pub fn hermite(a: &Motion, b: &Motion, duration: f64) -> Traj3 {
        let axis = |i: usize| {
            let (s, e) = (a.axis(i), b.axis(i));
            Axis::new(Cubic::hermite(s.p, s.v, e.p, e.v, duration))
        };
        Traj3::new(axis(0), axis(1), axis(2))
    }

    #[inline]
    pub fn eval(&self, t: f64) -> Motion {
        Motion::from_samples(
            self.axes[0].eval(t),
            self.axes[1].eval(t),
            self.axes[2].eval(t),
        )
    }

    pub fn start(&self) -> Motion {
        Motion::from_samples(
            self.axes[0].start(),
            self.axes[1].start(),
            self.axes[2].start(),
        )
    }

    pub fn end(&self) -> Motion {
        Motion::from_samples(self.axes[0].end(), self.axes[1].end(), self.axes[2].end())
    }
}

/// What a phase of the walk is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseKind {
    /// Standing still on both feet.
    Stand,
    /// The first weight shift from a stand onto the first stance foot.
    Start,
    /// One foot carries the robot, the other swings (PTA, Eq. 13-23).
    Single,
    /// Both feet on the ground; the hip moves over the next stance foot.
    Double,
    /// The last double support, ending at rest.
    Stop,
    /// The halt after a predicted fall: feet down where they are, hip lowered, ending at rest.
    Halt,
    /// The catch after a push: the swing foot steps to the capture point (single support),
    /// then the hip settles between the feet (both), ending at rest.
    Catch,
}

impl PhaseKind {
    pub fn name(self) -> &'static str {
        match self {
            PhaseKind::Stand => "stand",
            PhaseKind::Start => "start",
            PhaseKind::Single => "single",
            PhaseKind::Double => "double",
            PhaseKind::Stop => "stop",
            PhaseKind::Halt => "halt",
            PhaseKind::Catch => "catch",
        }
    }
    /// The WalkState.msg PHASE_* constant.
    pub fn code(self) -> u8 {
        match self {
            PhaseKind::Stand => 0,
            PhaseKind::Start => 1,
            PhaseKind::Single => 2,
            PhaseKind::Double => 3,
            PhaseKind::Stop => 4,
            PhaseKind::Halt => 5,
            PhaseKind::Catch => 6,
        }
    }
}

/// One phase of the walk: the hip (base_link origin) and both sole frames in odom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    pub kind: PhaseKind,
    pub support: Support,
    /// Number of single-support phases begun before or with this one.
    pub step: u32,
    /// Planned duration (infinite for Stand).
    pub duration: f64,
    pub hip: Traj3,
    /// Left and right sole.
    pub feet: [Traj3; 2],
    /// The planned share of the weight on the left and right sole at the phase's start and
    /// end; in between it moves over along a smoothstep (C1: no jump in value or rate).
    pub load: [[f64; 2]; 2],
}

/// Weight shares: all on one sole.
pub fn load_on(side: crate::frames::Side) -> [f64; 2] {
    let mut l = [0.0; 2];
    l[side.index()] = 1.0;
    l
}

/// Weight shares: half on each sole.
pub const LOAD_EVEN: [f64; 2] = [0.5, 0.5];

/// The three targets of one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartesianTargets {
    pub hip: Motion,
    pub feet: [Motion; 2],
}

impl Phase {
    #[inline]
    pub fn eval(&self, t: f64) -> CartesianTargets {
        CartesianTargets {
            hip: self.hip.eval(t),
            feet: [self.feet[0].eval(t), self.feet[1].eval(t)],
        }
    }

    /// The planned weight shares (left, right) at `t` into the phase.
    pub fn load_at(&self, t: f64) -> [f64; 2] {
        let u = if self.duration.is_finite() && self.duration > 0.0 {
            (t / self.duration).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = u * u * (3.0 - 2.0 * u);
        let [a, b] = self.load;
        [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
    }

    pub fn end_state(&self) -> CartesianTargets {
        CartesianTargets {
            hip: self.hip.end(),
            feet: [self.feet[0].end(), self.feet[1].end()],
        }
    }

    pub fn start_state(&self) -> CartesianTargets {
        CartesianTargets {
            hip: self.hip.start(),
            feet: [self.feet[0].start(), self.feet[1].start()],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_pieces_join_and_hold_after_end() {
        let a = Axis::new(Cubic::hermite(0.0, 0.0, 1.0, 0.5, 1.0))
            .then(Cubic::hermite(1.0, 0.5, 2.0, 0.0, 2.0));
        assert_eq!(a.duration(), 3.0);
        let before = a.eval(1.0 - 1e-9);
        let after = a.eval(1.0 + 1e-9);
        assert!((before.p - after.p).abs() < 1e-8 && (before.v - after.v).abs() < 1e-8);
        assert_eq!(a.eval(5.0), Sample::at_rest(2.0));
        assert_eq!(a.eval(-1.0).p, 0.0);
    }

    #[test]
    fn cut_keeps_the_past_exactly() {
        let a = Axis::new(Cubic::hermite(0.0, 0.1, 1.0, 0.0, 2.0));
        let s = a.eval(0.7);
        let b = a.cut_at(0.7, Cubic::hermite(s.p, s.v, 3.0, 0.0, 1.0));
        for i in 0..70 {
            let t = i as f64 * 0.01;
            assert!((a.eval(t).p - b.eval(t).p).abs() < 1e-12);
        }
        let j0 = b.eval(0.7 - 1e-9);
        let j1 = b.eval(0.7 + 1e-9);
        assert!((j0.v - j1.v).abs() < 1e-7);
        assert!((b.duration() - 1.7).abs() < 1e-12);
    }
}
