//! The tick's outputs from the plan: the targets now and at the window points (the hip with
//! the feedback offset), their joint setpoints through the closed-form IK inside the URDF's
//! limits, the servo-sag compensation, the ZMPs and margins of the status. The next point (the
//! one the servos are sent to) is solved exactly; the later ones reuse the plan's points and
//! add the feedback offset through the legs' Jacobian ([`PlannedPoint`]).

use super::contact::Contact;
use super::events::Counters;
use super::feedback::{HipFeedback, ZmpPair};
use super::optimize::support_of;
use super::planned::{find, PlannedKey, PlannedPoint, SagKey, SAG_STEP};
use super::rate_limit;
use super::status::{Setpoint, Status};
use super::timeline::Timeline;
use crate::config::Params;
use crate::frames::Motion;
use crate::frames::{Point2, Side, Support};
use crate::gait::trajectory::{CartesianTargets, PhaseKind};
use crate::robot::statics::Statics;
use crate::robot::{BodyError, JointTargets, Kinematics, RobotModel, DRIVEN_JOINTS};
use crate::zmp::{model_zmp, CopAccumulator};

/// What the outputs are computed from.
pub struct Sources<'a> {
    pub model: &'a RobotModel,
    pub params: &'a Params,
    pub timeline: &'a Timeline,
    pub feedback: &'a HipFeedback,
    pub sensors: &'a Contact,
}

impl Sources<'_> {
    /// Cartesian targets at `t` including the feedback offset on the hip.
    fn targets_at(&self, t: f64) -> (CartesianTargets, Support, PhaseKind) {
        let (s, local) = self.timeline.at(t);
        let mut c = s.phase.eval(local);
        self.feedback.apply(t, &mut c);
        (c, s.phase.support, s.phase.kind)
    }

    /// Cartesian targets at `t` as the plan gives them (no feedback offset).
    fn plan_at(&self, t: f64) -> CartesianTargets {
        let (s, local) = self.timeline.at(t);
        s.phase.eval(local)
    }

    /// The planned weight shares at `t`.
    fn load_at(&self, t: f64) -> [f64; 2] {
        let (s, local) = self.timeline.at(t);
        s.phase.load_at(local)
    }
}

/// How the IK of one setpoint went.
enum Solved {
    /// Within the limits.
    Within,
    /// Clamped to the limits (the IK's solution, or `prev` where there was none).
    Clamped { fault: BodyError, held: bool },
    /// The legs cannot reach: `prev` held at rest.
    Held(BodyError),
}

/// [`Setpoints::joints_for`] without the counting.
fn solve(
    model: &RobotModel,
    hip: &Motion,
    feet: &[Motion; 2],
    prev: &JointTargets,
) -> (JointTargets, Solved) {
    match model.solve_legs(hip, feet) {
        Ok(j) => (j, Solved::Within),
        Err(BodyError::Limit(e)) => {
            let (mut j, held) = match model.solve_legs_unchecked(hip, feet) {
                Ok(j) => (j, false),
                Err(_) => (*prev, true),
            };
            model.clamp_to_limits(&mut j);
            let fault = BodyError::Limit(e);
            (j, Solved::Clamped { fault, held })
        }
        Err(e) => (
            JointTargets {
                q: prev.q,
                ..JointTargets::default()
            },
            Solved::Held(e),
        ),
    }
}

/// What a window's points are computed from.
struct PointContext<'a> {
    src: &'a Sources<'a>,
    stiffness: f64,
    planned: &'a [PlannedPoint],
    /// Whether computed points get the derivatives that carry the feedback offset.
    derivatives: bool,
    /// The offset is zero from the window's start on: the points are the plan's.
    offset_zero: bool,
}

impl PointContext<'_> {
    /// `p` with the feedback offset at its time.
    fn carry(&self, p: &PlannedPoint, tk: f64) -> (JointTargets, [f64; DRIVEN_JOINTS]) {
        if self.offset_zero {
            (p.joints, p.offset)
        } else {
            p.shifted(&self.src.feedback.samples(tk))
        }
    }
}

