//! Bad input stops start-up with a message naming the file, the element and the reason.

use pta_core::ModelError;
use pta_core::Value;
use pta_core::{Params, RobotModel};
use pta_core::{ValueKind, DESCRIPTORS};
use pta_walker::bridge::BUNDLED_URDF;
use std::path::{Path, PathBuf};

fn params() -> Params {
    pta_walker::bridge::params::bundled().expect("bundled params")
}

fn model_err(urdf: &str) -> String {
    match RobotModel::from_urdf_str(urdf, "test.urdf", &params()) {
        Ok(_) => panic!("the URDF was accepted"),
        Err(e) => e.to_string(),
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d.join(name)
}

fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "{msg:?} does not mention {p:?}");
    }
}

#[test]
fn missing_urdf_file() {
    let mut p = params();
    p.robot.urdf_path = "/nonexistent/dir/robot.urdf".into();
    let e = pta_walker::bridge::load_model(&p).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert_mentions(
        &e.to_string(),
        &["/nonexistent/dir/robot.urdf", "cannot read"],
    );
}

#[test]
fn malformed_urdf() {
    let e = model_err("<robot name='x'><link name='a'></robot>");
    assert_mentions(&e, &["test.urdf", "not a valid URDF"]);
    let e = model_err("this is not xml at all");
    assert_mentions(&e, &["test.urdf", "not a valid URDF"]);
}

#[test]
fn urdf_without_a_leg_joint() {
    let e = model_err(&BUNDLED_URDF.replace("name=\"l_knee\"", "name=\"l_knee_renamed\""));
    assert_mentions(&e, &["test.urdf", "\"l_knee\"", "not in the URDF"]);
}

#[test]
fn urdf_without_the_sole_frame() {
    let e = model_err(
        &BUNDLED_URDF
            .replace("<link name=\"r_sole\"/>", "<link name=\"r_sole_x\"/>")
            .replace("<child link=\"r_sole\"/>", "<child link=\"r_sole_x\"/>")
            .replace("<parent link=\"r_sole\"/>", "<parent link=\"r_sole_x\"/>"),
    );
    assert_mentions(
        &e,
        &["test.urdf", "\"r_sole\"", "sole frame", "not in the URDF"],
    );
}

#[test]
fn urdf_without_a_sensor_frame() {
    let e = model_err(
        &BUNDLED_URDF
            .replace("<link name=\"l_fsr_heel\"/>", "<link name=\"l_fsr_back\"/>")
            .replace(
                "<child link=\"l_fsr_heel\"/>",
                "<child link=\"l_fsr_back\"/>",
            ),
    );
    assert_mentions(&e, &["\"l_fsr_heel\"", "force sensor frame"]);
}

#[test]
fn urdf_with_a_wrong_axis() {
    let knee = "<joint name=\"l_knee\" type=\"revolute\">";
    let start = BUNDLED_URDF.find(knee).expect("knee");
    let axis = BUNDLED_URDF[start..]
        .find("<axis xyz=\"0 1 0\"/>")
        .expect("axis")
        + start;
    let mut u = BUNDLED_URDF.to_string();
    u.replace_range(
        axis..axis + "<axis xyz=\"0 1 0\"/>".len(),
        "<axis xyz=\"1 0 0\"/>",
    );
    let e = model_err(&u);
    assert_mentions(&e, &["left leg", "knee joint \"l_knee\"", "y axis"]);
}

#[test]
fn urdf_with_a_continuous_leg_joint() {
    let e = model_err(&BUNDLED_URDF.replace(
        "<joint name=\"r_ankle_roll\" type=\"revolute\">",
        "<joint name=\"r_ankle_roll\" type=\"continuous\">",
    ));
    assert_mentions(&e, &["\"r_ankle_roll\"", "must be revolute", "continuous"]);
}

