//! The per-tick controller. Pure and deterministic: time and inputs are arguments, nothing here
//! reads a clock, sleeps or touches a socket.
//!
//! Each [`Walker::tick`] at time `t`:
//! 1. decides whether the foot-pressure data is live (fresh on both soles) and updates each
//!    sole's contact state with hysteresis;
//! 2. handles the walk's events: start from a stand, an early touchdown (the single support
//!    ends there and the next step starts from the measured foot height), a late one (the swing
//!    foot keeps descending slowly to a bounded depth), the end of a phase;
//! 3. plans ahead far enough for the setpoint window: the next step's double + single support,
//!    its free choices made by the ZMP optimiser, or the stop and the stand after it;
//! 4. moves the hip against the measured-ZMP error (a bounded Hermite segment re-planned from
//!    the current offset and its velocity, so the hip stays C1);
//! 5. evaluates the targets now (status: phase, ZMPs, margin) and at the next window points,
//!    through the closed-form IK, never outside the URDF's joint limits.
//!
//! The walk as a sequence of phases is the state machine: a phase is replaced by the next one
//! when it ends or an event cuts it short; every replacement starts from the position and
//! velocity of what it replaces.

pub mod optimize;
pub mod timeline;

use crate::config::MAX_SENSORS;
use crate::config::{ConfigError, Params};
use crate::frames::{Side, Support};
use crate::gait::hermite::{Cubic, Sample};
use crate::gait::planner::{self, StepCommand, StepStart};
use crate::gait::trajectory::{CartesianTargets, Motion, PhaseKind, Traj3};
use crate::robot::{BodyError, JointTargets, Kinematics, PointMotion, RobotModel};
use crate::zmp::{model_zmp, CopAccumulator, Xy};
use optimize::{point_motion, support_of, DesignSearch, StepReport};
use std::sync::Arc;
use timeline::{Scheduled, Timeline};

/// One point of the setpoint window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    /// Absolute time (the walker's time base).
    pub time: f64,
    pub joints: JointTargets,
}

/// Why a foot-pressure reading was dropped.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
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

/// How a swing ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Touchdown {
    /// Contact before the planned end: higher ground; the swing ended there.
    Early,
    /// Contact at the planned end.
    OnTime,
    /// No contact at the planned end: the foot kept descending.
    LateSearch,
    /// Contact found while descending beyond the planned height.
    Late,
    /// The descent reached its bound without contact; the robot stops in double support.
    NoContact,
    /// Open loop: the phase ended on time, with no sensors to confirm it.
    Timed,
}

/// What happened during a tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    PhaseStarted {
        kind: PhaseKind,
        support: Support,
        step: u32,
    },
    Touchdown {
        side: Side,
        kind: Touchdown,
        /// Time into the single support.
        at: f64,
    },
    SensorsLive(bool),
    ParamsApplied,
}

/// Running totals, for diagnostics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Counters {
    pub ticks: u64,
    pub steps: u64,
    pub early_touchdowns: u64,
    pub late_touchdowns: u64,
    pub landings_without_contact: u64,
    /// Setpoints with at least one joint clamped into its limits.
    pub clamped_setpoints: u64,
    /// Setpoints whose targets the legs could not reach (the previous setpoint was held).
    pub unreachable_setpoints: u64,
    pub rejected_wrong_length: u64,
    pub rejected_not_finite: u64,
    pub rejected_negative: u64,
    pub accepted_pressure: u64,
    /// Steps whose design search had to be finished inside one tick (a command or gait change
    /// shortly before the step boundary).
    pub synchronous_searches: u64,
}

/// The walker's state after a tick.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    pub time: f64,
    pub phase: PhaseKind,
    pub support: Support,
    pub step: u32,
    pub time_in_phase: f64,
    pub phase_duration: f64,
    pub sensors_live: bool,
    pub swing_contact: bool,
    pub zmp_measured: Option<Xy>,
    pub zmp_model: Option<Xy>,
    /// Margin of the ZMP in use: measured when live, model otherwise.
    pub margin: f64,
    pub model_margin: f64,
    /// Targets of this tick (hip including the feedback offset).
    pub targets: CartesianTargets,
    pub feedback_offset: [f64; 2],
    pub joints: JointTargets,
    /// The most recent setpoint that had to be clamped or held, and why.
    pub last_fault: Option<BodyError>,
}

#[derive(Clone, Copy, Debug)]
struct SoleInput {
    forces: [f64; MAX_SENSORS],
    n: usize,
    received: f64,
    valid: bool,
}

/// One coordinate of the feedback hip offset: a Hermite segment from `t0`.
#[derive(Clone, Copy, Debug)]
struct OffsetAxis {
    t0: f64,
    seg: Cubic,
    target: f64,
}

impl OffsetAxis {
    fn zero() -> OffsetAxis {
        OffsetAxis {
            t0: 0.0,
            seg: Cubic::constant(0.0, f64::INFINITY),
            target: 0.0,
        }
    }
    fn eval(&self, t: f64) -> Sample {
        let local = (t - self.t0).max(0.0);
        if local > self.seg.duration() {
            Sample::at_rest(self.seg.end().p)
        } else {
            self.seg.eval(local)
        }
    }
}

