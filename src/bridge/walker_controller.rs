//! The walker as the runtime's controller: ROS messages and parameters in, the walker's status
//! and setpoint window out as `joint_trajectory`, `~/state`, `~/zmp`, diagnostics and log
//! lines; cmd_vel validation, walk-on-start and the restart on a backward clock jump. No DDS:
//! the node (`ros/`) and `pta_walker replay` run the same code.

use std::sync::{Arc, OnceLock};

use super::controller::{Controller, Inputs, Outputs, TickInfo};
use super::generator_gate::GeneratorGate;
use super::markers::{MarkerBuilder, SoleForces};
use super::odometry::{joint_positions, odometry_message, tf_message};
use super::param_table::{ParamSet, ParamSpec, Validator};
use super::params::{from_core_value, NODE_INT_PARAMS, NODE_PARAMS};
use crate::msgs::{
    DiagnosticStatus, Duration as RosDuration, Header, Imu, JointTrajectory, JointTrajectoryPoint,
    KeyValue, Point, PointStamped, Time, Vector3, WalkState,
};
use pta_core::{
    forces_for_cop, wrench_cop, ConfigError, Event, LeggedOdometry, Params, PhaseKind,
    PressureReject, RobotModel, Side, Support, Touchdown, ValueKind, Walker, DESCRIPTORS,
    DRIVEN_JOINTS,
};
use ros_args::{LogSeverity, ParamValue};

/// The parameter groups this node owns: an override in one of them that names no parameter
/// is a typo and stops start-up (rclcpp would only warn).
pub const GROUPS: [&str; 12] = [
    "robot", "sensors", "control", "gait", "contact", "feedback", "servo", "command", "odometry",
    "markers", "fall", "push",
];

/// The declared parameters, from the descriptor table, with the bundled values as defaults.
pub fn param_specs(defaults: &Params) -> Vec<ParamSpec> {
    DESCRIPTORS
        .iter()
        .filter_map(|d| {
            let default = from_core_value(defaults.get(d.name)?);
            let mut s = ParamSpec::new(d.name, default, d.description);
            if d.read_only {
                s = s.read_only();
            }
            match (d.kind, d.range) {
                (ValueKind::Double, Some((lo, hi))) => s = s.double_range(lo, hi, 0.0),
                (ValueKind::Integer, Some((lo, hi))) => s = s.int_range(lo as i64, hi as i64, 1),
                _ => {}
            }
            if d.name == "gait.first_support" {
                s = s.constraints("left or right");
            }
            if d.name == "sensors.force_input" {
                s = s.constraints(&Params::FORCE_INPUTS.join(" or "));
            }
            Some(s)
        })
        .chain(NODE_PARAMS.iter().map(|(name, default, description)| {
            ParamSpec::new(name, ParamValue::String(default.to_string()), description).read_only()
        }))
        .chain(
            NODE_INT_PARAMS
                .iter()
                .map(|(name, default, (lo, hi), description)| {
                    ParamSpec::new(name, ParamValue::Integer(*default), description)
                        .int_range(*lo, *hi, 1)
                        .read_only()
                }),
        )
        .collect()
}

/// The typed parameters of a complete parameter set (every descriptor present).
pub fn params_from_set(set: &ParamSet) -> Result<Params, ConfigError> {
    let mut p = crate::bridge::params::bundled()
        .map_err(|e| ConfigError::new("bundled parameters", e.to_string()))?;
    for d in DESCRIPTORS {
        if let Some(v) = set.get(d.name) {
            super::params::set(&mut p, d.name, v)?;
        }
    }
    p.validate()?;
    Ok(p)
}

