//! The per-tick controller. Pure and deterministic: time and inputs are arguments, nothing here
//! reads a clock, sleeps or touches a socket.
//!
//! The walk is an explicit mode machine ([`mode::Mode`]): the mode of the current phase holds
//! what that phase decides between ticks, and a transition consumes it and returns the next.
//! Around it: the walking [`Request`], the sensor state ([`Contact`]), parameter changes staged
//! for the next step boundary ([`ParamStaging`]), the plan ahead ([`Planner`]: the timeline of
//! scheduled phases and the step-design searches), the ZMP feedback on the hip
//! ([`HipFeedback`]) and the setpoints' state ([`Setpoints`]). [`Status`] is output only.
//!
//! Each [`Walker::tick`] at time `t`:
//! 1. decides whether the foot-pressure data is live (fresh on both soles) and updates each
//!    sole's contact state with hysteresis;
//! 2. lets the mode decide: start from a stand, an early touchdown (the single support ends
//!    there and the next step starts from the measured foot height), a late one (the swing
//!    foot keeps descending slowly to a bounded depth), the end of a phase;
//! 3. plans ahead far enough for the setpoint window: the next step's double + single support,
//!    its free choices made by the ZMP optimiser, or the stop and the stand after it;
//! 4. moves the hip against the measured-ZMP error (a bounded Hermite segment re-planned from
//!    the current offset and its velocity, so the hip stays C1);
//! 5. evaluates the targets now (status: phase, ZMPs, margin) and at the next window points,
//!    through the closed-form IK, never outside the URDF's joint limits.
//!
//! Every replacement of a phase starts from the position and velocity of what it replaces.

pub(crate) mod capture;
pub(crate) mod check;
pub(crate) mod contact;
pub(crate) mod context;
pub(crate) mod events;
pub(crate) mod fall;
pub(crate) mod feedback;
pub(crate) mod foothold;
pub(crate) mod landing_bias;
pub(crate) mod mode;
pub(crate) mod optimize;
pub(crate) mod output;
pub(crate) mod plan;
mod planned;
pub(crate) mod planning;
pub(crate) mod push;
pub(crate) mod rate_limit;
mod reactions;
pub(crate) mod request;
pub(crate) mod staging;
pub(crate) mod status;
pub(crate) mod timeline;
pub(crate) mod trunk;

pub use check::check_params;
pub use contact::{Contact, PressureReject};
pub use events::{Counters, Event, Touchdown};
pub use fall::FallCause;
pub use landing_bias::LandingBias;
pub use push::{CatchStep, Push, PushCause};
pub use status::{Setpoint, Status};
pub use trunk::{ImuReject, TrunkSample};

use crate::config::{ConfigError, Params};
use crate::frames::{Side, Support, GRAVITY};
use crate::gait::planner::{self, StepCommand};
use crate::gait::trajectory::{PhaseKind, Traj3};
use crate::robot::{BodyError, Kinematics, RobotModel};
use context::{TickContext, TickState};
use fall::FallMonitor;
use feedback::HipFeedback;
use mode::Mode;
use optimize::StepReport;
use output::{Setpoints, Sources};
use plan::Planner;
use push::PushMonitor;
use request::Request;
use staging::ParamStaging;
use std::sync::Arc;
use timeline::{Scheduled, Timeline};
use trunk::Trunk;

/// The walking controller.
pub struct Walker {
    model: Arc<RobotModel>,
    params: Params,
    staging: ParamStaging,
    /// Scratch kinematics: the design search, the status's dynamics, the servo statics.
    kin: Kinematics,
    mode: Mode,
    plan: Planner,
    request: Request,
    contact: Contact,
    feedback: HipFeedback,
    setpoints: Setpoints,
    counters: Counters,
    status: Status,
    events: Vec<Event>,
    /// The pelvis's attitude from the optional IMU.
    trunk: Trunk,
    fall: FallMonitor,
    push: PushMonitor,
    /// Why the walk was halted, until a zero command re-arms it.
    halted: Option<FallCause>,
}

