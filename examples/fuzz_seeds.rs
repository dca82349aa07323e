//! Writes the seed corpora of the fuzz targets (`fuzz/`) from real inputs: FootPressure and
//! Twist samples of the regression bag `tests/data/walk_bag`, Clock samples and parameter-service
//! requests from the encoders the node and rclpy agree on (`to_wire_bytes`, little- and
//! big-endian), the bundled parameter file, a command line, and the bundled URDF.
//!
//! ```sh
//! cargo run --release --example fuzz_seeds -- fuzz/seeds
//! ```
//!
//! One directory per target, one file per input, named by its content's length and index.

use std::path::{Path, PathBuf};

use pta_walker::msgs::{to_wire_bytes, Clock, Header, Imu, JointState, Time, WrenchStamped};
use pta_walker::ros::param_wire::to_raw;
use ros2_client::parameters::raw::Parameter;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, GetParameterTypesRequest, GetParametersRequest,
    ListParametersRequest, SetParametersRequest,
};
use ros_args::ParamValue;
use rosbag2_mcap::{BagRecord, BagStream};
use serde::Serialize;

/// The big-endian wire form (encapsulation `CDR_BE`), which the node accepts too.
fn be_bytes<M: Serialize>(msg: &M) -> Vec<u8> {
    use rustdds::no_key::SerializerAdapter;
    use rustdds::serialization::CDRSerializerAdapter;
    let body =
        <CDRSerializerAdapter<M, byteorder::BigEndian> as SerializerAdapter<M>>::to_bytes(msg)
            .expect("encodes");
    let mut out = vec![0x00, 0x00, 0x00, 0x00];
    out.extend_from_slice(&body);
    out
}

fn both<M: Serialize>(msg: &M) -> Vec<Vec<u8>> {
    vec![to_wire_bytes(msg).expect("encodes"), be_bytes(msg)]
}

fn write(dir: &Path, target: &str, inputs: &[Vec<u8>]) {
    let d = dir.join(target);
    std::fs::create_dir_all(&d).expect("create the seed directory");
    for (i, bytes) in inputs.iter().enumerate() {
        std::fs::write(d.join(format!("seed_{i:02}_{}b", bytes.len())), bytes).expect("write");
    }
    println!("{target}: {} seeds", inputs.len());
}

fn bag_samples(bag: &Path, topic: &str, max: usize) -> Vec<Vec<u8>> {
    let mut s = BagStream::open(bag).expect("the regression bag opens");
    let mut all = Vec::new();
    while let Some(r) = s.next_record().expect("the regression bag reads") {
        if let BagRecord::Message { topic: t, data, .. } = r {
            if &*t == topic {
                all.push(data);
            }
        }
    }
    assert!(!all.is_empty(), "no {topic} in the bag");
    // Spread over the walk: standing, stepping, stopping.
    let step = all.len().div_ceil(max).max(1);
    all.into_iter().step_by(step).take(max).collect()
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("fuzz/seeds"));
    let bag = root.join("tests/data/walk_bag");

    let mut fp = bag_samples(&bag, "/foot_pressure/left", 3);
    fp.extend(bag_samples(&bag, "/foot_pressure/right", 3));
    write(&dir, "foot_pressure_cdr", &fp);
    write(&dir, "twist_cdr", &bag_samples(&bag, "/cmd_vel", 1));

    // joint_states as the simulator publishes them (every leg joint, bent knees), and a
    // wrench of a loaded sole (10 N at 1 cm in front of the sole centre).
    let names = [
        "l_hip_roll",
        "l_hip_pitch",
        "l_knee",
        "l_ankle_pitch",
        "l_ankle_roll",
        "r_hip_roll",
        "r_hip_pitch",
        "r_knee",
        "r_ankle_pitch",
        "r_ankle_roll",
    ];
    let js = JointState {
        header: Header::default(),
        name: names.iter().map(|n| n.to_string()).collect(),
        position: vec![0.0, -0.3, 0.6, -0.3, 0.0, 0.0, -0.3, 0.6, -0.3, 0.0],
        velocity: vec![0.0; 10],
        effort: vec![0.0; 10],
    };
    write(&dir, "joint_states_cdr", &both(&js));
    // the base link's IMU as the simulator publishes it: pitched 0.1 rad, turning.
    let mut imu = Imu::default();
    imu.header.frame_id = "base_link".into();
    imu.orientation.y = 0.05f64.sin();
    imu.orientation.w = 0.05f64.cos();
    imu.angular_velocity.y = 0.3;
    imu.linear_acceleration.z = 9.81;
    write(&dir, "imu_cdr", &both(&imu));
    let mut w = WrenchStamped::default();
    w.wrench.force.z = 10.0;
    w.wrench.torque.y = -0.1;
    write(&dir, "foot_wrench_cdr", &both(&w));

    let mut clock = Vec::new();
    for t in [Time::ZERO, Time::from_nanos(12_345_000_000)] {
        clock.extend(both(&Clock { clock: t }));
    }
    write(&dir, "clock_cdr", &clock);

    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let some = names(&["gait.step_length", "control.rate_hz", "use_sim_time"]);
    let mut get = both(&GetParametersRequest {
        names: some.clone(),
    });
    get.extend(both(&GetParametersRequest {
        names: names(&["no.such"]),
    }));
    write(&dir, "get_parameters_cdr", &get);
    write(
        &dir,
        "get_parameter_types_cdr",
        &both(&GetParameterTypesRequest {
            names: some.clone(),
        }),
    );
    let mut list = both(&ListParametersRequest {
        prefixes: vec![],
        depth: 0,
    });
    list.extend(both(&ListParametersRequest {
        prefixes: names(&["gait", "contact"]),
        depth: 1,
    }));
    write(&dir, "list_parameters_cdr", &list);
    write(
        &dir,
        "describe_parameters_cdr",
        &both(&DescribeParametersRequest { names: some }),
    );
    let p = |n: &str, v: ParamValue| Parameter {
        name: n.to_string(),
        value: to_raw(&v),
    };
    let mut set = Vec::new();
    for req in [
        SetParametersRequest {
            parameter: vec![
                p("gait.step_length", ParamValue::Double(0.03)),
                p("control.rate_hz", ParamValue::Integer(100)),
            ],
        },
        SetParametersRequest {
            parameter: vec![
                p("command.walk_on_start", ParamValue::Bool(true)),
                p("robot.urdf_path", ParamValue::String("x.urdf".into())),
            ],
        },
        SetParametersRequest {
            parameter: vec![p(
                "sensors.left_frames",
                ParamValue::StringArray(vec!["a".into(), "b".into()]),
            )],
        },
    ] {
        set.extend(both(&req));
    }
    write(&dir, "set_parameters_cdr", &set);
    write(&dir, "set_parameters_atomically_cdr", &set);

    let read = |p: &str| std::fs::read(root.join(p)).expect("read a bundled file");
    write(
        &dir,
        "params_file",
        &[
            read("params/dany_walker.yaml"),
            b"/**:\n  ros__parameters:\n    gait.step_length: 0.03\n    use_sim_time: true\n"
                .to_vec(),
        ],
    );
    write(
        &dir,
        "ros_args",
        &[
            b"--ros-args\0-p\0gait.step_length:=0.03\0-r\0__ns:=/robot\0-r\0cmd_vel:=/teleop/cmd_vel\0--log-level\0debug".to_vec(),
            b"--ros-args\0-p\0pta_walker:use_sim_time:=true\0-r\0pta_walker:__node:=walker\0--\0--plan".to_vec(),
        ],
    );
    write(&dir, "urdf", &[read("urdf/dany_walker.urdf")]);
}