/// Checks a whole candidate set: types and ranges of the descriptor table, the cross-checks,
/// and — once the robot model is loaded — a planned walk within the URDF's limits.
pub fn validator(model: Arc<OnceLock<Arc<RobotModel>>>, gate: GeneratorGate) -> Validator {
    Box::new(move |set: &ParamSet| {
        let p = params_from_set(set).map_err(|e| e.to_string())?;
        gate.check(&p)?;
        if let Some(m) = model.get() {
            pta_core::check_params(m, &p).map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// Where the controller's log lines go: `/rosout` and stderr in the node ([`RosLogger`]), a
/// collection in `pta_walker replay` ([`CollectLog`]). Only the text goes through it: what the
/// controller publishes never depends on the logger.
pub trait WalkerLog {
    fn log(&self, level: LogSeverity, msg: &str);
    /// The logger's name (the node's fully qualified name), used in diagnostics.
    fn name(&self) -> &str;

    fn debug(&self, msg: &str) {
        self.log(LogSeverity::Debug, msg);
    }
    fn info(&self, msg: &str) {
        self.log(LogSeverity::Info, msg);
    }
    fn warn(&self, msg: &str) {
        self.log(LogSeverity::Warn, msg);
    }
    fn error(&self, msg: &str) {
        self.log(LogSeverity::Error, msg);
    }
}

/// A [`WalkerLog`] that keeps the lines (shared between clones), for offline runs.
#[derive(Clone, Debug, Default)]
pub struct CollectLog {
    name: String,
    lines: Arc<std::sync::Mutex<Vec<(LogSeverity, String)>>>,
}

impl CollectLog {
    pub fn new(name: impl Into<String>) -> Self {
        CollectLog {
            name: name.into(),
            lines: Arc::default(),
        }
    }

    /// The lines logged since the last call, oldest first.
    pub fn take(&self) -> Vec<(LogSeverity, String)> {
        match self.lines.lock() {
            Ok(mut g) => std::mem::take(&mut *g),
            Err(p) => std::mem::take(&mut *p.into_inner()),
        }
    }
}

impl WalkerLog for CollectLog {
    fn log(&self, level: LogSeverity, msg: &str) {
        let mut g = match self.lines.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        g.push((level, msg.to_string()));
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// The walker as a [`Controller`] of the runtime.
pub struct WalkerController {
    walker: Walker,
    joint_names: Vec<String>,
    /// ROS time of the walker's time zero (the first tick).
    epoch: Option<i64>,
    last_tick: Option<i64>,
    log: Box<dyn WalkerLog>,
    /// Fully qualified node name: the prefix of the diagnostic status names, as the runtime's.
    fqn: String,
    warned_turn: bool,
    /// A valid cmd_vel has arrived: from then on it, not command.walk_on_start, drives the walk.
    cmd_vel_seen: bool,
    rejected_cmd_vel: u64,
    last_rejection: Option<String>,
    rejections_logged: u64,
    odometry: LeggedOdometry,
    /// The newest measured joints (model order) and when they arrived (walker time).
    measured: Option<(f64, [f64; DRIVEN_JOINTS])>,
    /// Whether the last odometry update used the measured joints.
    odometry_measured: bool,
    rejected_joint_states: u64,
    rejected_imu: u64,
    rejected_wrench: u64,
    forces: SoleForces,
    markers: MarkerBuilder,
    /// Node time (ns) at or after which the next marker array is due.
    next_markers: Option<i64>,
    /// Where the validator learns whether a generator change may be taken.
    generator_gate: GeneratorGate,
}

impl WalkerController {
    /// The controller of `model` with `params`, logging through `log` (a [`RosLogger`] in the
    /// node, a [`CollectLog`] offline); `fqn` is the node's fully qualified name.
    /// Shares `gate` with the parameter validator: from the next tick on it tells the validator
    /// the generator in effect and whether the walker stands.
    pub fn set_generator_gate(&mut self, gate: GeneratorGate) {
        self.generator_gate = gate;
    }

    pub fn new(
        model: Arc<RobotModel>,
        params: Params,
        log: impl WalkerLog + 'static,
        fqn: &str,
    ) -> Result<Self, ConfigError> {
        let joint_names = model.joint_names().map(String::from).collect();
        let odometry = LeggedOdometry::new(&model);
        Ok(WalkerController {
            walker: Walker::new(model, params, 0.0)?,
            joint_names,
            epoch: None,
            last_tick: None,
            log: Box::new(log),
            fqn: fqn.to_string(),
            warned_turn: false,
            cmd_vel_seen: false,
            rejected_cmd_vel: 0,
            last_rejection: None,
            rejections_logged: 0,
            odometry,
            measured: None,
            odometry_measured: false,
            rejected_joint_states: 0,
            rejected_imu: 0,
            rejected_wrench: 0,
            forces: SoleForces::default(),
            markers: MarkerBuilder::default(),
            next_markers: None,
            generator_gate: GeneratorGate::default(),
        })
    }

    pub fn walker(&self) -> &Walker {
        &self.walker
    }

    /// Seconds on the walker's time base; a clock that jumps back (a restarted simulation)
    /// restarts the walker standing.
    fn time(&mut self, now: Time) -> f64 {
        let ns = now.to_nanos();
        if let Some(last) = self.last_tick {
            if ns < last {
                self.log.warn(&format!(
                    "the clock went back from {:.3} s to {:.3} s: restarting standing",
                    last as f64 * 1e-9,
                    ns as f64 * 1e-9
                ));
                let model = self.walker.model().clone();
                let params = self.walker.requested_params().clone();
                if let Ok(w) = Walker::new(model, params, 0.0) {
                    self.walker = w;
                }
                self.epoch = None;
                self.odometry.reset();
                self.markers.reset();
                self.next_markers = None;
                self.measured = None;
            }
        }
        self.last_tick = Some(ns);
        let epoch = *self.epoch.get_or_insert(ns);
        (ns - epoch) as f64 * 1e-9
    }

    fn reject(&mut self, what: String) {
        // The first few in full, then one line per thousand: a flood of bad messages must not
        // become a flood of log lines.
        if self.rejections_logged < 5 || self.rejections_logged % 1000 == 0 {
            self.log.warn(&format!("dropped {what}"));
        }
        self.rejections_logged += 1;
        self.last_rejection = Some(what);
    }

    /// `now` is the tick's time and `t` the same on the walker's time base; a sample is given
    /// to the walker at its arrival (`Latest::arrivals`), so freshness is judged by when the
    /// data came, not by when the tick took it.
    /// A tick: in the fixed-rate cycle (with the design search's share) or out of it.
    fn tick_walker(&mut self, tick: &TickInfo, inputs: &Inputs, in_cycle: bool) -> Outputs {
        let t = self.time(tick.now);
        self.take_inputs(tick.now, t, inputs);
        if in_cycle {
            self.walker.tick(t);
        } else {
            self.walker.tick_out_of_cycle(t);
        }
        self.generator_gate.publish(
            self.walker.requested_params().gait.generator,
            self.walker.status().phase == PhaseKind::Stand,
        );
        self.log_events();
        let mut out = self.outputs(tick.now, t);
        self.odometry_and_markers(tick.now, t, &mut out);
        out
    }

    fn take_inputs(&mut self, now: Time, t: f64, inputs: &Inputs) {
        for (side, input) in [
            (Side::Left, &inputs.foot_left),
            (Side::Right, &inputs.foot_right),
        ] {
            for (i, m) in input.batch.iter().enumerate() {
                let arrived = input.arrived_at(i, now, t);
                match self.walker.accept_pressure(side, arrived, &m.forces) {
                    Ok(()) => self.forces.set(side, &m.forces),
                    Err(e) => {
                        let reason = match e {
                            PressureReject::WrongLength { .. } => e.to_string(),
                            _ => format!("{e}: {:?}", m.forces),
                        };
                        self.reject(format!("foot_pressure/{side}: {reason}"));
                    }
                }
            }
        }
        let height = self.walker.requested_params().sensors.wrench_height;
        for (side, input) in [
            (Side::Left, &inputs.wrench_left),
            (Side::Right, &inputs.wrench_right),
        ] {
            for (i, m) in input.batch.iter().enumerate() {
                let arrived = input.arrived_at(i, now, t);
                let (f, tq) = (&m.wrench.force, &m.wrench.torque);
                let sensors = &self.walker.model().leg(side).sensors;
                let forces = match wrench_cop([f.x, f.y, f.z], [tq.x, tq.y, tq.z], height) {
                    Ok(Some((cop, fz))) => forces_for_cop(sensors, cop, fz),
                    Ok(None) => ([0.0; pta_core::MAX_SENSORS], sensors.len()),
                    Err(e) => {
                        self.rejected_wrench += 1;
                        self.reject(format!(
                            "foot_wrench/{side}: {e}: force ({}, {}, {}), torque ({}, {}, {})",
                            f.x, f.y, f.z, tq.x, tq.y, tq.z
                        ));
                        continue;
                    }
                };
                let (forces, n) = forces;
                match self.walker.accept_pressure(side, arrived, &forces[..n]) {
                    Ok(()) => self.forces.set(side, &forces[..n]),
                    Err(e) => self.reject(format!("foot_wrench/{side}: {e}")),
                }
            }
        }
        for (i, m) in inputs.joint_states.batch.iter().enumerate() {
            let arrived = inputs.joint_states.arrived_at(i, now, t);
            match joint_positions(self.walker.model(), m) {
                Ok(q) => self.measured = Some((arrived, q)),
                Err(e) => {
                    self.rejected_joint_states += 1;
                    self.reject(format!("joint_states: {e}"));
                }
            }
        }
        for (i, m) in inputs.imu.batch.iter().enumerate() {
            let arrived = inputs.imu.arrived_at(i, now, t);
            if let Err(e) = self.accept_imu(arrived, m) {
                self.rejected_imu += 1;
                self.reject(format!("imu: {e}"));
            }
        }
        for tw in &inputs.cmd_vel.batch {
            let (vx, vy, wz) = (tw.linear.x, tw.linear.y, tw.angular.z);
            if !(vx.is_finite() && vy.is_finite() && wz.is_finite()) {
                self.rejected_cmd_vel += 1;
                self.reject(format!("cmd_vel: not a finite velocity ({vx}, {vy}, {wz})"));
                continue;
            }
            if wz != 0.0 && !self.warned_turn {
                self.warned_turn = true;
                self.log.warn(
                    "cmd_vel angular.z ignored: the robot has no yaw joint, it walks straight and sideways only",
                );
            }
            self.cmd_vel_seen = true;
            self.walker.set_command(vx, vy);
        }
    }

    /// Walking on start (no cmd_vel yet): the walk follows gait.step_length / lateral_step and
    /// command.walk_on_start as they are now. The walker reads them only when it is created,
    /// so a live change of them is applied here: a new step length from the next step
    /// boundary on (like every gait change), walk_on_start true starts walking, false stops
    /// at the end of the step.
    fn follow_walk_on_start(&mut self, old: &Params, new: &Params) {
        if self.cmd_vel_seen {
            return;
        }
        let (og, ng) = (&old.gait, &new.gait);
        let (oc, nc) = (&old.command, &new.command);
        let toggled = oc.walk_on_start != nc.walk_on_start;
        let retarget = nc.walk_on_start
            && (og.step_length != ng.step_length
                || og.lateral_step != ng.lateral_step
                || old.step_period() != new.step_period());
        let cmd = pta_core::StepCommand {
            length: ng.step_length,
            lateral: ng.lateral_step,
        };
        if toggled && !nc.walk_on_start {
            self.walker.set_command(0.0, 0.0);
        } else if toggled && nc.steps > 0 {
            self.walker.walk_steps(cmd, nc.steps);
        } else if (toggled || retarget) && nc.steps == 0 {
            let period = new.step_period();
            self.walker
                .set_command(cmd.length / period, cmd.lateral / period);
        } else if retarget {
            // A bounded walk (command.steps > 0) keeps its step length: the walker does not
            // say how many of its steps are left, so the walk cannot be re-commanded here.
            self.log.warn(
                "gait.step_length / lateral_step changed during a walk of command.steps steps: \
                 it applies to the next walk",
            );
        }
    }

    /// One IMU sample: the base link's (or unnamed frame's) orientation and rate.
    fn accept_imu(&mut self, arrived: f64, m: &Imu) -> Result<(), String> {
        let base = &self.walker.params().robot.base_link;
        if !m.header.frame_id.is_empty() && &m.header.frame_id != base {
            return Err(format!(
                "frame {:?} is not the base link {base:?} (the node does not rotate an IMU \
                 mounted elsewhere)",
                m.header.frame_id
            ));
        }
        if m.orientation_covariance[0] == -1.0 {
            return Err("no orientation (orientation_covariance[0] = -1)".into());
        }
        let (o, w) = (&m.orientation, &m.angular_velocity);
        self.walker
            .accept_imu(arrived, [o.x, o.y, o.z, o.w], [w.x, w.y, w.z])
            .map_err(|e| e.to_string())
    }

    fn log_events(&self) {
        for e in self.walker.events() {
            match *e {
                Event::PhaseStarted {
                    kind,
                    support,
                    step,
                } => match kind {
                    PhaseKind::Start => self.log.info("starting to walk"),
                    PhaseKind::Stop => self.log.info(&format!("stopping after step {step}")),
                    PhaseKind::Stand => self.log.info("standing"),
                    PhaseKind::Single => self.log.debug(&format!(
                        "step {step}: single support on the {}",
                        support.name()
                    )),
                    PhaseKind::Double => self.log.debug(&format!("step {step}: double support")),
                    PhaseKind::Halt => self.log.warn(
                        "halting: feet down, hip lowered; a new walk needs a zero command first",
                    ),
                    PhaseKind::Catch => {}
                },
                Event::Touchdown {
                    side,
                    kind,
                    at,
                    height,
                } => match kind {
                    Touchdown::Early => self.log.info(&format!(
                        "{side} foot touched down early, {at:.3} s into the swing: higher ground{}",
                        height_note(height)
                    )),
                    Touchdown::LateSearch => self.log.info(&format!(
                        "{side} foot found no ground at the planned height: descending"
                    )),
                    Touchdown::Late => self.log.info(&format!(
                        "{side} foot touched down late, {at:.3} s into the swing: lower ground{}",
                        height_note(height)
                    )),
                    Touchdown::NoContact => self.log.warn(&format!(
                        "{side} foot found no ground within contact.late_descent_max: stopping here (a new cmd_vel walks on)"
                    )),
                    Touchdown::OnTime | Touchdown::Timed => {}
                },
                Event::DescentLimited { side, depth, asked } => self.log.warn(&format!(
                    "{side} foot: the search for lower ground ends {:.1} mm below the planned \
                     landing, where the legs end (contact.late_descent_max {:.1} mm)",
                    depth * 1e3,
                    asked * 1e3
                )),
                Event::FootholdRejected { side, cop, shift } => {
                    let (x, y) = (cop.x() * 1e3, cop.y() * 1e3);
                    match shift {
                        Some(d) => self.log.warn(&format!(
                            "{side} foothold rejected: its CoP stayed at ({x:.0}, {y:.0}) mm \
                             in the sole frame, only that part of the sole is supported; \
                             re-placing the foot {:.0} mm forward, {:.0} mm left",
                            d.x() * 1e3,
                            d.y() * 1e3
                        )),
                        None => self.log.warn(&format!(
                            "{side} foothold rejected (CoP at ({x:.0}, {y:.0}) mm in the sole \
                             frame) but kept: contact.foothold_retries re-placements used up"
                        )),
                    }
                }
                Event::PushRecognised(push) if push.is_push() => {
                    self.log.warn(&format!("push recognised: {push}"))
                }
                Event::PushRecognised(tip) => self.log.warn(&format!(
                    "tipping recognised (not a push: {}): {tip}",
                    if tip.ground_first {
                        "the ground jolted the soles first"
                    } else {
                        "the lean rate rose slowly, the stance sole tipping over its support"
                    }
                )),
                Event::CatchStep { side, step } => self.log.warn(&format!(
                    "catch step: the capture point ({:.0}, {:.0}) mm is beyond the stance sole; \
                     the {side} foot steps to ({:.0}, {:.0}) mm, then a stand",
                    step.capture_point.x() * 1e3,
                    step.capture_point.y() * 1e3,
                    step.landing.x() * 1e3,
                    step.landing.y() * 1e3
                )),
                Event::FallPredicted(cause) => {
                    self.log.error(&format!("fall predicted: {cause}; halting the walk"))
                }
                Event::SensorsLive(true) => self.log.info("foot pressure live: closed loop"),
                Event::SensorsLive(false) => self.log.warn(&format!(
                    "no fresh foot pressure for {} s: walking open loop",
                    self.walker.params().sensors.timeout
                )),
                Event::ParamsApplied => self
                    .log
                    .info("new gait parameters in effect from this step"),
            }
        }
    }

    /// `/tf`, `odom` and, when due, `~/markers`.
    fn odometry_and_markers(&mut self, now: Time, t: f64, out: &mut Outputs) {
        let p = self.walker.requested_params();
        let (timeout, min_force) = (p.sensors.timeout, p.sensors.min_force);
        let o = &p.odometry;
        let rate = p.markers.rate_hz;
        let s = self.walker.status();
        if o.enabled {
            let measured = self
                .measured
                .filter(|(at, _)| t - at <= timeout)
                .map(|(_, q)| q);
            self.odometry_measured = measured.is_some();
            let q = measured.unwrap_or(s.joints.q);
            let feet = [s.targets.feet[0].p, s.targets.feet[1].p];
            let model = self.walker.model();
            let e = *self.odometry.update(model, t, s.support, &q, feet);
            let soles = o.sole_target_frames.then_some((
                s,
                [
                    p.robot.left_sole_frame.as_str(),
                    p.robot.right_sole_frame.as_str(),
                ],
            ));
            out.tf = Some(tf_message(now, &o.odom_frame, &o.base_frame, &e, soles));
            out.odom = Some(odometry_message(now, &o.odom_frame, &o.base_frame, &e));
        }
        if rate > 0.0 {
            let ns = now.to_nanos();
            let period = (1e9 / rate).round() as i64;
            let due = self.next_markers.is_none_or(|next| ns >= next);
            if due {
                let next = self.next_markers.unwrap_or(ns) + period;
                self.next_markers = Some(if next <= ns { ns + period } else { next });
                out.markers = Some(self.markers.build(
                    now,
                    &o.odom_frame,
                    self.walker.model(),
                    s,
                    self.walker.timeline(),
                    &self.forces,
                    min_force,
                ));
            }
        } else {
            self.next_markers = None;
        }
    }

    fn outputs(&self, now: Time, t: f64) -> Outputs {
        let s = self.walker.status();
        let header = |frame: &str| Header {
            stamp: now,
            frame_id: frame.to_string(),
        };
        let points = self
            .walker
            .window()
            .iter()
            .map(|sp| JointTrajectoryPoint {
                positions: sp.joints.q.to_vec(),
                velocities: sp.joints.qd.to_vec(),
                accelerations: sp.joints.qdd.to_vec(),
                effort: Vec::new(),
                time_from_start: RosDuration::from_nanos(((sp.time - t) * 1e9).round() as i64),
            })
            .collect();
        let point = |p: pta_core::Point3<pta_core::Odom>| Point {
            x: p.x(),
            y: p.y(),
            z: p.z(),
        };
        let xy = |z: Option<pta_core::Point2<pta_core::Odom>>, height: f64| match z {
            Some(p) => Point {
                x: p.x(),
                y: p.y(),
                z: height,
            },
            None => Point {
                x: f64::NAN,
                y: f64::NAN,
                z: f64::NAN,
            },
        };
        let ground = match s.support {
            Support::Single(side) => s.targets.feet[side.index()].p.z(),
            Support::Both => 0.5 * (s.targets.feet[0].p.z() + s.targets.feet[1].p.z()),
        };
        let zmp_in_use = s.zmp_measured.or(s.zmp_model);
        Outputs {
            trajectory: Some(JointTrajectory {
                header: header(""),
                joint_names: self.joint_names.clone(),
                points,
            }),
            state: Some(WalkState {
                header: header("odom"),
                phase: s.phase.code(),
                phase_name: s.phase.name().to_string(),
                support: match s.support {
                    Support::Both => WalkState::SUPPORT_BOTH,
                    Support::Single(Side::Left) => WalkState::SUPPORT_LEFT,
                    Support::Single(Side::Right) => WalkState::SUPPORT_RIGHT,
                },
                step_index: s.step,
                time_in_phase: s.time_in_phase,
                phase_duration: s.phase_duration,
                sensors_live: s.sensors_live,
                swing_contact: s.swing_contact,
                zmp_measured: xy(s.zmp_measured, ground),
                zmp_model: xy(s.zmp_model, ground),
                stability_margin: s.margin,
                model_margin: s.model_margin,
                hip_target: point(s.targets.hip.p),
                left_foot_target: point(s.targets.feet[0].p),
                right_foot_target: point(s.targets.feet[1].p),
                hip_feedback_offset: Vector3 {
                    x: s.feedback_offset.x(),
                    y: s.feedback_offset.y(),
                    z: 0.0,
                },
            }),
            zmp: zmp_in_use.map(|z| PointStamped {
                header: header("odom"),
                point: xy(Some(z), ground),
            }),
            tf: None,
            odom: None,
            markers: None,
        }
    }
}

impl Controller for WalkerController {
    fn wants_tick_now(&self, inputs: &Inputs) -> bool {
        [
            (Side::Left, &inputs.foot_left),
            (Side::Right, &inputs.foot_right),
        ]
        .into_iter()
        .any(|(side, input)| {
            input
                .batch
                .iter()
                .any(|m| self.walker.pressure_changes_contact(side, &m.forces))
        })
    }

    fn tick(&mut self, tick: &TickInfo, inputs: &Inputs) -> Outputs {
        self.tick_walker(tick, inputs, true)
    }

    fn tick_now(&mut self, tick: &TickInfo, inputs: &Inputs) -> Outputs {
        self.tick_walker(tick, inputs, false)
    }

    fn parameters_changed(&mut self, changed: &[(String, ParamValue)], all: &ParamSet) {
        // The validator accepted this set (with the robot model) before it was applied.
        match params_from_set(all) {
            Ok(p) => {
                let names: Vec<&str> = changed.iter().map(|(n, _)| n.as_str()).collect();
                let standing = self.walker.status().phase == PhaseKind::Stand;
                let old = self.walker.requested_params().clone();
                self.walker.set_params_checked(p.clone());
                self.follow_walk_on_start(&old, &p);
                self.log.info(&format!(
                    "parameters set: {}{}",
                    names.join(", "),
                    if standing {
                        ""
                    } else {
                        " (gait changes apply at the next step)"
                    }
                ));
            }
            Err(e) => self
                .log
                .error(&format!("accepted parameters do not convert: {e}")),
        }
    }

    fn diagnostics(&self, _now: Time) -> Vec<DiagnosticStatus> {
        let w = &self.walker;
        let s = w.status();
        let c = w.counters();
        let age = w.sensor_age(s.time);
        let (level, message) = if s.sensors_live {
            (
                DiagnosticStatus::OK,
                format!("{}: closed loop", s.phase.name()),
            )
        } else if age.is_finite() {
            (
                DiagnosticStatus::WARN,
                format!(
                    "{}: open loop, foot pressure {age:.2} s old",
                    s.phase.name()
                ),
            )
        } else {
            (
                DiagnosticStatus::WARN,
                format!("{}: open loop, no foot pressure received", s.phase.name()),
            )
        };
        let (level, message) = match &s.halted {
            Some(cause) => (
                DiagnosticStatus::ERROR,
                format!("halted: fall predicted ({cause}); send a zero command, then walk again"),
            ),
            None if s.phase == PhaseKind::Catch => (
                DiagnosticStatus::WARN,
                match w.last_lean() {
                    Some(p) if p.is_push() => format!("catching a push ({p})"),
                    Some(p) => format!(
                        "catching the pelvis tipping over the stance sole's support, not a push \
                         ({p})"
                    ),
                    None => "catching a push".into(),
                },
            ),
            None => (level, message),
        };
        let f = |v: f64| format!("{v:.4}");
        let (imu_accepted, _) = w.imu_counts();
        let mut values = vec![
            KeyValue::new("phase", s.phase.name()),
            KeyValue::new("support", s.support.name()),
            KeyValue::new("step", s.step),
            KeyValue::new("sensors_live", s.sensors_live),
            KeyValue::new(
                "sensor_age_s",
                if age.is_finite() {
                    f(age)
                } else {
                    "never".into()
                },
            ),
            KeyValue::new("stability_margin_m", f(s.margin)),
            KeyValue::new("model_margin_m", f(s.model_margin)),
            KeyValue::new("steps_total", c.steps),
            KeyValue::new("early_touchdowns", c.early_touchdowns),
            KeyValue::new("late_touchdowns", c.late_touchdowns),
            KeyValue::new("landings_without_contact", c.landings_without_contact),
            KeyValue::new("limited_descents", c.limited_descents),
            KeyValue::new("rejected_wrong_length", c.rejected_wrong_length),
            KeyValue::new("rejected_not_finite", c.rejected_not_finite),
            KeyValue::new("rejected_negative_force", c.rejected_negative),
            KeyValue::new("rejected_cmd_vel", self.rejected_cmd_vel),
            KeyValue::new("rejected_joint_states", self.rejected_joint_states),
            KeyValue::new("rejected_imu", self.rejected_imu),
            KeyValue::new("accepted_imu", imu_accepted),
            KeyValue::new("imu_gyro_bias_radps", {
                let b = w.gyro_bias();
                format!("{:.3} {:.3} {:.3}", b[0], b[1], b[2])
            }),
            KeyValue::new(
                "trunk_tilt_deg",
                s.tilt
                    .map_or("no imu".into(), |t| format!("{:.2}", t.to_degrees())),
            ),
            KeyValue::new("falls_predicted", c.falls_predicted),
            KeyValue::new("pushes_recognised", c.pushes_recognised),
            KeyValue::new("tippings_recognised", c.tippings_recognised),
            KeyValue::new("catch_steps", c.catch_steps),
            KeyValue::new(
                "last_push",
                w.last_push()
                    .map_or(String::from("none"), |p| p.to_string()),
            ),
            KeyValue::new(
                "last_tipping",
                w.last_tipping()
                    .map_or(String::from("none"), |p| p.to_string()),
            ),
            KeyValue::new(
                "halted",
                s.halted.map_or(String::from("no"), |c| c.to_string()),
            ),
            KeyValue::new("rejected_wrench", self.rejected_wrench),
            KeyValue::new(
                "odometry_joints",
                if !w.requested_params().odometry.enabled {
                    "off"
                } else if self.odometry_measured {
                    "measured (joint_states)"
                } else {
                    "commanded"
                },
            ),
            KeyValue::new(
                "odometry_stance_changes",
                self.odometry.estimate().map_or(0, |e| e.stance_changes),
            ),
            KeyValue::new("accepted_pressure", c.accepted_pressure),
            KeyValue::new("clamped_setpoints", c.clamped_setpoints),
            KeyValue::new("unreachable_setpoints", c.unreachable_setpoints),
            KeyValue::new("rate_limited_setpoints", c.rate_limited_setpoints),
            KeyValue::new("synchronous_searches", c.synchronous_searches),
            KeyValue::new("foot_replacements", c.foot_replacements),
            KeyValue::new("footholds_kept", c.footholds_kept),
            KeyValue::new("landing_bias_left_m", f(w.landing_bias().bias(Side::Left))),
            KeyValue::new(
                "landing_bias_right_m",
                f(w.landing_bias().bias(Side::Right)),
            ),
        ];
        if let Some(r) = &self.last_rejection {
            values.push(KeyValue::new("last_rejection", r));
        }
        if let Some(e) = &s.last_fault {
            values.push(KeyValue::new("last_setpoint_fault", e));
        }
        if let Some(r) = w.last_step_report() {
            values.push(KeyValue::new("design.step", r.step));
            values.push(KeyValue::new(
                "design.hip_offset_x_m",
                f(r.design.hip_offset_x),
            ));
            values.push(KeyValue::new("design.x_h1_ratio", f(r.design.x_h1_ratio)));
            values.push(KeyValue::new(
                "design.lateral_shift_m",
                f(r.design.lateral_shift),
            ));
            values.push(KeyValue::new(
                "design.lateral_sway_m",
                f(r.design.lateral_sway),
            ));
            values.push(KeyValue::new(
                "design.model_margin_m",
                f(r.evaluation.ss_margin),
            ));
        }
        vec![DiagnosticStatus {
            level,
            name: format!("{}: walker", self.fqn),
            message,
            hardware_id: w.model().name.clone(),
            values,
        }]
    }
}

/// ", N mm above/below the planned ground" for a touchdown's log line (empty when unknown).
fn height_note(height: Option<f64>) -> String {
    match height {
        Some(h) if h >= 0.0 => format!(", {:.1} mm above the planned ground", h * 1e3),
        Some(h) => format!(", {:.1} mm below the planned ground", -h * 1e3),
        None => String::new(),
    }
}
