//! Writes a small rosbag2 MCAP bag of real message types, serialized the way the node
//! serializes them (serde + cdr-encoding, as RustDDS / ros2-client do), and prints what it
//! wrote as JSON lines for tests/python/test_bag_readers.py.
//!
//! ```text
//! bag_demo write DIR      write the bag and finish it
//! bag_demo hang DIR       record through a Recorder, then keep recording one topic every
//!                         10 ms until killed (for kill -9 tests); prints "recorded N" once
//!                         the first batch is queued
//! bag_demo recover DIR    make a killed bag complete again (record::recover)
//! ```

use std::time::Duration;

use byteorder::LittleEndian;
use rosbag2_mcap::{recover, BagWriter, QosProfile, RecordError, Recorder, TopicId, TopicSpec};
use serde::Serialize;

#[derive(Serialize, Clone)]
struct Time {
    sec: i32,
    nanosec: u32,
}

#[derive(Serialize, Clone)]
struct Header {
    stamp: Time,
    frame_id: String,
}

#[derive(Serialize, Clone)]
struct Point {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize, Clone)]
struct PointStamped {
    header: Header,
    point: Point,
}

#[derive(Serialize, Clone)]
struct FootPressure {
    header: Header,
    forces: Vec<f64>,
}

#[derive(Serialize, Clone)]
struct WalkState {
    header: Header,
    phase: u8,
    phase_name: String,
    support: u8,
    step_index: u32,
    time_in_phase: f64,
    phase_duration: f64,
    sensors_live: bool,
    swing_contact: bool,
    zmp_measured: Point,
    zmp_model: Point,
    stability_margin: f64,
    model_margin: f64,
    hip_target: Point,
    left_foot_target: Point,
    right_foot_target: Point,
    hip_feedback_offset: Point,
}

#[derive(Serialize, Clone)]
struct JointTrajectoryPoint {
    positions: Vec<f64>,
    velocities: Vec<f64>,
    accelerations: Vec<f64>,
    effort: Vec<f64>,
    time_from_start: Time,
}

#[derive(Serialize, Clone)]
struct JointTrajectory {
    header: Header,
    joint_names: Vec<String>,
    points: Vec<JointTrajectoryPoint>,
}

#[derive(Serialize, Clone)]
struct KeyValue {
    key: String,
    value: String,
}

#[derive(Serialize, Clone)]
struct DiagnosticStatus {
    level: u8,
    name: String,
    message: String,
    hardware_id: String,
    values: Vec<KeyValue>,
}

#[derive(Serialize, Clone)]
struct DiagnosticArray {
    header: Header,
    status: Vec<DiagnosticStatus>,
}

#[derive(Serialize, Clone)]
struct Clock {
    clock: Time,
}

/// CDR with the 4-byte encapsulation header (CDR little endian, options 0).
fn cdr<T: Serialize>(v: &T) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let mut out = vec![0x00, 0x01, 0x00, 0x00];
    out.extend(cdr_encoding::to_vec::<T, LittleEndian>(v)?);
    Ok(out)
}

const T0: u64 = 1_700_000_000_000_000_000;

fn header(i: u64, frame: &str) -> Header {
    let t = T0 + i * 10_000_000;
    Header {
        stamp: Time {
            sec: (t / 1_000_000_000) as i32,
            nanosec: (t % 1_000_000_000) as u32,
        },
        frame_id: frame.to_string(),
    }
}

struct Out {
    topic: &'static str,
    type_name: &'static str,
    log_time: u64,
    fields: serde_json::Value,
    data: Vec<u8>,
}

fn out<T: Serialize>(
    topic: &'static str,
    type_name: &'static str,
    log_time: u64,
    v: &T,
) -> Result<Out, Box<dyn std::error::Error>> {
    Ok(Out {
        topic,
        type_name,
        log_time,
        fields: serde_json::to_value(v)?,
        data: cdr(v)?,
    })
}