#[test]
fn urdf_with_empty_joint_limits() {
    let e = model_err(&BUNDLED_URDF.replacen(
        "<limit lower=\"0.0\" upper=\"2.30\" effort=\"2.0\" velocity=\"6.5\"/>",
        "<limit lower=\"0.0\" upper=\"0.0\" effort=\"2.0\" velocity=\"6.5\"/>",
        1,
    ));
    assert_mentions(&e, &["\"l_knee\"", "limits"]);
}

#[test]
fn urdf_with_a_bent_shank() {
    // The ankle no longer straight below the knee: the closed-form IK does not apply.
    let e = model_err(&BUNDLED_URDF.replacen(
        "<origin xyz=\"0 0 -0.110\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>\n    <limit lower=\"-1.40\"",
        "<origin xyz=\"0.02 0 -0.110\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>\n    <limit lower=\"-1.40\"",
        1,
    ));
    assert_mentions(&e, &["left leg", "straight below"]);
}

#[test]
fn urdf_without_a_sole_box() {
    let e = model_err(&BUNDLED_URDF.replace(
        "<geometry><box size=\"0.10 0.08 0.010\"/></geometry>\n    </collision>",
        "<geometry><sphere radius=\"0.01\"/></geometry>\n    </collision>",
    ));
    assert_mentions(&e, &["l_foot", "collision box", "support polygon"]);
}

#[test]
fn urdf_rooted_elsewhere() {
    let e = model_err(&BUNDLED_URDF.replace(
        "<robot name=\"dany_walker\">",
        "<robot name=\"dany_walker\">\n  <link name=\"world\"/>\n  <joint name=\"world_joint\" type=\"fixed\"><parent link=\"world\"/><child link=\"base_link\"/></joint>",
    ));
    assert_mentions(&e, &["rooted at \"world\"", "base_link"]);
}

fn write_params(name: &str, body: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, format!("pta_walker:\n  ros__parameters:\n{body}")).expect("write");
    p
}

fn load_err(path: &Path) -> String {
    pta_walker::bridge::params::load_file(path)
        .unwrap_err()
        .to_string()
}

/// Every numeric parameter, just below its minimum and just above its maximum.
#[test]
fn every_numeric_parameter_out_of_range() {
    let mut checked = 0;
    for d in DESCRIPTORS {
        let Some((lo, hi)) = d.range else { continue };
        for (bad, word) in [
            (lo - (1.0 + lo.abs()) * 0.01 - 1.0, "minimum"),
            (hi + (1.0 + hi.abs()) * 0.01 + 1.0, "maximum"),
        ] {
            let value = match d.kind {
                ValueKind::Integer => format!("{}", bad.round() as i64),
                _ => format!("{bad:?}"),
            };
            let path = write_params(
                &format!("{}-{word}.yaml", d.name),
                &format!("    {}: {value}\n", d.name),
            );
            let e = load_err(&path);
            if d.kind == ValueKind::Integer && (bad.round() as i64) < 0 {
                assert_mentions(&e, &[path.to_str().expect("utf8"), d.name, "non-negative"]);
            } else {
                assert_mentions(&e, &[path.to_str().expect("utf8"), d.name, word]);
            }
            checked += 1;
        }
    }
    assert!(checked >= 60, "{checked}");
}

/// Every parameter with a value of the wrong type.
#[test]
fn every_parameter_with_the_wrong_type() {
    for d in DESCRIPTORS {
        let wrong = match d.kind {
            ValueKind::Bool | ValueKind::Integer | ValueKind::Double | ValueKind::StringArray => {
                "\"text\""
            }
            ValueKind::String => "[1, 2]",
        };
        let path = write_params(
            &format!("{}-type.yaml", d.name),
            &format!("    {}: {wrong}\n", d.name),
        );
        let e = load_err(&path);
        assert_mentions(&e, &[d.name]);
        assert!(
            e.contains("expected") || e.contains("only lists of strings"),
            "{e}"
        );
    }
}

#[test]
fn unknown_parameter() {
    let path = write_params("unknown.yaml", "    gait:\n      step_lenght: 0.1\n");
    assert_mentions(
        &load_err(&path),
        &["unknown.yaml", "gait.step_lenght", "no such parameter"],
    );
}

