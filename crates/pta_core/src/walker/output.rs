//! The tick's outputs from the plan: the targets now and at the window points (the hip with
//! the feedback offset), their joint setpoints through the closed-form IK inside the URDF's
//! limits, the servo-sag compensation, the ZMPs and margins of the status.

use super::contact::Contact;
use super::events::Counters;
use super::feedback::{HipFeedback, ZmpPair};
use super::optimize::support_of;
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

    /// The planned weight shares at `t`.
    fn load_at(&self, t: f64) -> [f64; 2] {
        let (s, local) = self.timeline.at(t);
        s.phase.load_at(local)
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
        }
    }

    pub fn window(&self) -> &[Setpoint] {
        &self.window
    }

    /// Room for a window of `points` points.
    pub fn reserve(&mut self, points: usize) {
        if self.window.capacity() < points {
            self.window.reserve(points - self.window.len());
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
        match model.solve_legs(hip, feet) {
            Ok(j) => j,
            Err(BodyError::Limit(e)) => {
                let mut j = model.solve_legs_unchecked(hip, feet).unwrap_or(*prev);
                model.clamp_to_limits(&mut j);
                counters.clamped_setpoints += 1;
                self.last_fault = Some(BodyError::Limit(e));
                j
            }
            Err(e) => {
                counters.unreachable_setpoints += 1;
                self.last_fault = Some(e);
                JointTargets {
                    q: prev.q,
                    ..JointTargets::default()
                }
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
    /// from this tick's own `targets` and `joints` on, with the servo sag compensated.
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
        let (targets, joints) = now;
        if stiffness > 0.0 {
            let soles = [targets.feet[0].p.coords, targets.feet[1].p.coords];
            let (hip, q) = (targets.hip.p.coords, joints.q);
            let load = src.load_at(t);
            offsets.push(self.servo_offset(model, kin, hip, &q, &soles, load, stiffness));
        }
        // Window times from the control grid's integer index: the same instant is the same
        // f64 in every window, so it falls on the same side of a trajectory knot in all of them.
        let grid = (t / dt).round();
        let at = |k: usize| (grid + k as f64) * dt;
        let mut prev = *joints;
        for k in 1..=n {
            let tk = at(k);
            let j = self.point_at(tk, src, &prev, stiffness, &mut offsets, kin, counters);
            window.push(Setpoint {
                time: tk,
                joints: j,
            });
            prev = j;
        }
        if stiffness > 0.0 {
            // One more offset past the window, so that every point's rate comes from the same
            // central difference, whichever window it is in.
            self.point_at(
                at(n + 1),
                src,
                &prev,
                stiffness,
                &mut offsets,
                kin,
                counters,
            );
            // Positions get the servo sag added, velocities its rate of change; then the
            // limits, always.
            for k in 0..window.len() {
                let (o, lo, hi) = (offsets[k + 1], offsets[k], offsets[k + 2]);
                let span = 2.0 * dt;
                let j = &mut window[k].joints;
                for i in 0..DRIVEN_JOINTS {
                    j.q[i] += o[i];
                    j.qd[i] += (hi[i] - lo[i]) / span;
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

    /// The joint setpoint at window time `tk` (`prev` held where the legs cannot reach) and,
    /// with a servo stiffness, its servo-sag offset pushed onto `offsets`.
    #[allow(clippy::too_many_arguments)]
    fn point_at(
        &mut self,
        tk: f64,
        src: &Sources,
        prev: &JointTargets,
        stiffness: f64,
        offsets: &mut Vec<[f64; DRIVEN_JOINTS]>,
        kin: &mut Kinematics,
        counters: &mut Counters,
    ) -> JointTargets {
        let model = src.model;
        let (c, _, _) = src.targets_at(tk);
        let j = self.joints_for(model, counters, &c.hip, &c.feet, prev);
        if stiffness > 0.0 {
            let load = src.load_at(tk);
            let soles = [c.feet[0].p.coords, c.feet[1].p.coords];
            offsets.push(self.servo_offset(
                model,
                kin,
                c.hip.p.coords,
                &j.q,
                &soles,
                load,
                stiffness,
            ));
        }
        j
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