/// The setpoints' state between ticks, and their buffers.
#[derive(Clone, Debug)]
pub struct Setpoints {
    /// The previous tick's own joint setpoint: held (at rest) when the legs cannot reach this
    /// tick's targets.
    previous: JointTargets,
    /// Diagnostic: the most recent setpoint computed (a tick's own or any window point, this
    /// tick or earlier) that had to be clamped or held, and why.
    last_fault: Option<BodyError>,
    statics: Statics,
    window: Vec<Setpoint>,
    /// Servo-sag offsets of the current window (now, then each point); reused.
    servo_offsets: Vec<[f64; DRIVEN_JOINTS]>,
    /// Time and positions of the previous window's first point: where the joints are being
    /// sent now, from which the next window may move only as fast as the velocity limits allow.
    anchor: Option<rate_limit::Anchor>,
    /// The planned points of the last window (and the one past it), in grid order, and what
    /// they were computed with; `planned_next` is the buffer the next window fills.
    planned: Vec<PlannedPoint>,
    planned_next: Vec<PlannedPoint>,
    planned_key: Option<PlannedKey>,
    /// The last window's first point's servo sag, under the key of its inputs.
    next_sag: Option<(SagKey, [f64; DRIVEN_JOINTS])>,
    /// Off: every window is computed from the plan anew (the reference the reuse is tested
    /// against).
    reuse: bool,
    /// Planned points reused so far.
    reused: u64,
}

impl Setpoints {
    pub fn new(model: &RobotModel, window_points: usize) -> Setpoints {
        Setpoints {
            previous: JointTargets::default(),
            last_fault: None,
            statics: Statics::new(model),
            window: Vec::with_capacity(window_points),
            servo_offsets: Vec::with_capacity(window_points + 1),
            anchor: None,
            planned: Vec::with_capacity(window_points + 2),
            planned_next: Vec::with_capacity(window_points + 2),
            planned_key: None,
            next_sag: None,
            reuse: true,
            reused: 0,
        }
    }

    /// Whether window points computed before are reused (on by default); off, every window
    /// is computed anew from the plan, which must give the same stream bit for bit.
    pub fn set_reuse(&mut self, on: bool) {
        self.reuse = on;
        self.planned.clear();
        self.planned_key = None;
    }

    pub fn window(&self) -> &[Setpoint] {
        &self.window
    }

    /// How many window points were reused instead of computed so far.
    pub fn reused(&self) -> u64 {
        self.reused
    }

    /// Room for a window of `points` points.
    pub fn reserve(&mut self, points: usize) {
        if self.window.capacity() < points {
            self.window.reserve(points - self.window.len());
        }
        for v in [&mut self.planned, &mut self.planned_next] {
            if v.capacity() < points + 2 {
                v.reserve(points + 2 - v.len());
            }
        }
    }

    pub fn last_fault(&self) -> Option<&BodyError> {
        self.last_fault.as_ref()
    }

    /// Joint targets for Cartesian targets, inside the limits: clamped where the IK exceeds a
    /// limit, `prev` held (at rest) where the legs cannot reach.
    fn joints_for(
        &mut self,
        model: &RobotModel,
        counters: &mut Counters,
        hip: &Motion,
        feet: &[Motion; 2],
        prev: &JointTargets,
    ) -> JointTargets {
        let (j, solved) = solve(model, hip, feet, prev);
        self.count(counters, solved);
        j
    }

    /// Counts a setpoint's fault and remembers it as the last.
    fn count(&mut self, counters: &mut Counters, solved: Solved) {
        match solved {
            Solved::Within => {}
            Solved::Clamped { fault, .. } => {
                counters.clamped_setpoints += 1;
                self.last_fault = Some(fault);
            }
            Solved::Held(fault) => {
                counters.unreachable_setpoints += 1;
                self.last_fault = Some(fault);
            }
        }
    }

