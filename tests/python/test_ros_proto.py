"""rclpy drives the ROS-layer prototype (examples/ros_proto.rs) over DDS on loopback.

Uses the fixtures of tests/python/conftest.py (`ros`, `node_process`): every test gets its own
ROS domain and runs the prototype as a separate process. Build it first:
`cargo build --release --example ros_proto` (the debug build is used if it is newer, or set
PTA_ROS_PROTO to a binary).

What is checked: name, namespace and remaps in the graph; JointTrajectory windows at the
control rate on one time base; the standard parameter services (list/get/describe/types/set/
set atomically) with descriptions, ranges and refusals with reasons; /parameter_events;
/rosout; /diagnostics; parameter files and bad command lines; /clock driving the loop with
use_sim_time; foot pressure and cmd_vel inputs; clean exit on SIGINT and SIGTERM.
"""
import os
import signal
import time
from pathlib import Path

import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

REPO = Path(__file__).resolve().parents[2]
NS, NAME = "/robot1", "walker"
FQN = f"{NS}/{NAME}"
BASE_ARGS = ["--ros-args", "-r", f"__ns:={NS}", "-r", f"__node:={NAME}"]
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)


def proto_binary() -> Path:
    env = os.environ.get("PTA_ROS_PROTO")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    found = [p for p in (target / "release/examples/ros_proto",
                         target / "debug/examples/ros_proto") if p.is_file()]
    if not found:
        pytest.fail("examples/ros_proto is not built: run "
                    f"`cargo build --release --example ros_proto` in {REPO}")
    return max(found, key=lambda p: p.stat().st_mtime)


@pytest.fixture
def proto(node_process):
    """start(*ros_args_and_more) -> NodeProcess of the prototype."""
    def start(*args, env=None):
        return node_process(*args, executable=proto_binary(), env=env, name="ros_proto")
    return start


def call(ros, future, what, timeout=10.0):
    ros.wait_for(future.done, timeout, what=what)
    return future.result()


def param_client(ros, node=FQN):
    client = AsyncParameterClient(ros.node, node)
    ros.wait_for(lambda: client.services_are_ready(), 15.0,
                 what=f"parameter services of {node}")
    return client


def test_graph_shows_name_namespace_and_remaps(ros, proto):
    p = proto(*BASE_ARGS, "-r", "joint_trajectory:=/ctrl/joint_trajectory",
              "-r", f"{NAME}:cmd_vel:=/teleop/cmd_vel", "-r", "other_node:~/state:=/nope")
    ros.wait_for(lambda: (NAME, NS) in ros.node.get_node_names_and_namespaces(), 15.0,
                 what=f"node {FQN} in the graph",
                 detail=lambda: str(ros.node.get_node_names_and_namespaces()))
    ros.wait_for_publishers("/ctrl/joint_trajectory", node_name=NAME)
    ros.wait_for_subscribers("/teleop/cmd_vel", node_name=NAME)
    ros.wait_for_publishers(f"{FQN}/state", node_name=NAME)   # ~/state, other node's rule ignored
    ros.wait_for_publishers(f"{FQN}/zmp", node_name=NAME)
    ros.wait_for_publishers("/diagnostics", node_name=NAME)
    ros.wait_for_subscribers(f"{NS}/foot_pressure/left", node_name=NAME)
    pubs = dict(ros.node.get_publisher_names_and_types_by_node(NAME, NS))
    assert pubs["/ctrl/joint_trajectory"] == ["trajectory_msgs/msg/JointTrajectory"]
    assert f"{NS}/joint_trajectory" not in pubs
    subs = dict(ros.node.get_subscriber_names_and_types_by_node(NAME, NS))
    assert subs["/teleop/cmd_vel"] == ["geometry_msgs/msg/Twist"]
    assert subs[f"{NS}/foot_pressure/left"] == ["pta_walker_msgs/msg/FootPressure"]
    services = dict(ros.node.get_service_names_and_types_by_node(NAME, NS))
    for srv in ("get_parameters", "get_parameter_types", "list_parameters",
                "describe_parameters", "set_parameters", "set_parameters_atomically"):
        assert f"{FQN}/{srv}" in services, services
    assert p.running