/// The walking controller.
pub struct Walker {
    model: Arc<RobotModel>,
    params: Params,
    pending: Option<Params>,
    kin: Kinematics,
    timeline: Timeline,
    separation: f64,
    cmd: StepCommand,
    walking: bool,
    steps_left: Option<u32>,
    soles: [SoleInput; 2],
    contact: [bool; 2],
    swing_released: bool,
    live: bool,
    offset: [OffsetAxis; 2],
    counters: Counters,
    status: Status,
    window: Vec<Setpoint>,
    events: Vec<Event>,
    last_report: Option<StepReport>,
    /// The design search for the next step to be planned.
    search: Option<DesignSearch>,
    /// The design of a planned step that an event dropped, to plan it again with.
    replan: Option<StepReport>,
    statics: crate::robot::statics::Statics,
    /// Servo-sag offsets of the current window (now, then each point); reused.
    servo_offsets: Vec<[f64; crate::robot::DRIVEN_JOINTS]>,
}

/// Measured cost of one design evaluation [s] (see the `optimise_step` benchmark), from which
/// the per-tick search budget is set; the budget only spreads the work, the result does not
/// depend on it.
const SEARCH_EVALUATION_COST: f64 = 25e-6;

impl Walker {
    /// A walker standing at the start pose at time `t`: feet below the hips on the ground,
    /// hip at the walking height. Fails if the parameters do not suit the robot.
    pub fn new(model: Arc<RobotModel>, params: Params, t: f64) -> Result<Walker, ConfigError> {
        check_params(&model, &params)?;
        let feet = start_feet(&model);
        let hip = planner::rest_pose(&params.gait, feet);
        let kin = Kinematics::for_dynamics(&model);
        let separation = model.foot_separation();
        let stand = planner::stand(hip, feet, 0);
        let mut w = Walker {
            kin,
            timeline: Timeline::new(Scheduled::new(t, stand)),
            separation,
            cmd: StepCommand::default(),
            walking: false,
            steps_left: None,
            soles: [SoleInput {
                forces: [0.0; MAX_SENSORS],
                n: 0,
                received: f64::NEG_INFINITY,
                valid: false,
            }; 2],
            contact: [false; 2],
            swing_released: false,
            live: false,
            offset: [OffsetAxis::zero(); 2],
            counters: Counters::default(),
            status: Status {
                time: t,
                phase: PhaseKind::Stand,
                support: Support::Both,
                step: 0,
                time_in_phase: 0.0,
                phase_duration: f64::INFINITY,
                sensors_live: false,
                swing_contact: false,
                zmp_measured: None,
                zmp_model: None,
                margin: 0.0,
                model_margin: 0.0,
                targets: CartesianTargets::default(),
                feedback_offset: [0.0; 2],
                joints: JointTargets::default(),
                last_fault: None,
            },
            window: Vec::with_capacity(params.control.window_points as usize),
            events: Vec::with_capacity(16),
            last_report: None,
            search: None,
            replan: None,
            statics: crate::robot::statics::Statics::new(&model),
            servo_offsets: Vec::with_capacity(params.control.window_points as usize + 1),
            pending: None,
            params,
            model,
        };
        if w.params.command.walk_on_start {
            w.cmd = StepCommand {
                length: w.params.gait.step_length,
                lateral: w.params.gait.lateral_step,
            };
            w.walking = !w.cmd.is_zero();
            w.steps_left = (w.params.command.steps > 0).then_some(w.params.command.steps);
        }
        // A valid status and window before the first tick.
        w.compute_status(t);
        Ok(w)
    }

    pub fn model(&self) -> &Arc<RobotModel> {
        &self.model
    }

    /// The parameters in effect (pending gait changes not included).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The parameters as they will be after pending changes are applied.
    pub fn requested_params(&self) -> &Params {
        self.pending.as_ref().unwrap_or(&self.params)
    }

    /// Checks and schedules new parameters. Control, sensor, contact and feedback parameters
    /// take effect at the next tick; gait and command parameters at the next step boundary (at
    /// once when standing). On error nothing changes.
    pub fn set_params(&mut self, new: Params) -> Result<(), ConfigError> {
        for d in crate::config::DESCRIPTORS.iter().filter(|d| d.read_only) {
            if new.get(d.name) != self.params.get(d.name) {
                return Err(ConfigError::new(
                    d.name,
                    "is read-only while the node runs (restart with the new value)",
                ));
            }
        }
        check_params(&self.model, &new)?;
        self.set_params_checked(new);
        Ok(())
    }

    /// [`Walker::set_params`] for a set that has passed [`check_params`] against this
    /// walker's model already (the node's parameter validator does that outside the control
    /// thread, where the check's planning costs nothing).
    pub fn set_params_checked(&mut self, new: Params) {
        self.params.control = new.control.clone();
        self.params.sensors = new.sensors.clone();
        self.params.contact = new.contact.clone();
        self.params.feedback = new.feedback.clone();
        let cap = self.params.control.window_points as usize;
        if self.window.capacity() < cap {
            self.window.reserve(cap - self.window.len());
        }
        if new.gait != self.params.gait || new.command != self.params.command {
            self.pending = Some(new);
        } else {
            self.pending = None;
        }
    }

