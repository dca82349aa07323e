//! Prints the wire bytes (CDR encapsulation header + body, exactly as a ros2-client publisher
//! sends them) of a fixed instance of every message type in `pta_walker::ros::msgs`, one JSON
//! object per line: `{"type": "pkg/msg/Type", "case": "...", "hex": "..."}`.
//!
//! `tests/python/test_cdr_parity.py` builds the same instances with rclpy's generated classes
//! and compares against `rclpy.serialization.serialize_message`. Keep the two in step.
//!
//! The values exercise alignment: strings of odd lengths before 8-byte fields, empty and
//! non-empty sequences, negative numbers, bools before doubles.

use pta_walker::msgs::*;
use serde::Serialize;

fn header(sec: i32, nanosec: u32, frame: &str) -> Header {
    Header {
        stamp: Time { sec, nanosec },
        frame_id: frame.to_string(),
    }
}

fn point(x: f64, y: f64, z: f64) -> Point {
    Point { x, y, z }
}

fn vector(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

fn traj_point(k: i64) -> JointTrajectoryPoint {
    let t = k as f64 * 0.005;
    JointTrajectoryPoint {
        positions: vec![0.1 + t, -0.2 - t, 0.3],
        velocities: vec![1.0, -1.0, 0.0],
        accelerations: vec![-9.5, 0.25, 4.0],
        effort: vec![],
        time_from_start: Duration::from_nanos(5_000_000 * k),
    }
}

fn emit<M: Serialize>(out: &mut Vec<String>, ty: &str, case: &str, msg: &M) -> Result<(), String> {
    let bytes = to_wire_bytes(msg)?;
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    out.push(serde_json::json!({"type": ty, "case": case, "hex": hex}).to_string());
    Ok(())
}

fn all() -> Result<Vec<String>, String> {
    let mut o = Vec::new();
    emit(
        &mut o,
        &Time::ros_type(),
        "negative_sec",
        &Time {
            sec: -5,
            nanosec: 123_456_789,
        },
    )?;
    emit(
        &mut o,
        &Duration::ros_type(),
        "negative",
        &Duration::from_nanos(-250_000_000),
    )?;
    emit(
        &mut o,
        &Header::ros_type(),
        "odd_frame",
        &header(1_700_000_000, 5, "l_sole"),
    )?;
    emit(
        &mut o,
        &Header::ros_type(),
        "empty_frame",
        &header(0, 0, ""),
    )?;
    emit(
        &mut o,
        &Point::ros_type(),
        "basic",
        &point(1.5, -2.25, 1e-3),
    )?;
    emit(
        &mut o,
        &Vector3::ros_type(),
        "basic",
        &vector(0.1, -0.2, 3e8),
    )?;
    emit(
        &mut o,
        &Twist::ros_type(),
        "basic",
        &Twist {
            linear: vector(0.05, 0.0, 0.0),
            angular: vector(0.0, 0.0, -0.3),
        },
    )?;
    emit(
        &mut o,
        &PointStamped::ros_type(),
        "odd_frame",
        &PointStamped {
            header: header(3, 999_999_999, "odom"),
            point: point(0.01, -0.02, 0.0),
        },
    )?;
    emit(
        &mut o,
        &JointTrajectoryPoint::ros_type(),
        "mixed",
        &JointTrajectoryPoint {
            positions: vec![0.1, -0.2, 0.3],
            velocities: vec![1.0, -1.0],
            accelerations: vec![],
            effort: vec![2.5],
            time_from_start: Duration::from_nanos(5_000_000),
        },
    )?;
    emit(
        &mut o,
        &JointTrajectory::ros_type(),
        "window",
        &JointTrajectory {
            header: header(1_700_000_000, 250_000_000, "base_link"),
            joint_names: vec!["r_hip_roll".into(), "r_knee".into(), "l_ankle_pitch".into()],
            points: (1..=3).map(traj_point).collect(),
        },
    )?;
    emit(
        &mut o,
        &JointTrajectory::ros_type(),
        "empty",
        &JointTrajectory::default(),
    )?;
    emit(
        &mut o,
        &JointState::ros_type(),
        "partial",
        &JointState {
            header: header(7, 8, ""),
            name: vec!["a".into(), "bc".into()],
            position: vec![1.0, 2.0],
            velocity: vec![-0.5],
            effort: vec![],
        },
    )?;
    emit(
        &mut o,
        &Clock::ros_type(),
        "basic",
        &Clock {
            clock: Time {
                sec: 12,
                nanosec: 345,
            },
        },
    )?;
    emit(
        &mut o,
        &KeyValue::ros_type(),
        "basic",
        &KeyValue::new("rate_hz", "199.8"),
    )?;
    emit(
        &mut o,
        &DiagnosticStatus::ros_type(),
        "warn",
        &DiagnosticStatus {
            level: DiagnosticStatus::WARN,
            name: "pta_walker: timing".into(),
            message: "late ticks".into(),
            hardware_id: "dany".into(),
            values: vec![
                KeyValue::new("overruns", 3),
                KeyValue::new("max_late_ms", "1.25"),
            ],
        },
    )?;
    emit(
        &mut o,
        &DiagnosticArray::ros_type(),
        "two",
        &DiagnosticArray {
            header: header(100, 1, ""),
            status: vec![
                DiagnosticStatus {
                    level: DiagnosticStatus::OK,
                    name: "a".into(),
                    message: "".into(),
                    hardware_id: "".into(),
                    values: vec![],
                },
                DiagnosticStatus {
                    level: DiagnosticStatus::ERROR,
                    name: "bcd".into(),
                    message: "x".into(),
                    hardware_id: "hw1".into(),
                    values: vec![KeyValue::new("k", "")],
                },
            ],
        },
    )?;
    let log = Log {
        stamp: Time {
            sec: 1_700_000_001,
            nanosec: 42,
        },
        level: Log::WARN,
        name: "robot1.pta_walker".into(),
        msg: "odd msg!".into(),
        file: "src/ros/node.rs".into(),
        function: "run".into(),
        line: 123,
    };
    emit(&mut o, &Log::ros_type(), "basic", &log)?;
    // What ros2-client itself publishes on /rosout.
    let client_log = ros2_client::Log {
        stamp: ros2_client::builtin_interfaces::Time::new(log.stamp.sec, log.stamp.nanosec),
        level: log.level,
        name: log.name.clone(),
        msg: log.msg.clone(),
        file: log.file.clone(),
        function: log.function.clone(),
        line: log.line,
    };
    emit(&mut o, &Log::ros_type(), "basic_ros2_client", &client_log)?;
    emit(
        &mut o,
        &FootPressure::ros_type(),
        "three",
        &FootPressure {
            header: header(1_700_000_000, 1_000, "l_sole"),
            forces: vec![1.25, 0.0, 9.5],
        },
    )?;
    emit(
        &mut o,
        &FootPressure::ros_type(),
        "empty",
        &FootPressure {
            header: header(0, 0, "r_sole"),
            forces: vec![],
        },
    )?;
    emit(
        &mut o,
        &WalkState::ros_type(),
        "single_support",
        &WalkState {
            header: header(1_700_000_002, 5_000_000, "odom"),
            phase: WalkState::PHASE_SINGLE_SUPPORT,
            phase_name: "single".into(),
            support: WalkState::SUPPORT_LEFT,
            step_index: 7,
            time_in_phase: 0.42,
            phase_duration: 2.0,
            sensors_live: true,
            swing_contact: false,
            zmp_measured: point(0.01, -0.02, 0.0),
            zmp_model: point(0.015, -0.025, 0.0),
            stability_margin: 0.031,
            model_margin: -0.004,
            hip_target: point(0.05, 0.056, 0.28),
            left_foot_target: point(0.0, 0.056, 0.0),
            right_foot_target: point(0.1, -0.056, 0.012),
            hip_feedback_offset: vector(-0.001, 0.002, 0.0),
        },
    )?;
    Ok(o)
}

fn main() {
    match all() {
        Ok(lines) => {
            for l in lines {
                println!("{l}");
            }
        }
        Err(e) => {
            eprintln!("cdr_dump: {e}");
            std::process::exit(1);
        }
    }
}