def test_joint_trajectory_window_at_the_rate(ros, proto):
    from diagnostic_msgs.msg import DiagnosticArray
    from trajectory_msgs.msg import JointTrajectory
    proto(*BASE_ARGS, "-p", "control.rate_hz:=200.0", "-p", "control.window_points:=7")
    got, arrivals = [], []

    def on_msg(msg):
        arrivals.append(time.monotonic())
        got.append(msg)
    # Deep reader history, so a busy test process does not drop samples itself.
    sub = ros.node.create_subscription(JointTrajectory, f"{NS}/joint_trajectory", on_msg,
                                       QoSProfile(depth=200,
                                                  reliability=ReliabilityPolicy.RELIABLE))
    diags = ros.collect(DiagnosticArray, "/diagnostics", RELIABLE)
    ros.wait_for_matched(sub)
    ros.wait_for(lambda: len(got) >= 400, 30.0, what="400 JointTrajectory messages")
    period = 5_000_000
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got]
    steps = [b - a for a, b in zip(stamps, stamps[1:])]
    # One time base on the 5 ms grid (aligned in system time too), strictly increasing.
    assert all(s % period == 0 for s in stamps), stamps[:5]
    assert all(st > 0 and st % period == 0 for st in steps), sorted(set(steps))[:10]
    # A gap is a tick the loop skipped (it was late); the node counts those. Any gap beyond
    # its count would be a sample lost on the way (reliable: none may be).
    gaps = sum(st // period - 1 for st in steps)
    last = stamps[-1]

    def missed_total():
        for d in reversed(diags):
            if d.header.stamp.sec * 10**9 + d.header.stamp.nanosec > last:
                loop = next(s for s in d.status if s.name == f"{FQN}: control loop")
                return {kv.key: kv.value for kv in loop.values}["missed_total"]
        return None
    missed = int(ros.wait_for(missed_total, 10.0, what="diagnostics after the last sample"))
    assert gaps <= missed, f"{gaps} grid points missing, the node skipped only {missed}"
    m = got[-1]
    assert m.joint_names == ["l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch",
                             "l_ankle_roll", "r_hip_roll", "r_hip_pitch", "r_knee",
                             "r_ankle_pitch", "r_ankle_roll"]
    assert len(m.points) == 7
    tfs = [p.time_from_start.sec * 10**9 + p.time_from_start.nanosec for p in m.points]
    assert tfs == [period * k for k in range(1, 8)]
    for p in m.points:
        assert len(p.positions) == len(p.velocities) == len(p.accelerations) == 10
    rate = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0])
    print(f"JointTrajectory: {rate:.1f} Hz at the subscriber over {len(arrivals)} messages; "
          f"{gaps} skipped ticks seen, node reports {missed}")