impl Walker {
    /// A walker standing at the start pose at time `t`: feet below the hips on the ground,
    /// hip at the walking height. Fails if the parameters do not suit the robot.
    pub fn new(model: Arc<RobotModel>, params: Params, t: f64) -> Result<Walker, ConfigError> {
        check_params(&model, &params)?;
        let feet = check::start_feet(&model);
        let hip = planner::rest_pose(&params.gait, feet);
        let stand = planner::stand(hip, feet, 0);
        let request = if params.command.walk_on_start {
            let cmd = StepCommand {
                length: params.gait.step_length,
                lateral: params.gait.lateral_step,
            };
            if cmd.is_zero() {
                Request::Stand { cmd }
            } else {
                Request::Walk {
                    cmd,
                    steps_left: (params.command.steps > 0).then_some(params.command.steps),
                }
            }
        } else {
            Request::default()
        };
        let window_points = params.control.window_points as usize;
        let mut w = Walker {
            kin: Kinematics::for_dynamics(&model),
            mode: Mode::default(),
            plan: Planner::new(Scheduled::new(t, stand), model.foot_separation()),
            request,
            contact: Contact::default(),
            feedback: HipFeedback::default(),
            setpoints: Setpoints::new(&model, window_points),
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
                targets: Default::default(),
                feedback_offset: Default::default(),
                joints: Default::default(),
                last_fault: None,
                tilt: None,
                halted: None,
            },
            events: Vec::with_capacity(16),
            trunk: Trunk::default(),
            fall: FallMonitor::default(),
            push: PushMonitor::default(),
            halted: None,
            staging: ParamStaging::default(),
            params,
            model,
        };
        // A valid status before the first tick.
        w.compute_status(t);
        w.status.last_fault = w.setpoints.last_fault().cloned();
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
        self.staging.requested(&self.params)
    }

    /// Checks and schedules new parameters. Control, sensor, contact and feedback parameters
    /// take effect at the next tick; gait and command parameters at the next step boundary (at
    /// once when standing). On error nothing changes.
    pub fn set_params(&mut self, new: Params) -> Result<(), ConfigError> {
        if let Some(key) = self.params.read_only_change(&new) {
            return Err(ConfigError::new(
                key,
                "is read-only while the node runs (restart with the new value)",
            ));
        }
        check_params(&self.model, &new)?;
        self.generator_change_allowed(&new)?;
        self.set_params_checked(new);
        Ok(())
    }

    /// A change of `gait.generator` is taken only while standing (with no walk requested): the
    /// step being walked was planned by one generator, and the next would start from a state
    /// another one's pattern does not continue.
    pub fn generator_change_allowed(&self, new: &Params) -> Result<(), ConfigError> {
        let current = self.requested_params().gait.generator;
        if new.gait.generator != current && !matches!(self.mode, Mode::Standing(_)) {
            return Err(ConfigError::new(
                "gait.generator",
                format!(
                    "changes only while standing (the walker is in its {} phase); stop, then set {}",
                    self.status().phase.name(),
                    new.gait.generator.name()
                ),
            ));
        }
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
        self.params.fall = new.fall.clone();
        self.params.push = new.push.clone();
        self.setpoints
            .reserve(self.params.control.window_points as usize);
        self.staging.stage(new, &self.params);
    }

    /// Walking velocity command: the step length is `forward` times the step period, the
    /// lateral step `lateral` times it, each clamped to its maximum; applied at the next step
    /// boundary. Both zero: finish the step and stop in double support.
    ///
    /// After a halt (a predicted fall) a walk is refused until a zero command has been given:
    /// a command stream that was walking the robot when it nearly fell does not walk it on.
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
        let cmd = StepCommand {
            length: clamp(forward, p.command.max_step_length),
            lateral: clamp(lateral, p.command.max_lateral_step),
        };
        if self.halted.is_some() {
            if !cmd.is_zero() {
                return;
            }
            self.halted = None;
        }
        self.request = Request::walk(cmd);
    }

    /// Walks `steps` steps of the given length and lateral step, then stops.
    /// An explicit request: it also re-arms a walker that halted.
    pub fn walk_steps(&mut self, cmd: StepCommand, steps: u32) {
        self.halted = None;
        self.request = Request::steps(cmd, steps);
    }

    /// The step command in effect.
    pub fn command(&self) -> StepCommand {
        self.request.cmd()
    }

    /// The walking request.
    pub fn request(&self) -> &Request {
        &self.request
    }

    /// The walk's mode.
    pub fn mode(&self) -> &Mode {
        &self.mode
    }

    /// Takes one sole's force readings received at `now` (the walker's time base); a bad
    /// reading is refused, counted, and changes nothing.
    pub fn accept_pressure(
        &mut self,
        side: Side,
        now: f64,
        forces: &[f64],
    ) -> Result<(), PressureReject> {
        let r = self
            .contact
            .accept(&self.model, side, now, forces, &mut self.counters);
        let weight = self.model.total_mass * GRAVITY;
        r.inspect(|_| self.push.sole_sample(side, now, forces, weight))
    }

    /// Takes one IMU sample of the base link received at `now` (the walker's time base): its
    /// orientation quaternion (x, y, z, w) in a world frame with z up and its angular
    /// velocity in the base link's frame [rad/s]. A bad sample is refused, counted, and changes
    /// nothing.
    pub fn accept_imu(&mut self, now: f64, q: [f64; 4], w: [f64; 3]) -> Result<(), ImuReject> {
        self.trunk.accept(now, q, w)
    }

    /// IMU samples accepted and refused.
    pub fn imu_counts(&self) -> (u64, u64) {
        (self.trunk.accepted, self.trunk.rejected)
    }

    /// The gyro's bias as estimated from the IMU's orientation [rad/s, base link axes],
    /// taken off every rate the walker reads (zero before any IMU sample).
    pub fn gyro_bias(&self) -> [f64; 3] {
        self.trunk.gyro_bias.get()
    }

    /// The last push recognised (imu), if any.
    pub fn last_push(&self) -> Option<&Push> {
        self.push.last_push.as_ref()
    }

    /// The last time the pelvis was found tipping over its support (imu), if ever.
    pub fn last_tipping(&self) -> Option<&Push> {
        self.push.last_tipping.as_ref()
    }

    /// The latest push or tipping recognised: what a catch step answers.
    pub fn last_lean(&self) -> Option<&Push> {
        self.push.last_lean.as_ref()
    }

    /// Why the walk was halted, if it was and has not been re-armed.
    pub fn halted(&self) -> Option<&FallCause> {
        self.halted.as_ref()
    }

    /// Whether a reading of `forces` on `side` would change that sole's contact state (a
    /// touchdown or a release) at the next tick: a reading worth reacting to at once.
    pub fn pressure_changes_contact(&self, side: Side, forces: &[f64]) -> bool {
        self.contact.would_change(side, forces, &self.params)
    }

    /// Age of the older of the two soles' latest readings (infinite before any).
    pub fn sensor_age(&self, now: f64) -> f64 {
        self.contact.sensor_age(now)
    }

    pub fn status(&self) -> &Status {
        &self.status
    }
    pub fn window(&self) -> &[Setpoint] {
        self.setpoints.window()
    }
    pub fn events(&self) -> &[Event] {
        &self.events
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// The most recent setpoint (a tick's own or any window point) that had to be clamped or
    /// held, and why.
    pub fn last_fault(&self) -> Option<&BodyError> {
        self.setpoints.last_fault()
    }
    /// The free choices of the most recently planned step and how they scored.
    /// What the walker learned of how low each foot lands (see [`LandingBias`]).
    pub fn landing_bias(&self) -> &LandingBias {
        self.plan.landing_bias()
    }

    pub fn last_step_report(&self) -> Option<&StepReport> {
        self.plan.last_report()
    }
    /// Whether window points computed from an unchanged plan are reused (on by default). Off,
    /// every window is computed anew; the stream is the same bit for bit either way (tested).
    pub fn set_window_reuse(&mut self, on: bool) {
        self.setpoints.set_reuse(on);
    }

    /// Window points (and servo-sag offsets) reused instead of computed so far.
    pub fn reused_window_points(&self) -> u64 {
        self.setpoints.reused()
    }

    /// The phases planned so far.
    pub fn timeline(&self) -> &Timeline {
        self.plan.timeline()
    }

    /// True while walking or about to stop; false once standing with nothing to do.
    pub fn is_walking(&self) -> bool {
        !self.mode.is_standing() || self.request.is_walk()
    }

    /// Advances the controller to time `t` and computes the status and the setpoint window.
    pub fn tick(&mut self, t: f64) -> &Status {
        self.tick_with(t, true)
    }

    /// [`Walker::tick`] for a tick out of the fixed-rate cycle (a reaction to an input the
    /// moment it arrives): the same, without this tick's share of a step's design search, so
    /// that the reaction does not wait for it. The search's result does not depend on how it
    /// is spread over ticks, so neither does anything published.
    pub fn tick_out_of_cycle(&mut self, t: f64) -> &Status {
        self.tick_with(t, false)
    }

    fn tick_with(&mut self, t: f64, search: bool) -> &Status {
        self.events.clear();
        self.counters.ticks += 1;
        self.contact.update(t, &self.params, &mut self.events);
        if self.mode.is_standing() {
            // Standing: gait and command changes apply at once.
            self.staging.apply(&mut self.params, &mut self.events);
        }
        self.predict_fall(t);
        self.react_to_push(t);
        {
            let (mode, ctx, mut st) = self.parts(t);
            let m = std::mem::take(mode).start_if_asked(&ctx, &mut st);
            *mode = m.advance(&ctx, &mut st);
        }
        let dt = self.params.control_period();
        let horizon = t + (f64::from(self.params.control.window_points) + 1.0) * dt;
        self.plan_ahead(t, horizon);
        if search && !self.mode.is_standing() {
            let (_, ctx, mut st) = self.parts(t);
            planning::run_search_spread(&ctx, &mut st, horizon - t);
        }
        let in_single = self.mode.in_single_support();
        self.feedback
            .update(t, &self.params.feedback, self.contact.live(), in_single);
        self.compute_status(t);
        self.compute_window(t, dt);
        self.status.last_fault = self.setpoints.last_fault().cloned();
        self.status.tilt = self
            .trunk
            .live(t, self.params.fall.imu_timeout)
            .map(|s| s.tilt());
        self.status.halted = self.halted;
        &self.status
    }

    /// The mode, the tick's context and the state the mode and the planner may change.
    fn parts(&mut self, t: f64) -> (&mut Mode, TickContext<'_>, TickState<'_>) {
        let ctx = TickContext {
            t,
            model: &self.model,
            params: &self.params,
            next_gait: &self.staging.requested(&self.params).gait,
            sensors: &self.contact,
        };
        let st = TickState {
            plan: &mut self.plan,
            request: &mut self.request,
            kin: &mut self.kin,
            counters: &mut self.counters,
            events: &mut self.events,
        };
        (&mut self.mode, ctx, st)
    }

    /// Plans until the timeline reaches `horizon`.
    fn plan_ahead(&mut self, t: f64, horizon: f64) {
        for _ in 0..timeline::MAX_PHASES {
            let tl = self.plan.timeline();
            if tl.end_time() >= horizon || !tl.has_room(2) {
                return;
            }
            let last = *tl.last();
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
                    // A step boundary: staged gait and command changes apply here.
                    self.staging.apply(&mut self.params, &mut self.events);
                    let Support::Single(stance) = last.phase.support else {
                        return;
                    };
                    let (_, ctx, mut st) = self.parts(t);
                    planning::plan_after_single(&ctx, &mut st, &last, &end, feet, stance);
                }
                PhaseKind::Stop
                | PhaseKind::Start
                | PhaseKind::Double
                | PhaseKind::Halt
                | PhaseKind::Catch => {
                    let (_, _, mut st) = self.parts(t);
                    planning::plan_stand(&mut st, &last, &end);
                }
                PhaseKind::Stand => return,
            }
        }
    }

    fn compute_status(&mut self, t: f64) {
        let src = Sources {
            model: &self.model,
            params: &self.params,
            timeline: &self.plan.timeline,
            feedback: &self.feedback,
            sensors: &self.contact,
        };
        let (status, zmp) = self
            .setpoints
            .status(t, &src, &mut self.kin, &mut self.counters);
        self.feedback.remember(zmp);
        self.status = status;
    }

    fn compute_window(&mut self, t: f64, dt: f64) {
        let src = Sources {
            model: &self.model,
            params: &self.params,
            timeline: &self.plan.timeline,
            feedback: &self.feedback,
            sensors: &self.contact,
        };
        let now = (&self.status.targets, &self.status.joints);
        self.setpoints
            .compute_window(t, dt, &src, now, &mut self.kin, &mut self.counters);
    }
}