    /// The status at `t` (its `last_fault` left empty); records the tick's joint setpoint and
    /// gives the feedback this tick's ZMPs.
    pub fn status(
        &mut self,
        t: f64,
        src: &Sources,
        kin: &mut Kinematics,
        counters: &mut Counters,
    ) -> (Status, ZmpPair) {
        let model = src.model;
        let (c, support, kind) = src.targets_at(t);
        let hip = c.hip;
        let feet = c.feet;
        let prev = self.previous;
        let joints = self.joints_for(model, counters, &hip, &feet, &prev);
        kin.update(model, &hip, &joints.q, &joints.qd, &joints.qdd);
        let (ground, poly) = support_of(model, support, &feet);
        let zmp_model = model_zmp(model, &kin.frames, ground);
        let live = src.sensors.live();
        let zmp_measured = if live {
            let mut acc = CopAccumulator::default();
            for (i, leg) in model.legs.iter().enumerate() {
                let forces = src.sensors.forces(Side::BOTH[i]);
                for (p, &f) in leg.sensors.iter().zip(forces) {
                    acc.add(
                        Point2::new(feet[i].p.x() + p.x(), feet[i].p.y() + p.y()),
                        f,
                        src.params.sensors.min_force,
                    );
                }
            }
            acc.cop().map(|c| c.at)
        } else {
            None
        };
        let model_margin = zmp_model.map_or(f64::NEG_INFINITY, |z| poly.signed_distance(z));
        let margin = match zmp_measured {
            Some(z) => poly.signed_distance(z),
            None => model_margin,
        };
        let (sch, local) = src.timeline.at(t);
        let swing_contact = match support {
            Support::Single(s) => src.sensors.loaded(s.other()),
            Support::Both => false,
        };
        self.previous = joints;
        let zmp = ZmpPair {
            measured: zmp_measured,
            model: zmp_model,
        };
        let status = Status {
            time: t,
            phase: kind,
            support,
            step: sch.phase.step,
            time_in_phase: local,
            phase_duration: sch.phase.duration,
            sensors_live: live,
            swing_contact,
            zmp_measured: zmp.measured,
            zmp_model: zmp.model,
            margin,
            model_margin,
            targets: c,
            feedback_offset: src.feedback.offset(t),
            joints,
            last_fault: None,
            tilt: None,
            halted: None,
        };
        (status, zmp)
    }

    /// The window after `t`: `window_points` setpoints on the control grid of period `dt`,
    /// from this tick's own `targets` and `joints` on, with the servo sag compensated. Points
    /// the last window computed from the same plan are reused ([`PlannedPoint`]).
    pub fn compute_window(
        &mut self,
        t: f64,
        dt: f64,
        src: &Sources,
        now: (&CartesianTargets, &JointTargets),
        kin: &mut Kinematics,
        counters: &mut Counters,
    ) {
        let model = src.model;
        let n = src.params.control.window_points as usize;
        let mut window = std::mem::take(&mut self.window);
        window.clear();
        let stiffness = src.params.servo.stiffness;
        let max_acceleration = src.params.control.max_joint_acceleration;
        let mut offsets = std::mem::take(&mut self.servo_offsets);
        offsets.clear();
        let mut planned = std::mem::take(&mut self.planned);
        // With no offset from now on, the points are the plan's as they are.
        let offset_zero = src.feedback.zero_from(t);
        let key = PlannedKey {
            dt,
            stiffness,
            derivatives: src.params.feedback.enabled || !offset_zero,
        };
        let valid = self.reuse && self.planned_key.as_ref().is_some_and(|k| k.matches(&key));
        if !valid {
            planned.clear();
        }
        let mut next = std::mem::take(&mut self.planned_next);
        next.clear();
        // Window times from the control grid's integer index: the same instant is the same
        // f64 in every window, so it falls on the same side of a trajectory knot in all of them.
        let grid = (t / dt).round();
        let (targets, joints) = now;
        if stiffness > 0.0 {
            // The servo sag now, for the first point's rate: the last window's first point's
            // where it was computed from the same inputs.
            let soles = [targets.feet[0].p.coords, targets.feet[1].p.coords];
            let (hip, q) = (targets.hip.p.coords, joints.q);
            let load = src.load_at(t);
            let key = SagKey::new(&hip, &q, &soles, load, stiffness);
            let offset = match self.next_sag.take().filter(|_| self.reuse) {
                Some((k, o)) if k == key => {
                    self.reused += 1;
                    o
                }
                _ => self.servo_offset(model, kin, hip, &q, &soles, load, stiffness),
            };
            offsets.push(offset);
        }
        let mut prev = *joints;
        // With a stiffness, one more point past the window, so that every point's rate comes
        // from the same central difference of the offsets, whichever window it is in.
        let last = if stiffness > 0.0 { n + 1 } else { n };
        // The point the servos are sent to next, and with a stiffness the one after (whose
        // sag gives that point's rate), are computed exactly with the feedback offset; the
        // rest of the window adds it to points reused from the plan.
        let exact = match (offset_zero, stiffness > 0.0) {
            (true, _) => 0,
            (false, true) => 2,
            (false, false) => 1,
        };
        for k in 1..=last {
            let g = grid + k as f64;
            let tk = g * dt;
            let cx = PointContext {
                src,
                stiffness,
                planned: &planned,
                derivatives: key.derivatives,
                offset_zero,
            };
            let (j, offset) = if k <= exact {
                self.exact_point(tk, &cx, &prev, kin, counters, k == 1)
            } else {
                self.planned_point(g, tk, &cx, &prev, &mut next, kin, counters)
            };
            if stiffness > 0.0 {
                offsets.push(offset);
            }
            if k <= n {
                window.push(Setpoint {
                    time: tk,
                    joints: j,
                });
            }
            prev = j;
        }
        self.planned_next = planned;
        self.planned = next;
        self.planned_key = self.reuse.then_some(key);
        if stiffness > 0.0 || !offset_zero {
            // Positions get the servo sag added, velocities its rate of change; then the
            // limits, always: neither the sag nor the feedback offset carried to reused points
            // went through the IK's limit check.
            for k in 0..window.len() {
                let j = &mut window[k].joints;
                if stiffness > 0.0 {
                    let (o, lo, hi) = (offsets[k + 1], offsets[k], offsets[k + 2]);
                    let span = 2.0 * dt;
                    for i in 0..DRIVEN_JOINTS {
                        j.q[i] += o[i];
                        j.qd[i] += (hi[i] - lo[i]) / span;
                    }
                }
                if model.clamp_to_limits(j) > 0 {
                    counters.clamped_setpoints += 1;
                }
            }
        }
        self.servo_offsets = offsets;
        // The first window has nothing before it to keep to: it starts where it is.
        let anchor = self.anchor.or_else(|| {
            window
                .first()
                .map(|sp| (sp.time, sp.joints.q, sp.joints.qd))
        });
        let Some(anchor) = anchor else {
            self.window = window;
            return;
        };
        self.anchor =
            rate_limit::limit_rates(model, max_acceleration, dt, anchor, &mut window, counters);
        self.window = window;
    }