    /// Walking velocity command: the step length is `forward` times the step period, the
    /// lateral step `lateral` times it, each clamped to its maximum; applied at the next step
    /// boundary. Both zero: finish the step and stop in double support.
    pub fn set_command(&mut self, forward: f64, lateral: f64) {
        let p = self.requested_params();
        let period = p.step_period();
        let clamp = |v: f64, max: f64| {
            if v.is_finite() {
                (v * period).clamp(-max, max)
            } else {
                0.0
            }
        };
        self.cmd = StepCommand {
            length: clamp(forward, p.command.max_step_length),
            lateral: clamp(lateral, p.command.max_lateral_step),
        };
        self.walking = !self.cmd.is_zero();
        if self.walking {
            self.steps_left = None;
        }
    }

    /// Walks `steps` steps of the given length and lateral step, then stops.
    pub fn walk_steps(&mut self, cmd: StepCommand, steps: u32) {
        self.cmd = cmd;
        self.walking = steps > 0;
        self.steps_left = Some(steps);
    }

    /// The step command in effect.
    pub fn command(&self) -> StepCommand {
        self.cmd
    }

    /// Takes one sole's force readings received at `now` (the walker's time base); a bad
    /// reading is refused, counted, and changes nothing.
    pub fn accept_pressure(
        &mut self,
        side: Side,
        now: f64,
        forces: &[f64],
    ) -> Result<(), PressureReject> {
        let expected = self.model.leg(side).sensors.len();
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
                PressureReject::WrongLength { .. } => self.counters.rejected_wrong_length += 1,
                PressureReject::NotFinite { .. } => self.counters.rejected_not_finite += 1,
                PressureReject::Negative { .. } => self.counters.rejected_negative += 1,
            }
            return Err(e);
        }
        let s = &mut self.soles[side.index()];
        s.forces[..expected].copy_from_slice(forces);
        s.n = expected;
        s.received = now;
        s.valid = true;
        self.counters.accepted_pressure += 1;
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

    pub fn status(&self) -> &Status {
        &self.status
    }
    pub fn window(&self) -> &[Setpoint] {
        &self.window
    }
    pub fn events(&self) -> &[Event] {
        &self.events
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// The free choices of the most recently planned step and how they scored.
    pub fn last_step_report(&self) -> Option<&StepReport> {
        self.last_report.as_ref()
    }
    /// The phases planned so far.
    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    /// True while walking or about to stop; false once standing with nothing to do.
    pub fn is_walking(&self) -> bool {
        self.timeline.current().phase.kind != PhaseKind::Stand || self.walking
    }

    /// Advances the controller to time `t` and computes the status and the setpoint window.
    pub fn tick(&mut self, t: f64) -> &Status {
        self.events.clear();
        self.counters.ticks += 1;
        self.update_sensors(t);
        self.start_if_asked(t);
        self.handle_phase_events(t);
        let dt = self.params.control_period();
        let horizon = t + (f64::from(self.params.control.window_points) + 1.0) * dt;
        self.plan_ahead(horizon);
        if self.timeline.current().phase.kind != PhaseKind::Stand {
            self.progress_search();
        }
        self.update_feedback(t);
        self.compute_status(t);
        self.compute_window(t, dt);
        &self.status
    }

    fn update_sensors(&mut self, t: f64) {
        let timeout = self.params.sensors.timeout;
        let live = self
            .soles
            .iter()
            .all(|s| s.valid && t - s.received <= timeout);
        if live != self.live {
            self.live = live;
            self.events.push(Event::SensorsLive(live));
        }
        let c = &self.params.contact;
        for (i, s) in self.soles.iter().enumerate() {
            if !live {
                self.contact[i] = false;
                continue;
            }
            let total: f64 = s.forces[..s.n].iter().sum();
            if self.contact[i] {
                if total <= c.release_force {
                    self.contact[i] = false;
                }
            } else if total >= c.touchdown_force {
                self.contact[i] = true;
            }
        }
    }

    fn apply_pending(&mut self) {
        if let Some(p) = self.pending.take() {
            self.params = p;
            self.events.push(Event::ParamsApplied);
        }
    }

    fn start_if_asked(&mut self, t: f64) {
        let cur = *self.timeline.current();
        if cur.phase.kind != PhaseKind::Stand {
            return;
        }
        self.apply_pending();
        if !self.walking || self.steps_left == Some(0) {
            self.walking = false;
            self.search = None;
            return;
        }
        let state = cur.phase.eval(t - cur.t0);
        let feet = [state.feet[0].p, state.feet[1].p];
        let ahead = (feet[0].x() - feet[1].x()) * self.cmd.length.signum();
        let stance = if ahead.abs() < 1e-3 {
            self.params.gait.first_support
        } else if ahead > 0.0 {
            Side::Left
        } else {
            Side::Right
        };
        let start = StepStart {
            hip: Motion::at_rest(state.hip.p),
            feet: [Traj3::hold(feet[0]), Traj3::hold(feet[1])],
            kind: PhaseKind::Start,
            stance,
            step: cur.phase.step + 1,
        };
        // The first step's design is searched while standing, a bounded number of evaluations
        // per tick; the walk starts at the tick the search completes.
        let fresh = self.search.as_ref().is_some_and(|s| {
            s.start() == &start && s.command() == self.cmd && s.gait() == &self.params.gait
        });
        if !fresh {
            self.search = Some(DesignSearch::new(
                &self.model,
                &self.params.gait,
                start,
                self.cmd,
                self.separation,
            ));
        }
        if !self.progress_search() {
            return;
        }
        let cur = self.timeline.current_mut();
        cur.phase.duration = t - cur.t0;
        self.drop_lookahead();
        self.push_step(&start, t);
    }

    /// Evaluations the design search may spend per tick: about a twentieth of the control
    /// period at the measured cost of an evaluation.
    fn search_budget(&self) -> usize {
        ((self.params.control_period() / SEARCH_EVALUATION_COST / 20.0) as usize).clamp(1, 64)
    }

    /// Advances the pending design search by this tick's budget; true when it is complete.
    fn progress_search(&mut self) -> bool {
        let budget = self.search_budget();
        match self.search.as_mut() {
            Some(s) => s.run(&self.model, &mut self.kin, budget),
            None => false,
        }
    }

    /// Schedules one step (double or first support, then single support) from `t0`, with the
    /// design kept from a dropped plan of the same step, or else the search's.
    fn push_step(&mut self, start: &StepStart, t0: f64) {
        let report = match self
            .replan
            .take()
            .filter(|r| r.step == start.step && r.stance == start.stance)
        {
            Some(r) => r,
            None => self.searched_design(start),
        };
        self.schedule_step(start, t0, report);
    }

    /// The design the search made for this step (completing it now if it is not complete,
    /// making it anew if the command or the gait changed since it began).
    fn searched_design(&mut self, start: &StepStart) -> StepReport {
        let usable = self.search.as_ref().is_some_and(|s| {
            s.command() == self.cmd
                && s.gait() == &self.params.gait
                && s.start().stance == start.stance
        });
        if !usable {
            self.search = Some(DesignSearch::new(
                &self.model,
                &self.params.gait,
                *start,
                self.cmd,
                self.separation,
            ));
        }
        let mut search = self.search.take().expect("set above");
        if !search.is_done() {
            self.counters.synchronous_searches += 1;
            search.run(&self.model, &mut self.kin, usize::MAX);
        }
        let mut report = search.report();
        report.step = start.step;
        report
    }

    /// Schedules the step with its design, then starts the search for the step after it.
    fn schedule_step(&mut self, start: &StepStart, t0: f64, report: StepReport) {
        let (ds, ss) = planner::plan_step(
            &self.params.gait,
            start,
            self.cmd,
            self.separation,
            &report.design,
        );
        self.timeline.push(Scheduled::new(t0, ds));
        self.timeline.push(Scheduled::new(t0 + ds.duration, ss));
        if let Some(n) = self.steps_left.as_mut() {
            *n = n.saturating_sub(1);
        }
        self.last_report = Some(report);
        // The next step starts where this single support ends, as planned; an early or late
        // touchdown moves that start a little, and the design found here still serves.
        let end = ss.end_state();
        let next = StepStart {
            hip: end.hip,
            feet: [Traj3::hold(end.feet[0].p), Traj3::hold(end.feet[1].p)],
            kind: PhaseKind::Double,
            stance: start.stance.other(),
            step: start.step + 1,
        };
        let gait = &self.requested_params().gait;
        self.search = Some(DesignSearch::new(
            &self.model,
            gait,
            next,
            self.cmd,
            self.separation,
        ));
    }

    fn handle_phase_events(&mut self, t: f64) {
        // Bounded: each pass ends a phase or changes one; a tick cannot span more phases than
        // the timeline holds.
        for _ in 0..2 * timeline::MAX_PHASES {
            let cur = *self.timeline.current();
            let local = t - cur.t0;
            if let Support::Single(stance) = cur.phase.support {
                let swing = stance.other();
                if !self.live && local >= cur.phase.duration && self.timeline.len() > 1 {
                    self.events.push(Event::Touchdown {
                        side: swing,
                        kind: Touchdown::Timed,
                        at: cur.phase.duration,
                    });
                }
                if self.live && self.ss_event(&cur, local, swing) {
                    continue;
                }
            }
            if t >= cur.end() && self.timeline.len() > 1 {
                self.timeline.pop_front();
                let next = self.timeline.current();
                if next.phase.kind == PhaseKind::Single {
                    self.counters.steps += 1;
                    self.swing_released = false;
                }
                self.events.push(Event::PhaseStarted {
                    kind: next.phase.kind,
                    support: next.phase.support,
                    step: next.phase.step,
                });
                continue;
            }
            break;
        }
    }

    /// Touchdown handling in single support with live sensors. True if the timeline changed.
    /// Each single support's end is decided once: a touchdown that cuts it, or the judgement
    /// at its planned end (on time, search deeper, or no ground).
    fn ss_event(&mut self, cur: &Scheduled, local: f64, swing: Side) -> bool {
        if cur.resolved {
            return false;
        }
        let loaded = self.contact[swing.index()];
        if !loaded {
            self.swing_released = true;
        }
        let c = &self.params.contact;
        let nominal = cur.nominal;
        let min_t = c.min_swing_fraction * nominal;
        if loaded && local < cur.phase.duration {
            let early = local < nominal && self.swing_released && local >= min_t;
            let late = cur.extended && local >= nominal;
            if early || late {
                let kind = if early {
                    Touchdown::Early
                } else {
                    Touchdown::Late
                };
                if early {
                    self.counters.early_touchdowns += 1;
                } else {
                    self.counters.late_touchdowns += 1;
                }
                self.events.push(Event::Touchdown {
                    side: swing,
                    kind,
                    at: local,
                });
                let now = self.timeline.current_mut();
                now.phase.duration = local.max(1e-6);
                now.resolved = true;
                self.drop_lookahead();
                return true;
            }
            return false;
        }
        if local < cur.phase.duration {
            return false;
        }
        // At the planned end the foot is on the ground it expected, at rest, and carries
        // little until the double support shifts the weight: touching (above the release
        // level of the hysteresis) is enough.
        let touching = loaded || self.sole_force(swing) > c.release_force;
        if touching {
            self.events.push(Event::Touchdown {
                side: swing,
                kind: if cur.extended {
                    Touchdown::Late
                } else {
                    Touchdown::OnTime
                },
                at: local,
            });
            if cur.extended {
                self.counters.late_touchdowns += 1;
            }
            self.timeline.current_mut().resolved = true;
            return false;
        }
        if !cur.extended && c.late_descent_max > 0.0 {
            self.extend_descent(swing);
            self.events.push(Event::Touchdown {
                side: swing,
                kind: Touchdown::LateSearch,
                at: local,
            });
            return true;
        }
        // No ground within reach: do not walk on into it. The step ends in double support and
        // the robot stops there, until a new command.
        self.counters.landings_without_contact += 1;
        self.events.push(Event::Touchdown {
            side: swing,
            kind: Touchdown::NoContact,
            at: local,
        });
        self.timeline.current_mut().resolved = true;
        self.walking = false;
        self.drop_lookahead();
        true
    }

    /// Total force of one sole's latest reading.
    fn sole_force(&self, side: Side) -> f64 {
        let s = &self.soles[side.index()];
        s.forces[..s.n].iter().sum()
    }

    /// The ground is lower than planned: the swing foot keeps descending, C1 from rest: it
    /// accelerates to the late-descent speed within the settle time, descends at that speed and
    /// comes to rest `late_descent_max` below the planned landing height. The hip comes to rest.
    fn extend_descent(&mut self, swing: Side) {
        let c = &self.params.contact;
        let (v, depth, ramp) = (c.late_descent_speed, c.late_descent_max, c.settle_time);
        let cur = self.timeline.current_mut();
        // Ramps of `ramp` seconds cover v ramp / 2 each; shorten them if the depth is small.
        let ramp = ramp.min(depth / v);
        let cruise = (depth - v * ramp) / v;
        let foot = &mut cur.phase.feet[swing.index()];
        let z0 = foot.axes[2].end().p;
        let z1 = z0 - 0.5 * v * ramp;
        let z2 = z1 - v * cruise;
        let mut axis = foot.axes[2].then(Cubic::hermite(z0, 0.0, z1, -v, ramp));
        if cruise > 0.0 {
            axis = axis.then(Cubic::hermite(z1, -v, z2, -v, cruise));
        }
        foot.axes[2] = axis.then(Cubic::hermite(z2, -v, z0 - depth, 0.0, ramp));
        let descent = 2.0 * ramp + cruise.max(0.0);
        let hip = &mut cur.phase.hip.axes[0];
        let x = hip.end();
        let stop = (0.5 * descent).max(ramp);
        *hip = hip.then(Cubic::hermite(x.p, x.v, x.p + 0.5 * x.v * stop, 0.0, stop));
        cur.phase.duration += descent;
        cur.extended = true;
        self.drop_lookahead();
    }

    /// Forgets what was planned after the current phase (an event changed where it starts):
    /// its single supports give back their step counts, and the design chosen for the first
    /// of them is kept, to plan that step again from the new start without searching anew.
    fn drop_lookahead(&mut self) {
        let dropped = (1..self.timeline.len())
            .filter(|&i| self.timeline.get(i).phase.kind == PhaseKind::Single)
            .count() as u32;
        if dropped > 0 {
            if let Some(n) = self.steps_left.as_mut() {
                *n += dropped;
            }
            self.replan = self.last_report.clone();
        }
        self.timeline.truncate_after_current();
    }

    /// Plans until the timeline reaches `horizon`.
    fn plan_ahead(&mut self, horizon: f64) {
        for _ in 0..timeline::MAX_PHASES {
            if self.timeline.end_time() >= horizon || !self.timeline.has_room(2) {
                return;
            }
            let last = *self.timeline.last();
            let end_t = last.end();
            let end = last.phase.eval(last.phase.duration);
            let settle = self.params.contact.settle_time;
            let feet: [Traj3; 2] = std::array::from_fn(|i| {
                let m = &end.feet[i];
                if m.v.coords.norm() > 1e-12 {
                    planner::settle(m, settle)
                } else {
                    Traj3::hold(m.p)
                }
            });
            match last.phase.kind {
                PhaseKind::Single => {
                    self.apply_pending();
                    let Support::Single(stance) = last.phase.support else {
                        return;
                    };
                    if !self.walking || self.steps_left == Some(0) {
                        self.walking = false;
                        self.search = None;
                        let stop = planner::plan_stop(
                            &self.params.gait,
                            &end.hip,
                            feet,
                            last.phase.step,
                            stance,
                        );
                        self.timeline.push(Scheduled::new(end_t, stop));
                    } else {
                        let start = StepStart {
                            hip: end.hip,
                            feet,
                            kind: PhaseKind::Double,
                            stance: stance.other(),
                            step: last.phase.step + 1,
                        };
                        self.push_step(&start, end_t);
                    }
                }
                PhaseKind::Stop | PhaseKind::Start | PhaseKind::Double => {
                    let stand =
                        planner::stand(end.hip.p, [end.feet[0].p, end.feet[1].p], last.phase.step);
                    self.timeline.push(Scheduled::new(end_t, stand));
                }
                PhaseKind::Stand => return,
            }
        }
    }

    fn update_feedback(&mut self, t: f64) {
        let f = &self.params.feedback;
        let in_single = self.timeline.current().phase.kind == PhaseKind::Single;
        let target = if !(f.enabled && self.live) {
            Some([0.0, 0.0])
        } else if in_single {
            // The receding-horizon Hermite below is a second-order system with damping ratio
            // 2/sqrt(6) = 0.82: it overshoots a change of its target by at most 1.2 %, so a
            // target within 97 % of the bound keeps the hip within it.
            let bound = 0.97 * f.max_hip_shift;
            match (self.status.zmp_measured, self.status.zmp_model) {
                (Some(m), Some(p)) => Some(std::array::from_fn(|i| {
                    (-f.zmp_gain * (m[i] - p[i])).clamp(-bound, bound)
                })),
                _ => None,
            }
        } else {
            None
        };
        let Some(target) = target else { return };
        let settle = f.settle_time;
        for (i, axis) in self.offset.iter_mut().enumerate() {
            // An unchanged target: the segment under way reaches it exactly.
            if (target[i] - axis.target).abs() < 1e-9 {
                continue;
            }
            let now = axis.eval(t);
            *axis = OffsetAxis {
                t0: t,
                seg: Cubic::hermite(now.p, now.v, target[i], 0.0, settle),
                target: target[i],
            };
        }
    }

    /// Cartesian targets at `t` including the feedback offset on the hip.
    fn targets_at(&self, t: f64) -> (CartesianTargets, Support, PhaseKind) {
        let (s, local) = self.timeline.at(t);
        let mut c = s.phase.eval(local);
        for (i, axis) in self.offset.iter().enumerate() {
            let o = axis.eval(t);
            c.hip.p.coords[i] += o.p;
            c.hip.v.coords[i] += o.v;
            c.hip.a.coords[i] += o.a;
        }
        (c, s.phase.support, s.phase.kind)
    }

    /// Joint targets for Cartesian targets, inside the limits: clamped where the IK exceeds a
    /// limit, the previous targets held (at rest) where the legs cannot reach.
    fn joints_for(
        &mut self,
        hip: &PointMotion,
        feet: &[PointMotion; 2],
        prev: &JointTargets,
    ) -> JointTargets {
        match self.model.solve_legs(hip, feet) {
            Ok(j) => j,
            Err(BodyError::Limit(e)) => {
                let mut j = self.model.solve_legs_unchecked(hip, feet).unwrap_or(*prev);
                self.model.clamp_to_limits(&mut j);
                self.counters.clamped_setpoints += 1;
                self.status.last_fault = Some(BodyError::Limit(e));
                j
            }
            Err(e) => {
                self.counters.unreachable_setpoints += 1;
                self.status.last_fault = Some(e);
                JointTargets {
                    q: prev.q,
                    ..JointTargets::default()
                }
            }
        }
    }

    fn compute_status(&mut self, t: f64) {
        let (c, support, kind) = self.targets_at(t);
        let hip = point_motion(&c.hip);
        let feet = [point_motion(&c.feet[0]), point_motion(&c.feet[1])];
        let prev = self.status.joints;
        let joints = self.joints_for(&hip, &feet, &prev);
        self.kin
            .update(&self.model, &hip, &joints.q, &joints.qd, &joints.qdd);
        let (ground, poly) = support_of(&self.model, support, &feet);
        let zmp_model = model_zmp(&self.model, &self.kin.frames, ground);
        let zmp_measured = if self.live {
            let mut acc = CopAccumulator::default();
            for (i, leg) in self.model.legs.iter().enumerate() {
                let s = &self.soles[i];
                for (k, p) in leg.sensors.iter().enumerate().take(s.n) {
                    acc.add(
                        feet[i].p.x + p.x(),
                        feet[i].p.y + p.y(),
                        s.forces[k],
                        self.params.sensors.min_force,
                    );
                }
            }
            acc.cop().map(|c| c.xy)
        } else {
            None
        };
        let model_margin = zmp_model.map_or(f64::NEG_INFINITY, |z| poly.signed_distance(z));
        let margin = match zmp_measured {
            Some(z) => poly.signed_distance(z),
            None => model_margin,
        };
        let (sch, local) = self.timeline.at(t);
        let swing_contact = match support {
            Support::Single(s) => self.contact[s.other().index()],
            Support::Both => false,
        };
        let st = &mut self.status;
        st.time = t;
        st.phase = kind;
        st.support = support;
        st.step = sch.phase.step;
        st.time_in_phase = local;
        st.phase_duration = sch.phase.duration;
        st.sensors_live = self.live;
        st.swing_contact = swing_contact;
        st.zmp_measured = zmp_measured;
        st.zmp_model = zmp_model;
        st.margin = margin;
        st.model_margin = model_margin;
        st.targets = c;
        st.feedback_offset = [self.offset[0].eval(t).p, self.offset[1].eval(t).p];
        st.joints = joints;
    }

    fn compute_window(&mut self, t: f64, dt: f64) {
        let n = self.params.control.window_points as usize;
        let mut window = std::mem::take(&mut self.window);
        window.clear();
        let stiffness = self.params.servo.stiffness;
        let mut offsets = std::mem::take(&mut self.servo_offsets);
        offsets.clear();
        if stiffness > 0.0 {
            let s = &self.status;
            let soles = [s.targets.feet[0].p.coords, s.targets.feet[1].p.coords];
            let (hip, q) = (s.targets.hip.p.coords, s.joints.q);
            let load = self.load_at(t);
            offsets.push(self.servo_offset(hip, &q, &soles, load, stiffness));
        }
        // Window times from the control grid's integer index: the same instant is the same
        // f64 in every window, so it falls on the same side of a trajectory knot in all of them.
        let grid = (t / dt).round();
        let at = |k: usize| (grid + k as f64) * dt;
        let mut prev = self.status.joints;
        for k in 1..=n {
            let tk = at(k);
            let (c, _, _) = self.targets_at(tk);
            let hip = point_motion(&c.hip);
            let feet = [point_motion(&c.feet[0]), point_motion(&c.feet[1])];
            let j = self.joints_for(&hip, &feet, &prev);
            if stiffness > 0.0 {
                let load = self.load_at(tk);
                let soles = [feet[0].p, feet[1].p];
                offsets.push(self.servo_offset(hip.p, &j.q, &soles, load, stiffness));
            }
            window.push(Setpoint {
                time: tk,
                joints: j,
            });
            prev = j;
        }
        if stiffness > 0.0 {
            // One more offset past the window, so that every point's rate comes from the same
            // central difference, whichever window it is in.
            let tk = at(n + 1);
            let (c, _, _) = self.targets_at(tk);
            let hip = point_motion(&c.hip);
            let feet = [point_motion(&c.feet[0]), point_motion(&c.feet[1])];
            let j = self.joints_for(&hip, &feet, &prev);
            let soles = [feet[0].p, feet[1].p];
            let load = self.load_at(tk);
            offsets.push(self.servo_offset(hip.p, &j.q, &soles, load, stiffness));
            // Positions get the servo sag added, velocities its rate of change; then the
            // limits, always.
            for k in 0..window.len() {
                let (o, lo, hi) = (offsets[k + 1], offsets[k], offsets[k + 2]);
                let span = 2.0 * dt;
                let j = &mut window[k].joints;
                for i in 0..crate::robot::DRIVEN_JOINTS {
                    j.q[i] += o[i];
                    j.qd[i] += (hi[i] - lo[i]) / span;
                }
                if self.model.clamp_to_limits(j) > 0 {
                    self.counters.clamped_setpoints += 1;
                }
            }
        }
        self.servo_offsets = offsets;
        self.window = window;
    }

    /// Static joint torques over the servo stiffness, for a pose.
    fn servo_offset(
        &mut self,
        hip: nalgebra::Vector3<f64>,
        q: &[f64; crate::robot::DRIVEN_JOINTS],
        soles: &[nalgebra::Vector3<f64>; 2],
        load: [f64; 2],
        stiffness: f64,
    ) -> [f64; crate::robot::DRIVEN_JOINTS] {
        self.kin.update_positions(&self.model, hip, q);
        let mut tau = [0.0; crate::robot::DRIVEN_JOINTS];
        self.statics
            .torques(&self.model, &self.kin, soles, load, &mut tau);
        tau.map(|t| t / stiffness)
    }

    /// The planned weight shares at `t`.
    fn load_at(&self, t: f64) -> [f64; 2] {
        let (s, local) = self.timeline.at(t);
        s.phase.load_at(local)
    }
}

