//! Property tests over random valid parameters and random poses.

// The independent URDF forward kinematics shared with the node crate's tests.
#[path = "../../../tests/common/mod.rs"]
mod common;
#[path = "../src/testing.rs"]
mod testing;

use common::Urdf;
use proptest::prelude::*;
use pta_core::Cubic;
use pta_core::Scheduled;
use pta_core::StepCommand;
use pta_core::{Kinematics, Motion};
use pta_core::{Params, RobotModel, Support, Walker};
use pta_core::{PhaseKind, Point3};
use std::collections::HashMap;
use std::sync::Arc;

fn model_and_params() -> (Arc<RobotModel>, Params) {
    let p = testing::bundled_params().expect("params");
    (Arc::new(testing::bundled_model(&p).expect("model")), p)
}

fn close(a: &Motion, b: &Motion, tol: f64) -> Result<(), String> {
    let dp = (a.p - b.p).coords.norm();
    let dv = (a.v - b.v).coords.norm();
    if dp <= tol && dv <= tol {
        Ok(())
    } else {
        Err(format!(
            "position differs by {dp:.3e} m, velocity by {dv:.3e} m/s"
        ))
    }
}

/// Gait parameters around the bundled ones, kept where Dany Walker can walk.
fn gait_strategy() -> impl Strategy<Value = Vec<(&'static str, f64)>> {
    (
        0.8f64..4.0,      // Ts
        0.4f64..2.0,      // Td
        -0.1f64..0.1,     // step length
        0.01f64..0.035,   // swing height
        0.35f64..0.65,    // tv ratio
        0.0f64..0.03,     // v_xhs
        -0.02f64..0.02,   // a0
        0.0f64..0.03,     // v_yhs
        0.19f64..0.2,     // hip height
        0.15f64..0.45,    // hip travel ratio
        -0.015f64..0.015, // lateral step
    )
        .prop_map(|(ts, td, l, zh, tv, vx, a0, vy, h, tr, ly)| {
            vec![
                ("gait.single_support_duration", ts),
                ("gait.double_support_duration", td),
                ("gait.start_duration", td),
                ("gait.step_length", l),
                ("gait.swing_height", zh),
                ("gait.tv_ratio", tv),
                ("gait.hip_velocity_x", vx),
                ("gait.hip_acceleration_x", a0),
                ("gait.hip_velocity_y", vy),
                ("gait.hip_height", h),
                ("gait.hip_travel_ratio", tr),
                ("gait.lateral_step", ly),
            ]
        })
}

/// Walks `steps` steps at 200 Hz open loop; returns every phase as it became current, the
/// walker, and the largest limit excess seen in any published setpoint.
fn walk(
    model: &Arc<RobotModel>,
    params: Params,
    steps: u32,
) -> Result<(Vec<Scheduled>, Walker, f64), String> {
    let cmd = StepCommand {
        length: params.gait.step_length,
        lateral: params.gait.lateral_step,
    };
    let period = params.step_period();
    let mut w = Walker::new(model.clone(), params, 0.0).map_err(|e| e.to_string())?;
    w.walk_steps(cmd, steps);
    let mut phases: Vec<Scheduled> = vec![*w.timeline().current()];
    let mut excess: f64 = 0.0;
    let dt = 0.005;
    let end = (f64::from(steps) + 3.0) * period + 5.0;
    let mut t = 0.0;
    while t < end {
        w.tick(t);
        let cur = *w.timeline().current();
        let last = phases.last().copied();
        if last.map(|l| l.t0 != cur.t0 || l.phase.kind != cur.phase.kind) == Some(true) {
            // The phase before it may have been cut short: keep its final version.
            if let Some(prev) = phases.last_mut() {
                *prev = w_prev_version(prev, &cur);
            }
            phases.push(cur);
        }
        for sp in w.window() {
            for (j, info) in model.joints.iter().enumerate() {
                excess = excess
                    .max(info.lower - sp.joints.q[j])
                    .max(sp.joints.q[j] - info.upper);
            }
        }
        t += dt;
    }
    Ok((phases, w, excess))
}