#[test]
fn malformed_parameter_files() {
    let p = tmp("syntax.yaml");
    std::fs::write(&p, "pta_walker:\n  ros__parameters: [unclosed\n").expect("write");
    assert_mentions(&load_err(&p), &["syntax.yaml:3:1", "YAML syntax error"]);
    let p = tmp("noparams.yaml");
    std::fs::write(&p, "pta_walker:\n  parameters: {}\n").expect("write");
    assert_mentions(&load_err(&p), &["noparams.yaml", "ros__parameters"]);
    let p = tmp("othernode.yaml");
    std::fs::write(&p, "some_other_node:\n  ros__parameters: {}\n").expect("write");
    assert_mentions(
        &load_err(&p),
        &["othernode.yaml", "no parameters for node /pta_walker"],
    );
    assert_mentions(
        &load_err(Path::new("/nonexistent/p.yaml")),
        &["/nonexistent/p.yaml", "cannot read"],
    );
}

#[test]
fn inconsistent_parameters() {
    let path = write_params(
        "hyst.yaml",
        "    contact:\n      touchdown_force: 2.0\n      release_force: 3.0\n",
    );
    assert_mentions(
        &load_err(&path),
        &["hyst.yaml", "contact.release_force", "hysteresis"],
    );
    let path = write_params(
        "legs.yaml",
        "    robot:\n      left_leg_joints: [l_hip_roll, l_knee]\n",
    );
    assert_mentions(
        &load_err(&path),
        &["legs.yaml", "robot.left_leg_joints", "exactly 5"],
    );
    let path = write_params(
        "len.yaml",
        "    gait:\n      step_length: 0.1\n    command:\n      max_step_length: 0.05\n",
    );
    assert_mentions(
        &load_err(&path),
        &["len.yaml", "gait.step_length", "max_step_length"],
    );
}

#[test]
fn parameters_the_robot_cannot_walk_with() {
    let model = pta_walker::bridge::load_model(&params()).expect("model");
    let mut p = params();
    p.set("gait.hip_height", &Value::Double(0.3))
        .expect("in range");
    let e = pta_core::check_params(&model, &p).unwrap_err();
    assert_eq!(e.key, "gait.hip_height");
    assert_mentions(&e.reason, &["stand pose", "beyond the leg's reach"]);
    let mut p = params();
    p.set("command.max_lateral_step", &Value::Double(0.025))
        .expect("in range");
    let e = pta_core::check_params(&model, &p).unwrap_err();
    assert_eq!(e.key, "command.max_lateral_step");
    assert_mentions(&e.reason, &["model ZMP", "outside the stance sole"]);
    let mut p = params();
    p.set("gait.swing_height", &Value::Double(0.09))
        .expect("in range");
    let e = pta_core::check_params(&model, &p).unwrap_err();
    assert!(e.reason.contains("joint "), "{e}");
    // A bound on the joints' accelerations below what the largest steps need (about 28
    // rad/s^2 at the defaults): refused, naming the bound, the joint and the value.
    let mut p = params();
    p.set("control.max_joint_acceleration", &Value::Double(10.0))
        .expect("in range");
    let e = pta_core::check_params(&model, &p).unwrap_err();
    assert_eq!(e.key, "control.max_joint_acceleration");
    assert_mentions(
        &e.reason,
        &["rad/s^2", "beyond control.max_joint_acceleration 10.0"],
    );
    let mut p = params();
    p.set("control.max_joint_acceleration", &Value::Double(60.0))
        .expect("in range");
    pta_core::check_params(&model, &p).expect("the defaults need less than 60 rad/s^2");
}

#[test]
fn sensor_frames_that_do_not_match_the_model() {
    let model = pta_walker::bridge::load_model(&params()).expect("model");
    let mut p = params();
    p.sensors.left_frames.pop();
    let e = pta_core::check_params(&model, &p).unwrap_err();
    assert_eq!(e.key, "sensors.left_frames");
}