fn messages() -> Result<Vec<Out>, Box<dyn std::error::Error>> {
    let mut v = Vec::new();
    for i in 0..4u64 {
        let t = T0 + i * 10_000_000;
        v.push(out(
            "/walker/zmp",
            "geometry_msgs/msg/PointStamped",
            t,
            &PointStamped {
                header: header(i, "odom"),
                point: Point {
                    x: 0.01 * i as f64,
                    y: -0.02,
                    z: 0.0,
                },
            },
        )?);
        v.push(out(
            "/foot_pressure/left",
            "pta_walker_msgs/msg/FootPressure",
            t + 1,
            &FootPressure {
                header: header(i, "l_sole"),
                forces: vec![1.5, 2.25, 3.0 + i as f64],
            },
        )?);
        v.push(out(
            "/walker/state",
            "pta_walker_msgs/msg/WalkState",
            t + 2,
            &WalkState {
                header: header(i, "odom"),
                phase: 2,
                phase_name: "single".into(),
                support: 1,
                step_index: i as u32,
                time_in_phase: 0.25 * i as f64,
                phase_duration: 2.0,
                sensors_live: true,
                swing_contact: i % 2 == 1,
                zmp_measured: Point {
                    x: 0.001,
                    y: 0.002,
                    z: 0.0,
                },
                zmp_model: Point {
                    x: 0.003,
                    y: 0.004,
                    z: 0.0,
                },
                stability_margin: 0.02,
                model_margin: 0.03,
                hip_target: Point {
                    x: 0.05 * i as f64,
                    y: 0.0,
                    z: 0.21,
                },
                left_foot_target: Point {
                    x: 0.0,
                    y: 0.056,
                    z: 0.0,
                },
                right_foot_target: Point {
                    x: 0.1,
                    y: -0.056,
                    z: 0.01,
                },
                hip_feedback_offset: Point {
                    x: 0.0,
                    y: 0.001,
                    z: 0.0,
                },
            },
        )?);
        v.push(out(
            "/joint_trajectory",
            "trajectory_msgs/msg/JointTrajectory",
            t + 3,
            &JointTrajectory {
                header: header(i, ""),
                joint_names: vec!["r_hip_roll".into(), "r_hip_pitch".into()],
                points: (0..3)
                    .map(|k| JointTrajectoryPoint {
                        positions: vec![0.1 * k as f64, -0.2],
                        velocities: vec![0.0, 0.5],
                        accelerations: vec![1.0, 0.0],
                        effort: vec![],
                        time_from_start: Time {
                            sec: 0,
                            nanosec: 10_000_000 * (k + 1),
                        },
                    })
                    .collect(),
            },
        )?);
        v.push(out(
            "/clock",
            "rosgraph_msgs/msg/Clock",
            t + 4,
            &Clock {
                clock: header(i, "").stamp,
            },
        )?);
    }
    v.push(out(
        "/diagnostics",
        "diagnostic_msgs/msg/DiagnosticArray",
        T0 + 50_000_000,
        &DiagnosticArray {
            header: header(5, ""),
            status: vec![DiagnosticStatus {
                level: 1,
                name: "pta_walker: recorder".into(),
                message: "dropped 3 messages".into(),
                hardware_id: "dany_walker".into(),
                values: vec![KeyValue {
                    key: "dropped".into(),
                    value: "3".into(),
                }],
            }],
        },
    )?);
    Ok(v)
}

fn qos_for(topic: &str) -> QosProfile {
    match topic {
        "/foot_pressure/left" => QosProfile::best_effort(5),
        "/clock" => QosProfile::best_effort(1),
        _ => QosProfile::reliable(10),
    }
}

fn open(dir: &str, msgs: &[Out]) -> Result<(BagWriter, Vec<TopicId>), RecordError> {
    let mut w = BagWriter::create(dir, pta_walker::msgs::bag_options())?;
    let mut ids = Vec::new();
    for m in msgs {
        let id = match w.topic_id(m.topic) {
            Some(id) => id,
            None => w.add_topic(TopicSpec::new(m.topic, m.type_name, qos_for(m.topic)))?,
        };
        ids.push(id);
    }
    Ok((w, ids))
}

fn print_messages(msgs: &[Out]) -> Result<(), Box<dyn std::error::Error>> {
    for m in msgs {
        let line = serde_json::json!({
            "topic": m.topic,
            "type": m.type_name,
            "log_time": m.log_time,
            "fields": m.fields,
        });
        println!("{}", serde_json::to_string(&line)?);
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(cmd), Some(dir)) = (args.get(1), args.get(2)) else {
        return Err("usage: bag_demo write|hang|recover DIR".into());
    };
    match cmd.as_str() {
        "write" => {
            let msgs = messages()?;
            let (mut w, ids) = open(dir, &msgs)?;
            for (m, id) in msgs.iter().zip(&ids) {
                w.write(*id, m.log_time, m.log_time, &m.data)?;
            }
            w.finish()?;
            print_messages(&msgs)?;
        }
        "hang" => {
            let msgs = messages()?;
            let (w, ids) = open(dir, &msgs)?;
            let rec = Recorder::spawn(w, 1024)?;
            for (m, id) in msgs.iter().zip(&ids) {
                rec.record(*id, m.log_time, m.log_time, m.data.clone());
            }
            print_messages(&msgs)?;
            println!("recorded {}", msgs.len());
            // Keep writing one topic until killed: the file then ends in a chunk that was
            // never flushed (or flushed halfway).
            let clock = ids[4];
            let mut i = 100u64;
            loop {
                let data = cdr(&Clock {
                    clock: header(i, "").stamp,
                })?;
                rec.record(clock, T0 + i * 10_000_000, T0 + i * 10_000_000, data);
                i += 1;
                std::thread::sleep(Duration::from_millis(10));
            }
        }
        "recover" => {
            let r = recover(dir)?;
            println!(
                "{}",
                serde_json::json!({
                    "was_complete": r.was_complete,
                    "message_count": r.summary.info.message_count,
                    "bytes_discarded": r.bytes_discarded,
                })
            );
        }
        other => return Err(format!("unknown command {other}").into()),
    }
    Ok(())
}