/// A phase cut short by what followed (a stand left for a start, an early touchdown) ends
/// where the next begins.
fn w_prev_version(prev: &Scheduled, next: &Scheduled) -> Scheduled {
    let mut p = *prev;
    if next.t0 < prev.t0 + prev.phase.duration - 1e-9 {
        p.phase.duration = next.t0 - prev.t0;
    }
    p
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, max_global_rejects: 200, .. ProptestConfig::default() })]

    #[test]
    fn hermite_meets_its_boundary_conditions(p0 in -1.0f64..1.0, v0 in -1.0f64..1.0, p1 in -1.0f64..1.0, v1 in -1.0f64..1.0, t in 0.01f64..10.0) {
        let c = Cubic::hermite(p0, v0, p1, v1, t);
        let (s, e) = (c.eval(0.0), c.eval(t));
        let tol = 1e-9 * (1.0 + 1.0 / t);
        prop_assert!((s.p - p0).abs() < tol && (s.v - v0).abs() < tol);
        prop_assert!((e.p - p1).abs() < tol && (e.v - v1).abs() < tol);
    }

    /// Every Cartesian target is C1 across every phase boundary, the swing foot leaves and lands
    /// at rest, and no published joint setpoint leaves the URDF limits — for any parameters the
    /// walker accepts.
    #[test]
    fn walks_are_c1_and_inside_the_limits(overrides in gait_strategy()) {
        let (model, mut params) = model_and_params();
        for (k, v) in &overrides {
            params.set(k, &pta_core::Value::Double(*v)).map_err(|e| TestCaseError::fail(e.to_string()))?;
        }
        let accepted = pta_core::check_params(&model, &params);
        prop_assume!(accepted.is_ok(), "refused: {:?}", accepted.err());
        let (phases, w, excess) = walk(&model, params, 4).map_err(TestCaseError::fail)?;
        prop_assert!(excess <= 0.0, "a setpoint is {excess} rad outside its limits");
        prop_assert_eq!(w.counters().clamped_setpoints, 0);
        prop_assert_eq!(w.counters().unreachable_setpoints, 0);
        let kinds: Vec<PhaseKind> = phases.iter().map(|p| p.phase.kind).collect();
        prop_assert_eq!(kinds.iter().filter(|k| **k == PhaseKind::Single).count(), 4, "{:?}", kinds);
        prop_assert_eq!(*kinds.last().expect("phases"), PhaseKind::Stand);
        for pair in phases.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            prop_assert!((a.t0 + a.phase.duration - b.t0).abs() < 1e-9);
            let end = a.phase.eval(a.phase.duration);
            let start = b.phase.eval(0.0);
            for (what, x, y) in [("hip", end.hip, start.hip), ("left sole", end.feet[0], start.feet[0]), ("right sole", end.feet[1], start.feet[1])] {
                close(&x, &y, 1e-9).map_err(|e| TestCaseError::fail(format!("{what} from {:?} to {:?} at t={}: {e}", a.phase.kind, b.phase.kind, b.t0)))?;
            }
        }
        for s in phases.iter().filter(|s| s.phase.kind == PhaseKind::Single) {
            let Support::Single(stance) = s.phase.support else { unreachable!() };
            let swing = &s.phase.feet[stance.other().index()];
            prop_assert!(swing.eval(0.0).v.coords.norm() < 1e-12, "lift-off velocity");
            prop_assert!(swing.eval(s.phase.duration).v.coords.norm() < 1e-12, "touchdown velocity");
            let stance_foot = &s.phase.feet[stance.index()];
            prop_assert!(stance_foot.eval(0.5 * s.phase.duration).v.coords.norm() == 0.0, "stance foot moves");
        }
    }

    /// Closed-form IK, then the URDF's forward kinematics (independent implementation), gives
    /// back the sole targets within 1e-9 m.
    #[test]
    fn ik_then_fk_returns_the_targets(hx in -0.02f64..0.02, hy in -0.06f64..0.06, hz in 0.17f64..0.21,
                                      lx in -0.08f64..0.08, ly in 0.03f64..0.09, lz in 0.0f64..0.03,
                                      rx in -0.08f64..0.08, ry in -0.09f64..-0.03, rz in 0.0f64..0.03) {
        let (model, _) = model_and_params();
        let base = Motion { p: Point3::new(hx, hy, hz), ..Motion::default() };
        let soles = [
            Motion { p: Point3::new(lx, ly, lz), ..Motion::default() },
            Motion { p: Point3::new(rx, ry, rz), ..Motion::default() },
        ];
        let j = model.solve_legs_unchecked(&base, &soles);
        prop_assume!(j.is_ok());
        let j = j.expect("reachable");
        let urdf = Urdf::bundled();
        let q: HashMap<String, f64> = model.joint_names().map(String::from).zip(j.q).collect();
        for (i, frame) in ["l_sole", "r_sole"].iter().enumerate() {
            let pose = urdf.pose(base.p.coords, &q, frame);
            let err = (pose.translation.vector - soles[i].p.coords).norm();
            prop_assert!(err < 1e-9, "{frame}: {err:.3e} m");
            // Feet flat: the sole frame is parallel to the base.
            prop_assert!(pose.rotation.angle() < 1e-9, "{frame} tilted by {}", pose.rotation.angle());
        }
    }

    /// The window's reused points carry the feedback hip offset through the legs' Jacobian
    /// (`RobotModel::base_shift_jacobian`): against the exact IK of the shifted hip, for
    /// offsets up to 1 cm in x and y (the default `feedback.max_hip_shift`), what is left is
    /// the second-order error: at most 0.015 rad on any joint and a quarter of the error of
    /// leaving the offset out (`PROPTEST_CASES=3000` passes too).
    #[test]
    fn the_base_shift_jacobian_carries_a_hip_offset_to_second_order(
        hx in -0.03f64..0.03, hy in -0.05f64..0.05, hz in 0.18f64..0.2,
        lx in -0.05f64..0.05, rx in -0.05f64..0.05, lz in 0.0f64..0.03,
        ox in -0.01f64..0.01, oy in -0.01f64..0.01) {
        let (model, _) = model_and_params();
        let base = Point3::new(hx, hy, hz);
        let soles = [Point3::new(lx, 0.056, lz), Point3::new(rx, -0.056, 0.0)];
        let rest = soles.map(Motion::at_rest);
        let shifted = Point3::new(hx + ox, hy + oy, hz);
        let (j0, j1) = (
            model.solve_legs_unchecked(&Motion::at_rest(base), &rest),
            model.solve_legs_unchecked(&Motion::at_rest(shifted), &rest),
        );
        prop_assume!(j0.is_ok() && j1.is_ok());
        let (q0, q1) = (j0.expect("reachable").q, j1.expect("reachable").q);
        let jac = model.base_shift_jacobian(&base, &soles).expect("reachable");
        let mut worst = 0.0f64;
        let mut uncorrected = 0.0f64;
        for i in 0..10 {
            let linear = q0[i] + jac[0][i] * ox + jac[1][i] * oy;
            worst = worst.max((linear - q1[i]).abs());
            uncorrected = uncorrected.max((q0[i] - q1[i]).abs());
        }
        prop_assert!(worst <= 0.015 && worst <= 0.25 * uncorrected + 1e-9,
            "linear error {worst} rad (without the offset {uncorrected})");
    }

    /// The model ZMP of a static pose is the ground projection of the centre of mass (computed
    /// independently from the URDF).
    #[test]
    fn static_zmp_is_the_com_projection(hx in -0.03f64..0.03, hy in -0.05f64..0.05, hz in 0.18f64..0.2,
                                        lx in -0.05f64..0.05, rx in -0.05f64..0.05, lz in 0.0f64..0.03) {
        let (model, _) = model_and_params();
        let base = Motion { p: Point3::new(hx, hy, hz), ..Motion::default() };
        let soles = [
            Motion { p: Point3::new(lx, 0.056, lz), ..Motion::default() },
            Motion { p: Point3::new(rx, -0.056, 0.0), ..Motion::default() },
        ];
        let j = model.solve_legs_unchecked(&base, &soles);
        prop_assume!(j.is_ok());
        let j = j.expect("reachable");
        let mut kin = Kinematics::new(&model);
        kin.update(&model, &base, &j.q, &[0.0; 10], &[0.0; 10]);
        let zmp = pta_core::model_zmp(&model, &kin.frames, 0.0).expect("supported");
        let urdf = Urdf::bundled();
        let q: HashMap<String, f64> = model.joint_names().map(String::from).zip(j.q).collect();
        let com = urdf.centre_of_mass(base.p.coords, &q);
        prop_assert!((zmp.x() - com.x).abs() < 1e-12 && (zmp.y() - com.y).abs() < 1e-12,
            "ZMP ({}, {}) vs CoM ({}, {})", zmp.x(), zmp.y(), com.x, com.y);
    }
}