def test_parameter_services(ros, proto):
    from rcl_interfaces.msg import ParameterEvent, ParameterType
    proto(*BASE_ARGS, "-p", "demo.amplitude:=0.2")
    events = ros.collect(ParameterEvent, "/parameter_events",
                         QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    c = param_client(ros)

    names = call(ros, c.list_parameters(), "list").result.names
    assert {"control.rate_hz", "control.window_points", "demo.amplitude",
            "demo.frequency_hz", "robot.urdf_path", "use_sim_time"} <= set(names)
    prefixed = call(ros, c.list_parameters(prefixes=["demo"]), "list demo").result
    assert sorted(prefixed.names) == ["demo.amplitude", "demo.frequency_hz"]

    vals = call(ros, c.get_parameters(["demo.amplitude", "control.window_points", "nope"]),
                "get").values
    assert [v.type for v in vals] == [ParameterType.PARAMETER_DOUBLE,
                                      ParameterType.PARAMETER_INTEGER,
                                      ParameterType.PARAMETER_NOT_SET]
    assert vals[0].double_value == 0.2 and vals[1].integer_value == 20

    types = call(ros, c.get_parameter_types(["use_sim_time", "robot.urdf_path"]), "types").types
    assert list(types) == [ParameterType.PARAMETER_BOOL, ParameterType.PARAMETER_STRING]

    d = call(ros, c.describe_parameters(["demo.amplitude", "control.window_points",
                                         "robot.urdf_path"]), "describe").descriptors
    assert d[0].description.startswith("Amplitude")
    assert (d[0].floating_point_range[0].from_value, d[0].floating_point_range[0].to_value) == (0.0, 0.5)
    assert (d[1].integer_range[0].from_value, d[1].integer_range[0].to_value) == (1, 200)
    assert d[2].read_only
    assert call(ros, c.describe_parameters(["nope"]), "describe unknown").descriptors == []

    # Accepted: the value changes and a parameter event says so.
    r = call(ros, c.set_parameters([Parameter("demo.amplitude", value=0.25)]), "set").results
    assert r[0].successful, r[0].reason
    ros.wait_for(lambda: any(e.node == FQN and any(p.name == "demo.amplitude"
                                                   for p in e.changed_parameters)
                             for e in events), 10.0, what="parameter event for demo.amplitude")

    # Refused, each with its reason; the old value stays.
    cases = [
        (Parameter("demo.amplitude", value=0.9), "outside its range"),
        (Parameter("demo.amplitude", value=1), "of type double"),
        (Parameter("demo.frequency_hz", value=4.0), "peak joint speed"),
        (Parameter("robot.urdf_path", value="/tmp/x.urdf"), "read-only"),
        (Parameter("control.window_points", value=0), "outside its range"),
        (Parameter("not_declared", value=True), "not declared"),
    ]
    results = call(ros, c.set_parameters([p for p, _ in cases]), "set bad").results
    for (p, want), res in zip(cases, results):
        assert not res.successful and want in res.reason, (p.name, res.reason)
    vals = call(ros, c.get_parameters(["demo.amplitude", "demo.frequency_hz"]), "get").values
    assert (vals[0].double_value, vals[1].double_value) == (0.25, 0.5)

    # Atomically: all or nothing.
    res = call(ros, c.set_parameters_atomically([Parameter("demo.amplitude", value=0.1),
                                                 Parameter("demo.frequency_hz", value=9.0)]),
               "atomic bad").result
    assert not res.successful and "outside its range" in res.reason
    assert call(ros, c.get_parameters(["demo.amplitude"]), "get").values[0].double_value == 0.25
    res = call(ros, c.set_parameters_atomically([Parameter("demo.amplitude", value=0.1),
                                                 Parameter("demo.frequency_hz", value=4.0)]),
               "atomic ok").result
    assert res.successful, res.reason  # 2*pi*0.1*4 = 2.51 rad/s: fine together


def test_parameters_from_files_and_overrides(ros, proto, tmp_path):
    f1 = tmp_path / "a.yaml"
    f1.write_text("/**:\n  ros__parameters:\n    demo:\n      amplitude: 0.3\n"
                  "      frequency_hz: 0.25\n")
    f2 = tmp_path / "b.yaml"
    f2.write_text(f"{NS}:\n  {NAME}:\n    ros__parameters:\n      control:\n"
                  "        window_points: 3\nother_node:\n  ros__parameters:\n"
                  "    demo.amplitude: 0.01\n")
    proto(*BASE_ARGS, "--params-file", str(f1), "--params-file", str(f2),
          "-p", "demo.frequency_hz:=0.5")
    c = param_client(ros)
    vals = call(ros, c.get_parameters(["demo.amplitude", "demo.frequency_hz",
                                       "control.window_points"]), "get").values
    assert (vals[0].double_value, vals[1].double_value, vals[2].integer_value) == (0.3, 0.5, 3)


@pytest.mark.parametrize("args, message", [
    (["--ros-args", "--bogus"], r"invalid ROS argument .*--bogus.*unknown ROS argument"),
    (["--ros-args", "-p", "demo.amplitude:=0.7"], r"demo\.amplitude = 0\.7 is outside its range"),
    (["--ros-args", "-p", "demo.amplitude:=1"], r"write 1\.0 for a double"),
    (["--ros-args", "-p", "demo.amplitude:=0.3", "-p", "demo.frequency_hz:=3.0"],
     r"peak joint speed"),
    (["--ros-args", "-r", "__ns:=robot"], r"cannot parse remap rule"),
    (["--ros-args", "--params-file", "/nonexistent/p.yaml"], r"cannot read parameter file"),
])
def test_bad_command_lines_stop_with_a_reason(proto, args, message):
    p = proto(*args)
    assert p.wait(timeout=20.0) == 1
    p.wait_for_output(message, timeout=5.0)


def test_bad_params_file_names_file_line_and_key(proto, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("pta_walker:\n  ros__parameters:\n    demo:\n      amplitude: [0.1, x]\n")
    p = proto("--ros-args", "--params-file", str(f))
    assert p.wait(timeout=20.0) == 1
    p.wait_for_output(rf"{f}:4:\d+: key '/pta_walker: ros__parameters: demo.amplitude': "
                      r"sequence elements must all have the same type", timeout=5.0)


def test_rosout_and_diagnostics(ros, proto):
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    logs = ros.collect(Log, "/rosout", QoSProfile(depth=1000,
                                                 reliability=ReliabilityPolicy.RELIABLE,
                                                 durability=DurabilityPolicy.TRANSIENT_LOCAL))
    diags = ros.collect(DiagnosticArray, "/diagnostics", RELIABLE)
    proto(*BASE_ARGS)
    ros.wait_for(lambda: any(m.name == "robot1.walker" and "running at 200.0 Hz" in m.msg
                             for m in logs), 15.0, what="the start-up line on /rosout",
                 detail=lambda: str([(m.name, m.msg) for m in logs]))
    ros.wait_for(lambda: len(diags) >= 2, 15.0, what="two /diagnostics messages")
    loop = next(s for s in diags[-1].status if s.name == f"{FQN}: control loop")
    values = {kv.key: kv.value for kv in loop.values}
    assert values["time_source"] == "wall"
    assert float(values["rate_target_hz"]) == 200.0
    print("diagnostics:", loop.message, values)


def test_sim_time_drives_the_loop(ros, proto):
    from rosgraph_msgs.msg import Clock
    from trajectory_msgs.msg import JointTrajectory
    proto(*BASE_ARGS, "-p", "use_sim_time:=true")
    got = ros.collect(JointTrajectory, f"{NS}/joint_trajectory", RELIABLE)
    clock = ros.node.create_publisher(Clock, "/clock", BEST_EFFORT)
    ros.wait_for_matched(got.subscription)
    ros.wait_for_matched(clock)
    ros.spin_for(0.3)  # no /clock yet: nothing is published (checked after matching)
    assert got == []
    t = 1_000 * 10**9  # sim time 1000 s
    sent = []
    for _ in range(200):  # bounded: 200 ms of sim time in 1 ms steps
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(t, 10**9)
        clock.publish(msg)
        sent.append(t)
        t += 1_000_000
        ros.spin_for(0.002)
    ros.wait_for(lambda: len(got) >= 10, 10.0, what="trajectories on sim time")
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got]
    assert all(s % 5_000_000 == 0 for s in stamps), stamps[:5]   # on the 5 ms sim grid
    assert min(stamps) >= sent[0] and max(stamps) <= sent[-1]
    assert stamps == sorted(set(stamps))


def test_inputs_reach_the_controller(ros, proto):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist
    from pta_walker_msgs.msg import FootPressure, WalkState
    proto(*BASE_ARGS)
    states = ros.collect(WalkState, f"{FQN}/state", RELIABLE)
    diags = ros.collect(DiagnosticArray, "/diagnostics", RELIABLE)
    foot = ros.node.create_publisher(FootPressure, f"{NS}/foot_pressure/left", BEST_EFFORT)
    cmd = ros.node.create_publisher(Twist, f"{NS}/cmd_vel", RELIABLE)
    ros.wait_for_matched(foot)
    ros.wait_for_matched(cmd)
    ros.wait_for(lambda: states and not states[-1].sensors_live, 10.0, what="open-loop state")

    def feed():
        m = FootPressure()
        m.header.frame_id = "l_sole"
        m.forces = [1.0, 2.0, 3.0]
        foot.publish(m)
        cmd.publish(Twist())
        return states and states[-1].sensors_live
    ros.wait_for(feed, 10.0, what="WalkState.sensors_live after FootPressure")

    def counted():
        if not diags:
            return False
        inputs = next((s for s in diags[-1].status if s.name == f"{FQN}: inputs"), None)
        values = {kv.key: kv.value for kv in inputs.values} if inputs else {}
        return int(values.get(f"{NS}/cmd_vel.received", 0)) > 0
    ros.wait_for(counted, 10.0, what="cmd_vel counted in /diagnostics")


@pytest.mark.parametrize("sig, name", [(signal.SIGINT, "SIGINT"), (signal.SIGTERM, "SIGTERM")])
def test_clean_exit_on_signal(ros, proto, sig, name):
    p = proto(*BASE_ARGS)
    p.wait_for_output(r"running at", timeout=15.0)
    p.proc.send_signal(sig)
    assert p.wait(timeout=10.0) == 0
    p.wait_for_output(rf"shutting down on {name}: \d+ ticks", timeout=5.0)
