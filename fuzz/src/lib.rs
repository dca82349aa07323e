//! The fuzz targets of pta_walker: one function per decoder of outside input, each running the
//! node's own code on the bytes (the decoder the node calls, not a copy) and then what the node
//! does next with a decoded value, where that is pure: the controller's tick for messages, the
//! parameter table for parameter requests and files, the model checks and a walker for a URDF.
//! A panic anywhere is a finding. `fuzz_targets/*.rs` wrap these for libFuzzer; `fuzz/run`
//! builds and runs them.

use std::sync::{Arc, OnceLock};
use std::time::Duration;

use pta_core::{Params, RobotModel};
use pta_walker::bridge::param_table::ParamTable;
use pta_walker::bridge::walker_controller::{param_specs, params_from_set, validator};
use pta_walker::bridge::{CollectLog, Controller, Inputs, TickInfo, WalkerController};
use pta_walker::msgs::{
    from_wire_bytes, Clock, FootPressure, Imu, JointState, Time, Twist, WrenchStamped,
};
use pta_walker::ros::clock::{SimClock, TickGrid};
use pta_walker::ros::param_requests as requests;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, GetParameterTypesRequest, GetParametersRequest,
    ListParametersRequest, SetParametersRequest,
};

/// Every target, by name (the name of its `fuzz_targets/` file and corpus directory).
pub const TARGETS: &[(&str, fn(&[u8]))] = &[
    ("foot_pressure_cdr", foot_pressure_cdr),
    ("twist_cdr", twist_cdr),
    ("clock_cdr", clock_cdr),
    ("get_parameters_cdr", get_parameters_cdr),
    ("get_parameter_types_cdr", get_parameter_types_cdr),
    ("list_parameters_cdr", list_parameters_cdr),
    ("describe_parameters_cdr", describe_parameters_cdr),
    ("set_parameters_cdr", set_parameters_cdr),
    (
        "set_parameters_atomically_cdr",
        set_parameters_atomically_cdr,
    ),
    ("params_file", params_file),
    ("ros_args", ros_args),
    ("urdf", urdf),
];

/// The node's fully qualified name, as `pta_walker` starts by default.
const FQN: &str = "/pta_walker";
const PERIOD: Duration = Duration::from_millis(5);

/// The bundled parameters and the bundled robot, built once.
struct Fixture {
    params: Params,
    model: Arc<RobotModel>,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let params = pta_walker::bridge::params::bundled().expect("bundled parameters load");
        let model = pta_walker::bridge::load_model(&params).expect("bundled URDF loads");
        Fixture {
            params,
            model: Arc::new(model),
        }
    })
}

fn controller(model: Arc<RobotModel>, params: Params) -> Option<WalkerController> {
    WalkerController::new(model, params, CollectLog::new("fuzz"), FQN).ok()
}

fn tick_info(index: u64, now: Time) -> TickInfo {
    TickInfo {
        index,
        now,
        period: PERIOD,
        missed: 0,
    }
}

/// The walker the inputs go to: one per process, as in the node, ticked on the 200 Hz grid.
/// Building a walker plans its first step (milliseconds), so it is kept from input to input: a
/// finding may then depend on the inputs before it (libFuzzer prints the panic and its input;
/// the regression test reproduces the state).
struct Live {
    c: WalkerController,
    index: u64,
}