    /// The joint setpoint at the window point `g` of the grid (time `tk`; `prev` held where
    /// the legs cannot reach), feedback offset included, and its servo-sag offset: from the
    /// last window's point if it has the point from the same plan, else computed and kept in
    /// `next` for the next window.
    #[allow(clippy::too_many_arguments)]
    fn planned_point(
        &mut self,
        g: f64,
        tk: f64,
        cx: &PointContext,
        prev: &JointTargets,
        next: &mut Vec<PlannedPoint>,
        kin: &mut Kinematics,
        counters: &mut Counters,
    ) -> (JointTargets, [f64; DRIVEN_JOINTS]) {
        let revision = cx.src.timeline.at_revision(tk).2;
        if let Some(p) = find(cx.planned, g, revision) {
            if let Some(fault) = &p.clamped {
                counters.clamped_setpoints += 1;
                self.last_fault = Some(fault.clone());
            }
            next.push(p.clone());
            self.reused += 1;
            return cx.carry(p, tk);
        }
        let (p, solved) = self.plan_point(g, tk, cx, prev, kin);
        let out = cx.carry(&p, tk);
        // A point held from the one before depends on more than the plan: never reused.
        let clamped = match &solved {
            Solved::Within => Some(None),
            Solved::Clamped { fault, held: false } => Some(Some(fault.clone())),
            Solved::Clamped { held: true, .. } | Solved::Held(_) => None,
        };
        if let (Some(clamped), true) = (clamped, self.reuse) {
            next.push(PlannedPoint { clamped, ..p });
        }
        self.count(counters, solved);
        out
    }