/// The soles' start positions in odom: below the hips, on the ground.
fn start_feet(model: &RobotModel) -> [crate::frames::Point3<crate::frames::Odom>; 2] {
    std::array::from_fn(|i| {
        let h = model.legs[i].geometry.hip;
        crate::frames::Point3::new(h.x, h.y, 0.0)
    })
}

/// Checks parameters against the robot: the model-free checks, the sensor counts, the stand
/// pose, and a walk at the largest allowed steps (forward, backward and sideways), planned by
/// the optimiser exactly as the walker would plan it and sampled within the URDF's limits.
pub fn check_params(model: &RobotModel, params: &Params) -> Result<(), ConfigError> {
    params.validate()?;
    for (side, frames, name) in [
        (
            Side::Left,
            &params.sensors.left_frames,
            "sensors.left_frames",
        ),
        (
            Side::Right,
            &params.sensors.right_frames,
            "sensors.right_frames",
        ),
    ] {
        if frames.len() != model.leg(side).sensors.len() {
            return Err(ConfigError::new(
                name,
                format!(
                    "{} frames, but the model was built with {}",
                    frames.len(),
                    model.leg(side).sensors.len()
                ),
            ));
        }
    }
    let g = &params.gait;
    let feet = start_feet(model);
    let hip = planner::rest_pose(g, feet);
    let base = PointMotion {
        p: hip.coords,
        ..PointMotion::default()
    };
    let soles = feet.map(|f| PointMotion {
        p: f.coords,
        ..PointMotion::default()
    });
    model.solve_legs(&base, &soles).map_err(|e| {
        ConfigError::new(
            "gait.hip_height",
            format!("{} m: the stand pose is not possible: {e}", g.hip_height),
        )
    })?;
    let mut kin = Kinematics::for_dynamics(model);
    let max_len = params.command.max_step_length;
    let max_lat = params.command.max_lateral_step;
    let plans = [
        (
            StepCommand {
                length: max_len,
                lateral: 0.0,
            },
            "command.max_step_length",
        ),
        (
            StepCommand {
                length: -max_len,
                lateral: 0.0,
            },
            "command.max_step_length",
        ),
        (
            StepCommand {
                length: 0.0,
                lateral: max_lat,
            },
            "command.max_lateral_step",
        ),
        (
            StepCommand {
                length: g.step_length,
                lateral: g.lateral_step,
            },
            "gait.step_length",
        ),
    ];
    let separation = model.foot_separation();
    for (cmd, name) in plans {
        if cmd.is_zero() {
            continue;
        }
        check_walk(model, params, &mut kin, cmd, separation).map_err(|(t, e)| {
            ConfigError::new(
                name,
                format!(
                    "with these gait parameters, a walk with steps of {:.3} m forward and {:.3} m sideways (the largest {name} allows) is not possible: {t:.2} s after its start {e}",
                    cmd.length, cmd.lateral
                ),
            )
        })?;
    }
    Ok(())
}

