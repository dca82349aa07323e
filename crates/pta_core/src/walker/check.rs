//! Model-based parameter checks: a parameter set is accepted only if the robot can stand with
//! it and walk with the largest steps it allows, planned exactly as the walker plans them.

use super::optimize;
use crate::config::{ConfigError, Params};
use crate::frames::Motion;
use crate::frames::{Odom, Point3, Side};
use crate::gait::planner::{self, StepCommand, StepStart};
use crate::gait::trajectory::{PhaseKind, Traj3};
use crate::robot::{BodyError, Kinematics, RobotModel};

/// The soles' start positions in odom: below the hips, on the ground.
pub(crate) fn start_feet(model: &RobotModel) -> [Point3<Odom>; 2] {
    std::array::from_fn(|i| {
        let h = model.legs[i].geometry.hip;
        Point3::new(h.x, h.y, 0.0)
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
    let base = Motion {
        p: hip,
        ..Motion::default()
    };
    let soles = feet.map(|f| Motion {
        p: f,
        ..Motion::default()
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
            let key = match e {
                WalkCheckError::Acceleration { .. } => "control.max_joint_acceleration",
                _ => name,
            };
            ConfigError::new(
                key,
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
    Acceleration {
        joint: String,
        value: f64,
        bound: f64,
    },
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
            WalkCheckError::Acceleration {
                joint,
                value,
                bound,
            } => write!(
                f,
                "{joint} accelerates at {value:.1} rad/s^2, beyond control.max_joint_acceleration {bound:.1} rad/s^2"
            ),
        }
    }
}

/// Plans a start, three steps and a stop with `cmd` exactly as the walker would, and samples
/// every phase at 100 Hz through the planning IK, the URDF limits, the acceleration bound and
/// the model ZMP: the model ZMP must stay inside the stance sole throughout single support.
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
        landing_bias: 0.0,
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
                // The planning IK passed at this sample: the joints' accelerations.
                let c = phase.eval(t);
                if let Ok(j) = model.solve_legs(&c.hip, &c.feet) {
                    let bound = params.control.max_joint_acceleration;
                    if let Some((i, a)) = j.qdd.iter().enumerate().find(|(_, a)| a.abs() > bound) {
                        return Err((
                            t0 + t,
                            WalkCheckError::Acceleration {
                                joint: model.joints[i].name.to_string(),
                                value: *a,
                                bound,
                            },
                        ));
                    }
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
            landing_bias: 0.0,
        };
    }
    let stop = planner::plan_stop(g, &start.hip, start.feet, start.step, start.stance.other());
    sample(&stop, t0)
}