    /// The window point at `tk` from the plan with the feedback offset through the IK, and
    /// its servo-sag offset (`prev` held where the legs cannot reach); never kept for reuse,
    /// but with `remember` its sag is kept for the next tick's sag now.
    fn exact_point(
        &mut self,
        tk: f64,
        cx: &PointContext,
        prev: &JointTargets,
        kin: &mut Kinematics,
        counters: &mut Counters,
        remember: bool,
    ) -> (JointTargets, [f64; DRIVEN_JOINTS]) {
        let src = cx.src;
        let model = src.model;
        let (c, _, _) = src.targets_at(tk);
        let j = self.joints_for(model, counters, &c.hip, &c.feet, prev);
        let offset = if cx.stiffness > 0.0 {
            let load = src.load_at(tk);
            let soles = [c.feet[0].p.coords, c.feet[1].p.coords];
            let hip = c.hip.p.coords;
            let o = self.servo_offset(model, kin, hip, &j.q, &soles, load, cx.stiffness);
            if remember && self.reuse {
                let key = SagKey::new(&hip, &j.q, &soles, load, cx.stiffness);
                self.next_sag = Some((key, o));
            }
            o
        } else {
            [0.0; DRIVEN_JOINTS]
        };
        (j, offset)
    }

    /// The plan's point at `tk` (grid index `g`) without the feedback offset, with the
    /// derivatives that add it; `prev` (with its offset) held at rest where the legs cannot
    /// reach, its derivatives zero.
    fn plan_point(
        &self,
        g: f64,
        tk: f64,
        cx: &PointContext,
        prev: &JointTargets,
        kin: &mut Kinematics,
    ) -> (PlannedPoint, Solved) {
        let src = cx.src;
        let model = src.model;
        let revision = src.timeline.at_revision(tk).2;
        let c = src.plan_at(tk);
        let (j, solved) = solve(model, &c.hip, &c.feet, prev);
        let soles = [c.feet[0].p, c.feet[1].p];
        let held = matches!(solved, Solved::Clamped { held: true, .. } | Solved::Held(_));
        let jac = if held || !cx.derivatives {
            [[0.0; DRIVEN_JOINTS]; 2]
        } else {
            model
                .base_shift_jacobian(&c.hip.p, &soles)
                .unwrap_or([[0.0; DRIVEN_JOINTS]; 2])
        };
        let mut offset = [0.0; DRIVEN_JOINTS];
        let mut offset_jac = [[0.0; DRIVEN_JOINTS]; 2];
        if cx.stiffness > 0.0 {
            let load = src.load_at(tk);
            let soles = soles.map(|p| p.coords);
            let hip = c.hip.p.coords;
            offset = self.servo_offset(model, kin, hip, &j.q, &soles, load, cx.stiffness);
            let derivatives = if cx.derivatives { 2 } else { 0 };
            let pairs = jac.iter().zip(offset_jac.iter_mut()).take(derivatives);
            for (axis, (col, ocol)) in pairs.enumerate() {
                let mut h = hip;
                h[axis] += SAG_STEP;
                let q: [f64; DRIVEN_JOINTS] = std::array::from_fn(|i| j.q[i] + col[i] * SAG_STEP);
                let shifted = self.servo_offset(model, kin, h, &q, &soles, load, cx.stiffness);
                for i in 0..DRIVEN_JOINTS {
                    ocol[i] = (shifted[i] - offset[i]) / SAG_STEP;
                }
            }
        }
        // Near the IK's singularity the derivatives blow up: such a point carries no offset.
        let finite = |m: &[[f64; DRIVEN_JOINTS]; 2]| m.iter().flatten().all(|v| v.is_finite());
        let (jac, offset_jac) = if finite(&jac) && finite(&offset_jac) {
            (jac, offset_jac)
        } else {
            ([[0.0; DRIVEN_JOINTS]; 2], [[0.0; DRIVEN_JOINTS]; 2])
        };
        let p = PlannedPoint {
            grid: g,
            revision,
            joints: j,
            jac,
            offset,
            offset_jac,
            clamped: None,
        };
        (p, solved)
    }

    /// Static joint torques over the servo stiffness, for a pose.
    #[allow(clippy::too_many_arguments)]
    fn servo_offset(
        &self,
        model: &RobotModel,
        kin: &mut Kinematics,
        hip: nalgebra::Vector3<f64>,
        q: &[f64; DRIVEN_JOINTS],
        soles: &[nalgebra::Vector3<f64>; 2],
        load: [f64; 2],
        stiffness: f64,
    ) -> [f64; DRIVEN_JOINTS] {
        kin.update_positions(model, hip, q);
        let mut tau = [0.0; DRIVEN_JOINTS];
        self.statics.torques(model, kin, soles, load, &mut tau);
        tau.map(|t| t / stiffness)
    }
}