/// Why a test walk of [`check_params`] failed.
#[derive(Debug)]
enum WalkCheckError {
    Body(BodyError),
    Margin(f64),
}

impl std::fmt::Display for WalkCheckError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WalkCheckError::Body(e) => write!(f, "{e}"),
            WalkCheckError::Margin(m) => write!(
                f,
                "the model ZMP {:.4} m outside the stance sole in single support (no choice of the planner keeps it inside)",
                -m
            ),
        }
    }
}

/// Plans a start, three steps and a stop with `cmd` exactly as the walker would, and samples
/// every phase at 100 Hz through the planning IK, the URDF limits and the model ZMP: the model
/// ZMP must stay inside the stance sole throughout single support.
fn check_walk(
    model: &RobotModel,
    params: &Params,
    kin: &mut Kinematics,
    cmd: StepCommand,
    separation: f64,
) -> Result<(), (f64, WalkCheckError)> {
    let g = &params.gait;
    let feet = start_feet(model);
    let hip = planner::rest_pose(g, feet);
    let mut start = StepStart {
        hip: Motion::at_rest(hip),
        feet: [Traj3::hold(feet[0]), Traj3::hold(feet[1])],
        kind: PhaseKind::Start,
        stance: g.first_support,
        step: 1,
    };
    let mut t0 = 0.0;
    let mut sample =
        |phase: &crate::gait::trajectory::Phase, t0: f64| -> Result<(), (f64, WalkCheckError)> {
            let n = (phase.duration * 100.0).ceil().max(1.0) as usize;
            for i in 0..=n {
                let t = phase.duration * i as f64 / n as f64;
                let m = optimize::sample_margins(model, kin, phase, t, &g.planning_limits())
                    .map_err(|e| (t0 + t, WalkCheckError::Body(e)))?;
                if phase.kind == PhaseKind::Single && m.signed < 0.0 {
                    return Err((t0 + t, WalkCheckError::Margin(m.signed)));
                }
            }
            Ok(())
        };
    for _ in 0..3 {
        let report = {
            let mut scratch = Kinematics::for_dynamics(model);
            optimize::optimise(model, g, start, cmd, separation, &mut scratch)
        };
        let (ds, ss) = planner::plan_step(g, &start, cmd, separation, &report.design);
        sample(&ds, t0)?;
        sample(&ss, t0 + ds.duration)?;
        t0 += ds.duration + ss.duration;
        let end = ss.end_state();
        start = StepStart {
            hip: end.hip,
            feet: [Traj3::hold(end.feet[0].p), Traj3::hold(end.feet[1].p)],
            kind: PhaseKind::Double,
            stance: start.stance.other(),
            step: start.step + 1,
        };
    }
    let stop = planner::plan_stop(g, &start.hip, start.feet, start.step, start.stance.other());
    sample(&stop, t0)
}