thread_local! {
    static LIVE: std::cell::RefCell<Option<Live>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` on the live controller with the next tick's info (`now`: the grid's next time,
/// unless given).
fn with_live(now: Option<Time>, f: impl FnOnce(&mut WalkerController, &TickInfo)) {
    LIVE.with(|l| {
        let mut l = l.borrow_mut();
        let live = l.get_or_insert_with(|| {
            let f = fixture();
            let Some(c) = controller(f.model.clone(), f.params.clone()) else {
                panic!("the bundled walker does not start");
            };
            Live { c, index: 0 }
        });
        live.index += 1;
        let now =
            now.unwrap_or_else(|| Time::from_nanos(live.index as i64 * PERIOD.as_nanos() as i64));
        f(&mut live.c, &tick_info(live.index, now));
    });
}

/// One tick of the live controller with `inputs`, as the runtime runs it.
fn tick_with(inputs: &Inputs, now: Option<Time>) {
    with_live(now, |c, tick| {
        c.tick(tick, inputs);
        let _ = c.diagnostics(tick.now);
    });
}

/// One sample into a subscription's slot, as `Runtime::take_inputs` puts it there.
fn latest<T: Clone>(m: T, now: Time) -> pta_walker::bridge::Latest<T> {
    pta_walker::bridge::Latest {
        msg: Some(m.clone()),
        received_at: Some(now),
        batch: vec![m],
        arrivals: vec![now],
        new: 1,
        total: 1,
        superseded: 0,
    }
}

/// `pta_walker_msgs/FootPressure` on `foot_pressure/left` and `/right`: decoded, compared with
/// the tick's time (the sim-time input sync), then through a controller tick on both soles.
pub fn foot_pressure_cdr(data: &[u8]) {
    let Ok(m) = from_wire_bytes::<FootPressure>(data) else {
        return;
    };
    let now = Time::ZERO;
    let _behind = m.header.stamp.to_nanos() < now.to_nanos();
    let inputs = Inputs {
        foot_left: latest(m.clone(), now),
        foot_right: latest(m, now),
        ..Inputs::default()
    };
    tick_with(&inputs, None);
}

/// `geometry_msgs/Twist` on `cmd_vel`: decoded, then through a controller tick.
pub fn twist_cdr(data: &[u8]) {
    let Ok(m) = from_wire_bytes::<Twist>(data) else {
        return;
    };
    let inputs = Inputs {
        cmd_vel: latest(m, Time::ZERO),
        ..Inputs::default()
    };
    tick_with(&inputs, None);
}

/// `sensor_msgs/JointState` on `joint_states`: decoded, then through a controller tick (the
/// odometry maps the names onto the model's joints and runs the kinematics on the positions).
pub fn joint_states_cdr(data: &[u8]) {
    let Ok(m) = from_wire_bytes::<JointState>(data) else {
        return;
    };
    let inputs = Inputs {
        joint_states: latest(m, Time::ZERO),
        ..Inputs::default()
    };
    tick_with(&inputs, None);
}

/// `sensor_msgs/Imu` on `imu`: decoded, then through a controller tick (frame and orientation
/// checks, the trunk's tilt and rate).
pub fn imu_cdr(data: &[u8]) {
    let Ok(m) = from_wire_bytes::<Imu>(data) else {
        return;
    };
    let inputs = Inputs {
        imu: latest(m, Time::ZERO),
        ..Inputs::default()
    };
    tick_with(&inputs, None);
}

/// `geometry_msgs/WrenchStamped` on `foot_wrench/left` and `/right`: decoded, then through a
/// controller tick on both soles (CoP from the wrench, the sensor forces that have it).
pub fn foot_wrench_cdr(data: &[u8]) {
    let Ok(m) = from_wire_bytes::<WrenchStamped>(data) else {
        return;
    };
    let inputs = Inputs {
        wrench_left: latest(m.clone(), Time::ZERO),
        wrench_right: latest(m, Time::ZERO),
        ..Inputs::default()
    };
    tick_with(&inputs, None);
}

/// `rosgraph_msgs/Clock` on `/clock`: decoded, into the sim clock, the tick grid (started at
/// 0, so a time before it is a backward jump), then a controller tick at the grid's stamp when
/// that is not before the last one.
pub fn clock_cdr(data: &[u8]) {
    let Ok(m) = from_wire_bytes::<Clock>(data) else {
        return;
    };
    let clock = SimClock::new();
    clock.update(Time::ZERO);
    clock.update(m.clock);
    let mut grid = TickGrid::new(PERIOD);
    let _ = grid.poll(0);
    let now = clock.now().unwrap_or(Time::ZERO);
    if let Some(d) = grid.poll(now.to_nanos()) {
        // Forward only: a backward stamp restarts the walker (a new plan, milliseconds), which
        // the grid's reset above and the controller's own tests cover.
        thread_local! {
            static LAST: std::cell::Cell<i64> = const { std::cell::Cell::new(i64::MIN) };
        }
        if LAST.with(|l| l.replace(l.get().max(d.stamp_ns)) <= d.stamp_ns) {
            tick_with(&Inputs::default(), Some(Time::from_nanos(d.stamp_ns)));
        }
    }
}

/// The node's parameter table: the walker's declared parameters and `use_sim_time`, with the
/// node's validator (types, ranges and cross-checks of the whole set). The validator runs here
/// without the robot model, as at the node's start-up before the model is loaded: with it, every
/// accepted set also plans walks on the robot (`pta_core::check_params`, ~0.1-1 s a set), which
/// is the walking core's check of a validated `Params`, not decoding, and would hold the fuzzer
/// to a few inputs a second.
fn walker_table() -> ParamTable {
    let f = fixture();
    let mut specs = param_specs(&f.params);
    specs.push(pta_walker::bridge::ParamSpec::new(
        "use_sim_time",
        ros_args::ParamValue::Bool(false),
        "",
    ));
    // The gate as at start-up: standing with the bundled generator.
    let gate = pta_walker::bridge::generator_gate::GeneratorGate::default();
    ParamTable::new(specs, Some(validator(Arc::new(OnceLock::new()), gate)))
}

pub fn get_parameters_cdr(data: &[u8]) {
    if let Ok(req) = from_wire_bytes::<GetParametersRequest>(data) {
        let _ = requests::get(&walker_table(), &req);
    }
}

pub fn get_parameter_types_cdr(data: &[u8]) {
    if let Ok(req) = from_wire_bytes::<GetParameterTypesRequest>(data) {
        let _ = requests::get_types(&walker_table(), &req);
    }
}

pub fn list_parameters_cdr(data: &[u8]) {
    if let Ok(req) = from_wire_bytes::<ListParametersRequest>(data) {
        let _ = requests::list(&walker_table(), &req);
    }
}

pub fn describe_parameters_cdr(data: &[u8]) {
    if let Ok(req) = from_wire_bytes::<DescribeParametersRequest>(data) {
        let _ = requests::describe(&walker_table(), &req);
    }
}

/// What the runtime does with accepted changes: the controller converts the new set and
/// applies it, then ticks.
fn apply_changes(t: &ParamTable, changed: &[(String, ros_args::ParamValue)]) {
    if changed.is_empty() {
        return;
    }
    with_live(None, |c, tick| {
        c.parameters_changed(changed, t.values());
        c.tick(tick, &Inputs::default());
    });
}

pub fn set_parameters_cdr(data: &[u8]) {
    if let Ok(req) = from_wire_bytes::<SetParametersRequest>(data) {
        let mut t = walker_table();
        let out = requests::set(&mut t, &req);
        apply_changes(&t, &out.changed);
    }
}

pub fn set_parameters_atomically_cdr(data: &[u8]) {
    if let Ok(req) = from_wire_bytes::<SetParametersRequest>(data) {
        let mut t = walker_table();
        let out = requests::set_atomically(&mut t, &req);
        apply_changes(&t, &out.changed);
    }
}

/// A parameter file as `--params-file` hands it to the node (read through the node's own
/// loader), into the node's table at start-up, then the set converted to the walker's
/// parameters as the node does before it walks; and the same text as the offline commands'
/// `--params-file` (onto the bundled parameters).
pub fn params_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok((args, _)) =
        ros_args::parse_args(["pta_walker", "--ros-args", "--params-file", "f.yaml"])
    else {
        panic!("the fixed command line does not parse");
    };
    let base = std::path::Path::new("/");
    let read = |_: &std::path::Path| Ok(text.to_string());
    let _ = args.parameter_origins_with(base, FQN, read);
    if let Ok(overrides) = args.load_parameter_overrides_with(base, read) {
        let mut t = walker_table();
        if t.start(&overrides.for_node(FQN)).is_ok() {
            let _ = params_from_set(t.values());
        }
    }
    let mut p = fixture().params.clone();
    let _ = pta_walker::bridge::params::apply_yaml(&mut p, text, "f.yaml", FQN);
}

/// A command line (arguments separated by NUL bytes) through the `--ros-args` grammar, then
/// what the node resolves with it: its name, its topics and services, the `-p` overrides.
pub fn ros_args(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let argv = std::iter::once("pta_walker").chain(text.split('\0'));
    let Ok((args, _rest)) = ros_args::parse_args(argv) else {
        return;
    };
    let Ok(id) = args.node_identity("pta_walker", "/") else {
        return;
    };
    let fqn = id.fully_qualified_name();
    for name in ["foot_pressure/left", "cmd_vel", "/clock", "~/state"] {
        let _ = args.resolve_topic(&id, name);
    }
    let _ = args.resolve_service(&id, "~/set_parameters");
    let _ = args.level_for(&id.logger_name());
    let no_files = |_: &std::path::Path| Err(std::io::Error::other("no files here"));
    if let Ok(o) = args.load_parameter_overrides_with(std::path::Path::new("/"), no_files) {
        let mut t = walker_table();
        let _ = t.start(&o.for_node(&fqn));
    }
}

/// A URDF as `robot.urdf_path` names it: parsed and checked into a model with the bundled
/// parameters, what `bridge::load_model` does after reading the file. (Starting a walker on the
/// model, or `pta_core::check_params` on it, plans walks: milliseconds an input, so left out
/// here as in [`walker_table`].)
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let f = fixture();
    if let Ok(model) = RobotModel::from_urdf_str(text, "fuzz.urdf", &f.params) {
        let _ = model.joint_names().count();
    }
}