#[test]
fn urdf_masses_match_table_1() {
    let urdf = Urdf::bundled();
    let total = urdf.total_mass();
    assert!((total - 2.055).abs() / 2.055 < 0.01, "total mass {total}");
    let (model, _) = model_and_params();
    assert!((model.total_mass - total).abs() < 1e-12);
    let find_link = |name: &str| {
        urdf.robot
            .links
            .iter()
            .find(|l| l.name == name)
            .expect(name)
    };
    for (link, m) in [
        ("base_link", 0.455),
        ("l_thigh", 0.3),
        ("r_thigh", 0.3),
        ("l_shank", 0.3),
        ("r_shank", 0.3),
        ("l_foot", 0.2),
        ("r_foot", 0.2),
    ] {
        let l = find_link(link);
        assert_eq!(l.inertial.mass.value, m, "{link}");
    }
    // Each Table 1 mass at its link's midpoint: thigh and shank centres halfway along 0.11 m.
    for link in ["l_thigh", "l_shank", "r_thigh", "r_shank"] {
        let l = find_link(link);
        assert_eq!(l.inertial.origin.xyz[2], -0.055, "{link}");
    }
    let leg = model.leg(pta_core::Side::Left);
    assert_eq!((leg.geometry.thigh, leg.geometry.shank), (0.11, 0.11));
    assert!((model.foot_separation() - 0.112).abs() < 1e-12);
    assert_eq!(
        (leg.sole.half_length(), leg.sole.half_width()),
        (0.05, 0.04)
    );
    assert_eq!(leg.sensors.len(), 3);
}

/// The walk property above is only as strong as the share of sampled gaits the walker accepts.
#[test]
fn most_sampled_gaits_are_accepted() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let (model, base) = model_and_params();
    let mut runner = TestRunner::deterministic();
    let strategy = gait_strategy();
    let (mut accepted, total) = (0, 40);
    let mut refusals = Vec::new();
    for _ in 0..total {
        let overrides = strategy.new_tree(&mut runner).expect("sample").current();
        let mut p = base.clone();
        for (k, v) in &overrides {
            p.set(k, &pta_core::Value::Double(*v)).expect("in range");
        }
        match pta_core::check_params(&model, &p) {
            Ok(()) => accepted += 1,
            Err(e) => refusals.push(e.to_string()),
        }
    }
    assert!(
        accepted * 10 >= total * 6,
        "only {accepted}/{total} accepted: {refusals:#?}"
    );
}
