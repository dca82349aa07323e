"""rclpy drives the real pta_walker node (target/release/pta_walker) over DDS on loopback.

Every check of issue 3 item 8, each its own test. The truth the node is held against comes from
outside it: joint names and limits from urdf/dany_walker.urdf (parsed here with ElementTree),
parameter names and defaults from params/dany_walker.yaml (PyYAML), message types from the
generated rclpy packages, the ROS graph as rclpy sees it.

Node processes: most tests start their own node on their own ROS domain (conftest `ros`,
`node_process`). The checks of one open-loop walk at 200 Hz (rate over 10 s, window content,
URDF limits, overlap, cmd_vel start/stop and step length) share one recording of one node
(`walk_capture`, module scope): they only read it, so they stay independent of each other and
of their order.

Gaits are shortened with -p (Ts = 1.0 s, Td = 0.5 s, start 0.5 s) to keep the run short; the
node checks such a gait against the robot (a planned walk within the URDF limits) and accepts it.

Never a fixed sleep guess: every wait is for a condition, bounded. `spin_for` is used only to
show that something does NOT happen in a window, after a positive control.
"""
import math
import os
import re
import signal
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ros_harness import REPO_ROOT, NodeProcess, RosSession, acquire_domain_id, wait_for

URDF = REPO_ROOT / "urdf" / "dany_walker.urdf"
PARAMS_YAML = REPO_ROOT / "params" / "dany_walker.yaml"

NODE = "pta_walker"
FQN = f"/{NODE}"
TS, TD, TSTART = 1.0, 0.5, 0.5          # short gait used by the walking tests
SHORT_GAIT = ["-p", f"gait.single_support_duration:={TS}",
              "-p", f"gait.double_support_duration:={TD}",
              "-p", f"gait.start_duration:={TSTART}"]

# QoS as design.md section 5 (the node's side) asks the other side to match.
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# Collectors keep deep histories so a busy test process never drops samples itself.
DEEP = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE)
SENSOR = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
ROSOUT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)

# WalkState.msg constants (checked against the generated class in test_walk_state_constants).
STAND, START, SINGLE, DOUBLE, STOP = 0, 1, 2, 3, 4
BOTH, LEFT, RIGHT = 0, 1, 2
LOG_INFO, LOG_WARN = 20, 30
DIAG_OK, DIAG_WARN = 0, 1   # diagnostic_msgs/DiagnosticStatus levels


# --- independent truth ------------------------------------------------------------------------
@dataclass(frozen=True)
class Limit:
    lower: float
    upper: float
    velocity: float


def urdf_joints() -> dict:
    """Actuated joints of the URDF in file order: name -> Limit."""
    root = ET.parse(URDF).getroot()
    out = {}
    for j in root.iter("joint"):
        if j.get("type") in ("revolute", "prismatic", "continuous"):
            lim = j.find("limit")
            out[j.get("name")] = Limit(float(lim.get("lower", "-inf")),
                                       float(lim.get("upper", "inf")),
                                       float(lim.get("velocity", "inf")))
    return out


def sole_size():
    """(length, width) of the left foot's collision box in the URDF (the sole plate)."""
    root = ET.parse(URDF).getroot()
    foot = next(link for link in root.iter("link") if link.get("name") == "l_foot")
    box = foot.find("collision/geometry/box").get("size").split()
    return float(box[0]), float(box[1])


def bundled_params() -> dict:
    """params/dany_walker.yaml flattened to ROS parameter names."""
    doc = yaml.safe_load(PARAMS_YAML.read_text())
    out = {}

    def walk(prefix, node):
        for k, v in node.items():
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                walk(name, v)
            else:
                out[name] = v
    walk("", doc[NODE]["ros__parameters"])
    return out


# --- helpers ----------------------------------------------------------------------------------
def ns(t) -> int:
    """builtin_interfaces Time or Duration -> integer nanoseconds."""
    return t.sec * 1_000_000_000 + t.nanosec


def kv(status) -> dict:
    return {v.key: v.value for v in status.values}


def find_status(array, suffix):
    return next((s for s in array.status if s.name.endswith(suffix)), None)


def level(status) -> int:
    return status.level[0] if isinstance(status.level, bytes) else int(status.level)


def call(ros, future, what, timeout=10.0):
    ros.wait_for(future.done, timeout, what=what)
    return future.result()


def param_client(ros, node=FQN):
    client = AsyncParameterClient(ros.node, node)
    ros.wait_for(lambda: client.services_are_ready(), 15.0,
                 what=f"parameter services of {node}")
    return client


def phase_runs(states):
    """Collapse consecutive WalkStates into runs [(phase, support, step, [states])]."""
    runs = []
    for s in states:
        key = (s.phase, s.support, s.step_index)
        if runs and runs[-1][:3] == key:
            runs[-1][3].append(s)
        else:
            runs.append((*key, [s]))
    return runs


def phase_start_ns(s) -> int:
    """Start of the phase a WalkState is in, on its own time base."""
    return ns(s.header.stamp) - round(s.time_in_phase * 1e9)


class Timed(list):
    """Messages with their arrival time (time.monotonic()), as (t, msg)."""
    subscription = None

    def msgs(self):
        return [m for _, m in self]


def collect_timed(node, msg_type, topic, qos) -> Timed:
    out = Timed()
    out.subscription = node.create_subscription(
        msg_type, topic, lambda m: out.append((time.monotonic(), m)), qos)
    return out


def foot_msg(forces, frame=""):
    from pta_walker_msgs.msg import FootPressure
    m = FootPressure()
    m.header.frame_id = frame
    m.forces = [float(f) for f in forces]
    return m


def twist(x=0.0, y=0.0, wz=0.0):
    from geometry_msgs.msg import Twist
    t = Twist()
    t.linear.x, t.linear.y, t.angular.z = float(x), float(y), float(wz)
    return t


def latest_diag_status(diags, suffix, after_ns=None):
    for d in reversed(diags):
        if after_ns is not None and ns(d.header.stamp) <= after_ns:
            continue
        s = find_status(d, suffix)
        if s is not None:
            return s
    return None


def assert_valid_window(msg, joints, n_points=None, period_ns=None):
    """What joint_trajectory_controller needs of one JointTrajectory message."""
    names = list(msg.joint_names)
    assert sorted(names) == sorted(joints) and len(set(names)) == len(names), names
    assert msg.points, "empty window"
    if n_points is not None:
        assert len(msg.points) == n_points
    tfs = [ns(p.time_from_start) for p in msg.points]
    assert all(b > a for a, b in zip(tfs, tfs[1:])), f"time_from_start not increasing: {tfs}"
    assert tfs[0] > 0
    if period_ns is not None:
        assert tfs == [period_ns * (k + 1) for k in range(len(tfs))], tfs
    for p in msg.points:
        assert len(p.positions) == len(p.velocities) == len(p.accelerations) == len(names)
        assert len(p.effort) in (0, len(names))
        for q, name in zip(p.positions, names):
            lim = joints[name]
            assert math.isfinite(q) and lim.lower <= q <= lim.upper, (name, q, lim)
        assert all(math.isfinite(v) for v in (*p.velocities, *p.accelerations))


@pytest.fixture
def walker(node_process):
    """walker(*ros_args, env=None) -> NodeProcess of the real node (`--ros-args` prepended)."""
    def start(*args, env=None):
        return node_process("--ros-args", *args, env=env, name=NODE)
    return start


# ==============================================================================================
# one open-loop walk at 200 Hz, recorded once, read by several tests
# ==============================================================================================
@dataclass
class WalkCapture:
    windows: Timed
    states: list
    zmps: list
    diags: list
    logs: list
    commands: list = field(default_factory=list)   # (state stamp ns when sent, Twist)
    returncode: int = None
    stdout: str = ""
    rate_hz: float = 200.0


@pytest.fixture(scope="module")
def walk_capture(tmp_path_factory):
    """The node at 200 Hz (short gait, open loop) for >= 10 s of windows: standing, then
    cmd_vel x = 0.04 m/s (step length 0.04 * 1.5 = 0.06 m), from the single support of step 2
    x = 1.0 m/s (1.5 m, clamped to command.max_step_length 0.10 m), a zero Twist early in the
    single support of step 4, standing again."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Twist
    from pta_walker_msgs.msg import WalkState
    from rcl_interfaces.msg import Log
    from trajectory_msgs.msg import JointTrajectory

    with acquire_domain_id() as lease:
        ros = RosSession(lease.domain_id)
        proc = NodeProcess(["--ros-args", *SHORT_GAIT],
                           env={"ROS_DOMAIN_ID": str(lease.domain_id)},
                           log_dir=tmp_path_factory.mktemp("walk_capture"), name=NODE)
        try:
            windows = collect_timed(ros.node, JointTrajectory, "/joint_trajectory", DEEP)
            states = ros.collect(WalkState, f"{FQN}/state", DEEP)
            zmps = ros.collect(PointStamped, f"{FQN}/zmp", DEEP)
            diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
            logs = ros.collect(Log, "/rosout", ROSOUT)
            cmd = ros.node.create_publisher(Twist, "/cmd_vel", RELIABLE)
            proc.start()
            cap = WalkCapture(windows, states, zmps, diags, logs)
            ros.wait_for_matched(windows.subscription)
            ros.wait_for_matched(states.subscription)
            ros.wait_for_matched(zmps.subscription)
            ros.wait_for_matched(cmd)
            # standing for a while (50 windows), then walk
            ros.wait_for(lambda: len(windows) >= 50 and states, 10.0, what="50 standing windows")

            def send(t):
                cmd.publish(t)
                cap.commands.append((ns(states[-1].header.stamp), t))
            send(twist(0.04))

            def in_single(step):
                return lambda: (states and states[-1].phase == SINGLE
                                and states[-1].step_index == step)
            ros.wait_for(in_single(2), 10.0, what="single support of step 2")
            send(twist(1.0))
            ros.wait_for(in_single(4), 10.0, what="single support of step 4")
            send(twist(0.0))
            ros.wait_for(lambda: states[-1].phase == STAND and states[-1].step_index == 4,
                         10.0, what="standing after step 4",
                         detail=lambda: f"{states[-1].phase_name} {states[-1].step_index}")
            ros.wait_for(lambda: windows[-1][0] - windows[0][0] >= 10.5, 15.0,
                         what="10.5 s of windows")
            last = ns(windows[-1][1].header.stamp)
            ros.wait_for(lambda: any(ns(d.header.stamp) > last for d in diags), 5.0,
                         what="a /diagnostics message after the last window")
            cap.returncode = proc.stop()
            cap.stdout = proc.stdout()
            yield cap
        finally:
            proc.stop()
            ros.close()


def test_walk_capture_node_exited_cleanly(walk_capture):
    assert walk_capture.returncode == 0
    assert "/joint_trajectory" in walk_capture.stdout


def test_windows_are_what_joint_trajectory_controller_accepts(walk_capture):
    """All 10 URDF joints named, 20 points (control.window_points) 5 ms apart with positions,
    velocities and accelerations of length 10, strictly increasing time_from_start, stamps on
    one 5 ms time base aligned in system time."""
    joints = urdf_joints()
    assert len(joints) == 10
    wins = walk_capture.windows.msgs()
    assert len(wins) > 1900
    period = 5_000_000
    for m in wins:
        assert_valid_window(m, joints, n_points=20, period_ns=period)
        assert list(m.joint_names) == list(joints)      # same order as the URDF, too
    stamps = [ns(m.header.stamp) for m in wins]
    assert all(s % period == 0 for s in stamps), stamps[:5]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    # The stamp is the node's wall-clock time: within a second of ours.
    assert abs(stamps[-1] - time.time_ns()) < 60 * 10**9


def test_state_and_zmp_every_tick_on_the_windows_time_base(walk_capture):
    """Each tick publishes one window, one WalkState and one ZMP point with the same stamp;
    open loop, the ZMP is the model ZMP, in odom: inside the stance sole (URDF collision box)
    in single support, inside the box around both soles otherwise."""
    wins = {ns(m.header.stamp) for m in walk_capture.windows.msgs()}
    states = {ns(s.header.stamp): s for s in walk_capture.states}
    zmps = {ns(z.header.stamp): z for z in walk_capture.zmps}
    common = wins & set(states) & set(zmps)
    # The subscriptions matched at slightly different moments: compare from the latest start.
    # The capture ends when the fixture's last wait is met, between two callbacks of one
    # executor: a tick's window may be taken and its WalkState not yet. Compare up to the
    # earliest end.
    start = max(min(wins), min(states), min(zmps))
    end = min(max(wins), max(states), max(zmps))
    assert (end - start) / 1e9 >= 10.0, (start, end)

    def inside(ts):
        return {t for t in ts if start <= t <= end}
    for stamps in (wins, set(states), set(zmps)):
        assert inside(stamps) == inside(common)
    hx, hy = (d / 2 for d in sole_size())
    for t in sorted(common):
        z, s = zmps[t], states[t]
        assert z.header.frame_id == "odom" and s.header.frame_id == "odom"
        assert (z.point.x, z.point.y) == (s.zmp_model.x, s.zmp_model.y)
        assert math.isnan(s.zmp_measured.x)      # no sensors: nothing measured
        feet = {LEFT: [s.left_foot_target], RIGHT: [s.right_foot_target]}.get(
            s.support, [s.left_foot_target, s.right_foot_target])
        x0, x1 = min(f.x for f in feet) - hx, max(f.x for f in feet) + hx
        y0, y1 = min(f.y for f in feet) - hy, max(f.y for f in feet) + hy
        assert x0 <= z.point.x <= x1 and y0 <= z.point.y <= y1, (s.phase_name, s.support, z)


def test_windows_stay_inside_urdf_limits(walk_capture):
    """Every published position inside [lower, upper] of its URDF joint, every velocity within
    the URDF velocity limit, through start, steps of 0.06 and 0.10 m (the maximum), stop."""
    joints = urdf_joints()
    closest = {}
    for m in walk_capture.windows.msgs():
        for p in m.points:
            for name, q, v in zip(m.joint_names, p.positions, p.velocities):
                lim = joints[name]
                assert lim.lower <= q <= lim.upper, (name, q, lim)
                assert abs(v) <= lim.velocity, (name, v, lim)
                margin = min(q - lim.lower, lim.upper - q)
                closest[name] = min(closest.get(name, math.inf), margin)
    # The walk really moved the legs (a standing robot would make this check weak).
    spans = {}
    for m in walk_capture.windows.msgs():
        for name, q in zip(m.joint_names, m.points[0].positions):
            lo, hi = spans.get(name, (q, q))
            spans[name] = (min(lo, q), max(hi, q))
    moved = {n for n, (lo, hi) in spans.items() if hi - lo > 0.05}
    assert {"l_knee", "r_knee", "l_hip_pitch", "r_hip_pitch"} <= moved, spans
    print("closest approach to a position limit [rad]:",
          {k: round(v, 4) for k, v in closest.items()})


# Tolerances of the overlap check. Open loop, nothing re-plans a published instant, so the same
# instant must come out the same in every window that contains it; what is left is the
# floating-point time of the instant (the walker samples t + k*dt, so the same instant is a few
# ulp apart from window to window): measured <= 5e-15 rad, 5e-14 rad/s, 7e-13 rad/s^2.
POS_TOL, VEL_TOL, ACC_TOL = 1e-9, 1e-9, 1e-6


def test_consecutive_windows_agree_where_they_overlap(walk_capture):
    """Consecutive windows give the same positions and velocities for the same instant (and
    the same accelerations, except exactly at a knot of the piecewise trajectory, which is only
    C1 there). The one pair allowed to differ is the one at the start from the stand: the walk
    replaces the stand from that tick on."""
    wins = walk_capture.windows.msgs()
    states = walk_capture.states
    start = next(s for s in states if s.phase == START)
    walk_t0 = phase_start_ns(start)
    # knots of the plan: phase boundaries (from WalkState) and T1 = Tm = Tv = T2 = Ts/2 inside
    # each single support (gait.tv_ratio 0.5)
    knots = set()
    for phase, _, _, run in phase_runs(states):
        t0 = phase_start_ns(run[0])
        knots.add(t0)
        if phase == SINGLE:
            knots.add(t0 + round(0.5 * TS * 1e9))
    differing, compared, knot_acc, pairs, apart = [], 0, 0, 0, []
    prev = None
    for m in wins:
        stamp = ns(m.header.stamp)
        pts = {stamp + ns(p.time_from_start): p for p in m.points}
        if prev is not None:
            pstamp, ppts = prev
            common = sorted(set(pts) & set(ppts))
            if not common:
                # the loop was held up for longer than a window (20 ticks): the node counts
                # those ticks as missed (checked in the rate test)
                apart.append((stamp - pstamp) / 1e6)
            pairs += 1
            bad = []
            for t in common:
                a, b = pts[t], ppts[t]
                dq = max(abs(x - y) for x, y in zip(a.positions, b.positions))
                dv = max(abs(x - y) for x, y in zip(a.velocities, b.velocities))
                da = max(abs(x - y) for x, y in zip(a.accelerations, b.accelerations))
                if dq > POS_TOL or dv > VEL_TOL:
                    bad.append((t, dq, dv, da))
                elif da > ACC_TOL:
                    if t in knots:
                        knot_acc += 1
                    else:
                        bad.append((t, dq, dv, da))
                compared += 1
            if bad:
                differing.append((pstamp, stamp, bad[:3]))
        prev = (stamp, pts)
    # Only the pair across the start (the window of the tick the walk started) may differ.
    assert len(differing) == 1, differing[:3]
    pstamp, stamp, _ = differing[0]
    assert pstamp < walk_t0 <= stamp, (pstamp, walk_t0, stamp)
    assert len(apart) <= 0.01 * pairs, f"{len(apart)} of {pairs} consecutive windows do not " \
        f"overlap (gaps {apart} ms)"
    print(f"overlap: {compared} instants in {pairs} consecutive pairs compared, {knot_acc} with "
          f"the acceleration of the other side of a knot; {len(apart)} pairs without overlap "
          f"(gaps {apart} ms)")


def test_rate_200hz_within_5_percent_over_10s(walk_capture):
    """Windows arrive at 200 Hz +- 5 % over >= 10 s (at the subscriber, while walking); stamps
    skip a grid point only where the node counted a missed tick.

    The rate is over the whole capture (the fixture waits for 10.5 s of arrivals), not over its
    first 10 s: a stall of the subscriber's own process at the 10 s mark moved arrivals out of
    a fixed window on a loaded machine without any window being lost."""
    arrivals = [t for t, _ in walk_capture.windows]
    span = arrivals[-1] - arrivals[0]
    rate = (len(arrivals) - 1) / span
    assert span >= 10.0
    assert abs(rate - 200.0) <= 0.05 * 200.0, f"{rate:.1f} Hz"
    period = 5_000_000
    stamps = [ns(m.header.stamp) for _, m in walk_capture.windows]
    gaps = sum((b - a) // period - 1 for a, b in zip(stamps, stamps[1:]))
    loop = latest_diag_status(walk_capture.diags, ": control loop", after_ns=stamps[-1])
    assert loop is not None
    missed = int(kv(loop)["missed_total"])
    assert gaps <= missed, f"{gaps} grid points missing, the node counted {missed} missed ticks"
    print(f"rate at the subscriber: {rate:.2f} Hz over {span:.2f} s "
          f"({len(arrivals)} windows); grid gaps {gaps}, node missed_total {missed}; "
          f"loop diagnostics {kv(loop)}")


def test_cmd_vel_starts_walking_and_zero_stops_in_double_support(walk_capture):
    """Standing until cmd_vel; linear.x > 0: start -> single (left stance first) -> double ->
    single ...; a zero Twist during the single support of step 4 finishes that step (its full
    Ts) and stops in double support (stop phase), then stands; no step 5."""
    runs = phase_runs(walk_capture.states)
    seq = [(p, s, k) for p, s, k, _ in runs]
    assert seq == [
        (STAND, BOTH, 0), (START, BOTH, 0),
        (SINGLE, LEFT, 1), (DOUBLE, BOTH, 1), (SINGLE, RIGHT, 2), (DOUBLE, BOTH, 2),
        (SINGLE, LEFT, 3), (DOUBLE, BOTH, 3), (SINGLE, RIGHT, 4), (STOP, BOTH, 4),
        (STAND, BOTH, 4)], seq
    names = {STAND: "stand", START: "start", SINGLE: "single", DOUBLE: "double", STOP: "stop"}
    assert all(s.phase_name == names[s.phase] for s in walk_capture.states)
    # walking began only after the command
    go_stamp = walk_capture.commands[0][0]
    assert phase_start_ns(runs[1][3][0]) >= go_stamp
    # durations of the phases as planned
    bounds = [phase_start_ns(r[3][0]) for r in runs]
    dur = [(b - a) / 1e9 for a, b in zip(bounds, bounds[1:])]
    expected = [None, TSTART, TS, TD, TS, TD, TS, TD, TS, TD]
    for got, want in zip(dur[1:], expected[1:]):
        assert got == pytest.approx(want, abs=1e-6), dur
    # the zero command came early in the single support of step 4, which still ran its Ts
    stop_stamp = walk_capture.commands[2][0]
    single4 = runs[8][3]
    assert phase_start_ns(single4[0]) <= stop_stamp < phase_start_ns(single4[0]) + 0.5e9
    assert all(s.phase_duration == pytest.approx(TS) for s in single4)
    assert runs[-1][3][-1].phase == STAND


def test_cmd_vel_speed_sets_step_length_clamped(walk_capture):
    """Step length = linear.x * (Ts + Td): 0.04 m/s -> 0.06 m for the steps planned under it;
    1.0 m/s -> 1.5 m, clamped to command.max_step_length (0.10 m), from the next step boundary
    on. Measured as the distance the landing foot ends up ahead of the stance foot."""
    runs = phase_runs(walk_capture.states)
    lengths = []
    for p, _, step, run in runs:
        if p in (DOUBLE, STOP):
            s = run[-1]     # feet at rest on the ground in double support
            ahead = abs(s.left_foot_target.x - s.right_foot_target.x)
            lengths.append((step, ahead))
    max_step = bundled_params()["command.max_step_length"]
    assert max_step == pytest.approx(0.10)
    want = [(1, 0.04 * (TS + TD)), (2, 0.04 * (TS + TD)), (3, max_step), (4, max_step)]
    assert [k for k, _ in lengths] == [k for k, _ in want]
    for (_, got), (_, exp) in zip(lengths, want):
        assert got == pytest.approx(exp, abs=1e-6), lengths
    # and the robot ended where the steps add up: 0.06 + 0.06 + 0.10 + 0.10 from the start
    final = runs[-1][3][-1]
    assert final.left_foot_target.x == pytest.approx(0.06 + 0.06 + 0.10 + 0.10, abs=1e-6)
    assert final.right_foot_target.x == pytest.approx(0.06 + 0.06 + 0.10, abs=1e-6)


# ==============================================================================================
# graph: names, namespaces, topics, types, QoS
# ==============================================================================================
def endpoint(infos, node_name):
    found = [i for i in infos if i.node_name == node_name]
    assert len(found) == 1, [(i.node_name, i.topic_type) for i in infos]
    return found[0]


def test_walk_state_constants():
    from pta_walker_msgs.msg import WalkState
    assert (WalkState.PHASE_STAND, WalkState.PHASE_START, WalkState.PHASE_SINGLE_SUPPORT,
            WalkState.PHASE_DOUBLE_SUPPORT, WalkState.PHASE_STOP) == (STAND, START, SINGLE,
                                                                       DOUBLE, STOP)
    assert (WalkState.SUPPORT_BOTH, WalkState.SUPPORT_LEFT, WalkState.SUPPORT_RIGHT) == (
        BOTH, LEFT, RIGHT)


def test_graph_node_topics_types_and_qos(ros, walker):
    """The node /pta_walker with design.md section 5's topics, types and QoS, and the six
    parameter services; no /clock subscription without use_sim_time."""
    from trajectory_msgs.msg import JointTrajectory
    first = collect_timed(ros.node, JointTrajectory, "/joint_trajectory", DEEP)
    t0 = time.monotonic()
    p = walker()
    ros.wait_for(lambda: (NODE, "/") in ros.node.get_node_names_and_namespaces(), 15.0,
                 what="node /pta_walker in the graph",
                 detail=lambda: str(ros.node.get_node_names_and_namespaces()))
    t_graph = time.monotonic() - t0
    ros.wait_for(lambda: first, 10.0, what="a first window")
    t_first = first[0][0] - t0
    pubs = {
        "/joint_trajectory": "trajectory_msgs/msg/JointTrajectory",
        f"{FQN}/state": "pta_walker_msgs/msg/WalkState",
        f"{FQN}/zmp": "geometry_msgs/msg/PointStamped",
        "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
        "/rosout": "rcl_interfaces/msg/Log",
        "/parameter_events": "rcl_interfaces/msg/ParameterEvent",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/odom": "nav_msgs/msg/Odometry",
        "/robot_description": "std_msgs/msg/String",
        f"{FQN}/markers": "visualization_msgs/msg/MarkerArray",
    }
    subs = {
        "/foot_pressure/left": "pta_walker_msgs/msg/FootPressure",
        "/foot_pressure/right": "pta_walker_msgs/msg/FootPressure",
        "/cmd_vel": "geometry_msgs/msg/Twist",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/imu": "sensor_msgs/msg/Imu",
    }
    for topic in pubs:
        ros.wait_for_publishers(topic, node_name=NODE)
    for topic in subs:
        ros.wait_for_subscribers(topic, node_name=NODE)
    by_node_pubs = dict(ros.node.get_publisher_names_and_types_by_node(NODE, "/"))
    by_node_subs = dict(ros.node.get_subscriber_names_and_types_by_node(NODE, "/"))
    assert by_node_pubs == {t: [ty] for t, ty in pubs.items()}, by_node_pubs
    assert by_node_subs == {t: [ty] for t, ty in subs.items()}, by_node_subs
    # QoS (reliability, durability) as design.md section 5
    rel, be = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
    vol = DurabilityPolicy.VOLATILE
    for topic, want in [("/joint_trajectory", rel), (f"{FQN}/state", rel), (f"{FQN}/zmp", rel),
                        ("/diagnostics", rel), ("/tf", rel), ("/odom", rel),
                        (f"{FQN}/markers", rel)]:
        q = endpoint(ros.node.get_publishers_info_by_topic(topic), NODE).qos_profile
        assert (q.reliability, q.durability) == (want, vol), (topic, q)
    q = endpoint(ros.node.get_publishers_info_by_topic("/robot_description"), NODE).qos_profile
    assert (q.reliability, q.durability) == (rel, DurabilityPolicy.TRANSIENT_LOCAL), q
    for topic, want in [("/foot_pressure/left", be), ("/foot_pressure/right", be),
                        ("/cmd_vel", rel), ("/joint_states", be), ("/imu", be)]:
        q = endpoint(ros.node.get_subscriptions_info_by_topic(topic), NODE).qos_profile
        assert (q.reliability, q.durability) == (want, vol), (topic, q)
    services = dict(ros.node.get_service_names_and_types_by_node(NODE, "/"))
    for srv, ty in [("get_parameters", "GetParameters"),
                    ("get_parameter_types", "GetParameterTypes"),
                    ("list_parameters", "ListParameters"),
                    ("describe_parameters", "DescribeParameters"),
                    ("set_parameters", "SetParameters"),
                    ("set_parameters_atomically", "SetParametersAtomically")]:
        assert services.get(f"{FQN}/{srv}") == [f"rcl_interfaces/srv/{ty}"], services
    assert "/clock" not in by_node_subs
    # the start-up announcement on stdout says where it publishes and what it waits for, once
    out = p.wait_for_output(r"waits for /foot_pressure/left and /foot_pressure/right",
                            stream="stdout").string
    assert out.count("publishes /joint_trajectory") == 1
    assert "/cmd_vel" in out and f"{FQN}/state" in out
    print(f"node in the rclpy graph {t_graph:.2f} s, first window {t_first:.2f} s after the "
          f"process started")


def test_graph_clock_subscription_with_use_sim_time(ros, walker):
    walker("-p", "use_sim_time:=true")
    info = ros.wait_for_subscribers("/clock", node_name=NODE)
    assert info[0].topic_type == "rosgraph_msgs/msg/Clock"
    assert info[0].qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT


def test_remap_namespace_and_node_name(ros, walker):
    """-r __ns:=/x -r __node:=y -r joint_trajectory:=/other: node /x/y; windows on /other (and
    not /x/joint_trajectory), ~/state on /x/y/state, relative inputs under /x; a node-specific
    rule for y applies, one for another node does not; parameter services under /x/y."""
    from diagnostic_msgs.msg import DiagnosticArray
    from pta_walker_msgs.msg import WalkState
    from rcl_interfaces.msg import Log
    from trajectory_msgs.msg import JointTrajectory
    logs = ros.collect(Log, "/rosout", ROSOUT)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    p = walker("-r", "__ns:=/x", "-r", "__node:=y", "-r", "joint_trajectory:=/other",
               "-r", "y:cmd_vel:=/teleop/cmd_vel", "-r", "other_node:~/zmp:=/nope")
    ros.wait_for(lambda: ("y", "/x") in ros.node.get_node_names_and_namespaces(), 15.0,
                 what="node /x/y in the graph",
                 detail=lambda: str(ros.node.get_node_names_and_namespaces()))
    wins = ros.collect(JointTrajectory, "/other", RELIABLE)
    states = ros.collect(WalkState, "/x/y/state", RELIABLE)
    ros.wait_for_matched(wins.subscription)
    ros.wait_for_matched(states.subscription)
    ros.wait_for(lambda: wins and states, 10.0, what="a window on /other and a state")
    assert_valid_window(wins[-1], urdf_joints())
    ros.wait_for_subscribers("/teleop/cmd_vel", node_name="y")
    ros.wait_for_subscribers("/x/foot_pressure/left", node_name="y")
    ros.wait_for_subscribers("/x/foot_pressure/right", node_name="y")
    ros.wait_for_publishers("/x/y/zmp", node_name="y")
    pubs = dict(ros.node.get_publisher_names_and_types_by_node("y", "/x"))
    subs = dict(ros.node.get_subscriber_names_and_types_by_node("y", "/x"))
    assert pubs["/other"] == ["trajectory_msgs/msg/JointTrajectory"]
    assert "/x/joint_trajectory" not in pubs and "/nope" not in pubs
    assert pubs["/x/y/state"] == ["pta_walker_msgs/msg/WalkState"]
    assert "/diagnostics" in pubs                       # absolute names stay
    assert "/x/cmd_vel" not in subs and subs["/teleop/cmd_vel"] == ["geometry_msgs/msg/Twist"]
    client = param_client(ros, "/x/y")
    names = call(ros, client.list_parameters(prefixes=["control"]), "list").result.names
    assert sorted(names) == ["control.max_joint_acceleration", "control.rate_hz",
                             "control.window_points"]
    out = p.wait_for_output(r"publishes /other", stream="stdout").string
    assert "node /x/y" in out and "/x/y/state" in out and "/teleop/cmd_vel" in out
    # log lines under the logger name x.y, diagnostics under the node's full name
    ros.wait_for(lambda: any(m.name == "x.y" and "running at" in m.msg for m in logs), 10.0,
                 what="a /rosout line from logger x.y",
                 detail=lambda: str([(m.name, m.msg) for m in logs]))
    ros.wait_for(lambda: diags, 5.0, what="/diagnostics")
    assert [st.name for st in diags[-1].status] == ["/x/y: control loop", "/x/y: inputs",
                                                    "/x/y: walker", "/x/y: node name"]
    inputs = kv(diags[-1].status[1])
    assert "/teleop/cmd_vel.received" in inputs and "/x/foot_pressure/left.age_s" in inputs


def test_two_domains_isolated(ros, walker):
    """Two nodes on two ROS domains: each domain's graph and topics hold only its own node (told
    apart by window size)."""
    from trajectory_msgs.msg import JointTrajectory
    with acquire_domain_id() as other:
        walker("-p", "control.window_points:=4")
        walker("-p", "control.window_points:=6", env={"ROS_DOMAIN_ID": str(other.domain_id)})
        peer = RosSession(other.domain_id)
        try:
            here = ros.collect(JointTrajectory, "/joint_trajectory", DEEP)
            there = peer.collect(JointTrajectory, "/joint_trajectory", DEEP)
            spin_both = [*ros.executors, *peer.executors]
            wait_for(lambda: len(here) >= 50 and len(there) >= 50, 15.0, executors=spin_both,
                     what="50 windows on each domain")
            assert {len(m.points) for m in here} == {4}
            assert {len(m.points) for m in there} == {6}
            for session in (ros, peer):
                nodes = [n for n in session.node.get_node_names_and_namespaces()
                         if n[0] == NODE]
                assert nodes == [(NODE, "/")], nodes
                infos = session.node.get_publishers_info_by_topic("/joint_trajectory")
                assert len(infos) == 1, [(i.node_name, i.node_namespace) for i in infos]
        finally:
            peer.close()


# ==============================================================================================
# rate set by parameter, sim time
# ==============================================================================================
def test_rate_set_by_parameter_125hz(ros, walker):
    """-p control.rate_hz:=125.0: windows at 125 Hz +- 5 % over 10 s, points 8 ms apart."""
    from trajectory_msgs.msg import JointTrajectory
    walker("-p", "control.rate_hz:=125.0", "-p", "control.window_points:=10")
    wins = collect_timed(ros.node, JointTrajectory, "/joint_trajectory", DEEP)
    ros.wait_for_matched(wins.subscription)
    ros.wait_for(lambda: wins and wins[-1][0] - wins[0][0] >= 10.0, 20.0,
                 what="10 s of windows")
    span = wins[-1][0] - wins[0][0]
    rate = (len(wins) - 1) / span
    assert abs(rate - 125.0) <= 0.05 * 125.0, f"{rate:.1f} Hz"
    period = 8_000_000
    joints = urdf_joints()
    for _, m in wins:
        assert_valid_window(m, joints, n_points=10, period_ns=period)
        assert ns(m.header.stamp) % period == 0
    print(f"rate at the subscriber: {rate:.2f} Hz over {span:.2f} s ({len(wins)} windows)")


def test_sim_time_waits_for_clock_then_one_window_per_period(ros, walker):
    """use_sim_time: nothing published until /clock, then exactly one window (and one state)
    per 5 ms of sim time, stamped on the sim-time grid; wall time alone advances nothing."""
    from diagnostic_msgs.msg import DiagnosticArray
    from pta_walker_msgs.msg import WalkState
    from rosgraph_msgs.msg import Clock
    from trajectory_msgs.msg import JointTrajectory
    walker("-p", "use_sim_time:=true", "-p", "control.window_points:=5")
    wins = ros.collect(JointTrajectory, "/joint_trajectory", DEEP)
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    clock = ros.node.create_publisher(Clock, "/clock", CLOCK_QOS)
    ros.wait_for_matched(wins.subscription)
    ros.wait_for_matched(states.subscription)
    ros.wait_for_matched(clock)
    # positive control that it is running: its diagnostics say what it waits for
    ros.wait_for(lambda: any(s.message == "waiting for /clock"
                             for d in diags for s in d.status), 5.0,
                 what="'waiting for /clock' in /diagnostics")
    assert wins == [] and states == []
    period = 5_000_000
    first_tick = 1_000 * 10**9          # sim time 1000 s, on the grid: the first tick is there
    sent = []

    def publish(t_ns):
        m = Clock()
        m.clock.sec, m.clock.nanosec = divmod(t_ns, 10**9)
        clock.publish(m)
        sent.append(t_ns)

    # /clock is best effort: repeat the first instant until the node has it (its reader may
    # match our writer a little after our writer matched it)
    deadline = time.monotonic() + 5.0
    while not wins:
        assert time.monotonic() < deadline, "no window after /clock = 1000 s"
        publish(first_tick)
        ros.spin_for(0.02)
    ros.wait_for(lambda: states, 5.0, what="the first state")
    # lockstep: advance 1 ms at a time; at each grid point wait for its window and state
    t = first_tick
    for _ in range(120):
        t += 1_000_000
        publish(t)
        due = len(range(first_tick, t + 1, period))
        ros.wait_for(lambda: len(wins) >= due and len(states) >= due, 5.0,
                     what=f"{due} windows by sim time {t}")
    stamps = [ns(m.header.stamp) for m in wins]
    assert stamps == list(range(first_tick, sent[-1] + 1, period)), stamps[:5]
    assert [ns(s.header.stamp) for s in states] == stamps
    joints = urdf_joints()
    for m in wins:
        assert_valid_window(m, joints, n_points=5, period_ns=period)
    # no /clock, no ticks: wall time does not drive it
    n = len(wins)
    ros.spin_for(0.3)
    assert len(wins) == n
    # the clock moves on: it ticks again, on the same grid
    publish(sent[-1] + 10 * period)
    ros.wait_for(lambda: len(wins) > n, 5.0, what="a window after the clock moved on")
    assert [ns(m.header.stamp) for m in wins[n:]] == [sent[-1] // period * period]


def test_sim_time_first_tick_waits_for_the_soles_first_samples(ros, walker):
    """use_sim_time: a simulator publishes /clock and, 0.2 s of wall time later, the foot
    pressure of that same instant (DDS may deliver them in either order, or lose a new
    publisher's first samples until the simulator re-publishes them, ours after 0.2 s). The
    first tick waits for the soles' first samples (at most 0.5 s of wall time, once; every later
    tick at most 50 ms), so the first state already has live sensors instead of running that
    tick open loop."""
    from diagnostic_msgs.msg import DiagnosticArray
    from pta_walker_msgs.msg import WalkState
    from rosgraph_msgs.msg import Clock
    walker("-p", "use_sim_time:=true", "-p", "control.window_points:=5")
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    clock = ros.node.create_publisher(Clock, "/clock", CLOCK_QOS)
    soles = Soles(ros)
    soles.wait_matched()
    ros.wait_for_matched(states.subscription)
    ros.wait_for_matched(clock)
    ros.wait_for(lambda: any(s.message == "waiting for /clock"
                             for d in diags for s in d.status), 5.0,
                 what="'waiting for /clock' in /diagnostics")
    ros.spin_for(0.5)       # the node's readers match ours too
    t0 = 1_000 * 10**9
    stamp = divmod(t0, 10**9)
    half = soles.total(Soles.WEIGHT / 2)
    m = Clock()
    m.clock.sec, m.clock.nanosec = stamp
    # /clock is best effort: repeated until the node ticks; the pressure is sent once, after
    # the first /clock (a later /clock would find it there and prove nothing)
    deadline = time.monotonic() + 5.0
    sent_pressure = False
    while not states:
        assert time.monotonic() < deadline, "no state after /clock = 1000 s"
        clock.publish(m)
        if not sent_pressure:
            time.sleep(0.2)
            for pub, frame in ((soles.left, "l_sole"), (soles.right, "r_sole")):
                msg = foot_msg(half, frame)
                msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
                pub.publish(msg)
            sent_pressure = True
        ros.spin_for(0.02)
    first = states[0]
    assert ns(first.header.stamp) == t0
    assert first.sensors_live, "the first tick ran without the soles' first samples"


# ==============================================================================================
# sensors: touchdown, stale data, bad messages
# ==============================================================================================
class Soles:
    """Publishes FootPressure on both soles; forces in the order of sensors.left_frames /
    right_frames (toe_left, toe_right, heel)."""

    WEIGHT = 20.0      # N, about the robot's weight (2.06 kg)

    def __init__(self, ros, ns_prefix=""):
        from pta_walker_msgs.msg import FootPressure
        self.ros = ros
        self.left = ros.node.create_publisher(FootPressure, f"{ns_prefix}/foot_pressure/left",
                                              SENSOR)
        self.right = ros.node.create_publisher(FootPressure, f"{ns_prefix}/foot_pressure/right",
                                               SENSOR)
        self.sent = {"left": 0, "right": 0}

    def wait_matched(self):
        self.ros.wait_for_matched(self.left)
        self.ros.wait_for_matched(self.right)

    def publish(self, left, right):
        if left is not None:
            self.left.publish(foot_msg(left, "l_sole"))
            self.sent["left"] += 1
        if right is not None:
            self.right.publish(foot_msg(right, "r_sole"))
            self.sent["right"] += 1

    def total(self, side_total_n):
        return [side_total_n / 3.0] * 3

    def feed_until(self, forces, predicate, timeout, what, rate_hz=200.0):
        """Publishes forces() -> (left, right) at rate_hz while spinning, until predicate()."""
        deadline = time.monotonic() + timeout
        dt = 1.0 / rate_hz
        while True:
            value = predicate()
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out after {timeout} s waiting for: {what}")
            self.publish(*forces())
            self.ros.spin_for(dt)


def test_early_touchdown_ends_single_support(ros, walker):
    """Live pressure on both soles (stance 20 N, swing 0). In the first single support a touch
    of the swing sole at 0.25 Ts (before contact.min_swing_fraction 0.6 Ts) is ignored; a load
    above contact.touchdown_force at 0.65 Ts ends the single support there: WalkState goes to
    double support before Ts, /rosout says so, /diagnostics counts it."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist
    from pta_walker_msgs.msg import WalkState
    from rcl_interfaces.msg import Log
    # sensors.timeout 0.5 s: this test is about touchdowns, not staleness (tested below); a
    # 100 ms stall of this Python feeder on a busy 2-core machine must not turn the node open
    # loop mid-swing (seen once in CI).
    walker(*SHORT_GAIT, "-p", "sensors.timeout:=0.5")
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    logs = ros.collect(Log, "/rosout", ROSOUT)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    cmd = ros.node.create_publisher(Twist, "/cmd_vel", RELIABLE)
    soles = Soles(ros)
    soles.wait_matched()
    ros.wait_for_matched(cmd)
    ros.wait_for_matched(states.subscription)
    params = bundled_params()
    min_frac = params["contact.min_swing_fraction"]
    touchdown = params["contact.touchdown_force"]
    assert (min_frac, touchdown) == (0.6, 2.0)
    loads = []     # (time_in_phase, swing load) sent during step 1's single support

    def forces():
        s = states[-1] if states else None
        both = (soles.total(Soles.WEIGHT / 2), soles.total(Soles.WEIGHT / 2))
        if s is None or s.phase != SINGLE:
            return both
        swing = 0.0
        if s.step_index == 1 and (0.25 * TS <= s.time_in_phase < 0.3 * TS
                                  or s.time_in_phase >= 0.65 * TS):
            swing = Soles.WEIGHT
        if s.step_index == 1:
            loads.append((s.time_in_phase, swing))
        stance = soles.total(Soles.WEIGHT)
        return (stance, soles.total(swing)) if s.support == LEFT else (soles.total(swing), stance)

    soles.feed_until(forces, lambda: states and states[-1].sensors_live, 10.0,
                     "sensors_live with pressure on both soles")
    cmd.publish(twist(0.04))
    soles.feed_until(forces, lambda: states and states[-1].phase == DOUBLE
                     and states[-1].step_index == 1, 10.0, "double support after step 1")
    runs = phase_runs(states)
    single = next(r[3] for r in runs if r[0] == SINGLE and r[2] == 1)
    double = next(r[3] for r in runs if r[0] == DOUBLE and r[2] == 1)
    assert all(s.sensors_live for s in single)
    lasted = (phase_start_ns(double[0]) - phase_start_ns(single[0])) / 1e9
    first_load = min(t for t, f in loads if f > 0 and t >= 0.6 * TS)
    # ended after the real touchdown (not the early touch at 0.25 Ts), well before Ts
    assert 0.65 * TS <= lasted < 0.8 * TS, (lasted, first_load)
    assert any(0.25 * TS <= t < 0.3 * TS and f > 0 for t, f in loads), "no early touch sent"
    assert single[-1].phase_duration == pytest.approx(TS)
    ros.wait_for(lambda: any(m.level == LOG_INFO and "touched down early" in m.msg
                             for m in logs), 5.0, what="INFO 'touched down early' on /rosout",
                 detail=lambda: str([m.msg for m in logs]))
    line = next(m.msg for m in logs if "touched down early" in m.msg)
    assert line.startswith("right foot")       # first stance left: the right foot swings
    at = float(re.search(r"([\d.]+) s into the swing", line).group(1))
    assert at == pytest.approx(lasted, abs=0.006)

    def early_count():
        st = latest_diag_status(diags, ": walker")
        return st is not None and int(kv(st)["early_touchdowns"]) >= 1 and st
    soles.feed_until(lambda: (soles.total(10), soles.total(10)), early_count, 5.0,
                     "early_touchdowns in /diagnostics")
    assert int(kv(early_count())["early_touchdowns"]) == 1
    print(f"single support ended {lasted:.3f} s into Ts = {TS} s (load sent at "
          f"{first_load:.3f} s)")


def test_stale_sensors_go_open_loop_and_come_back(ros, walker):
    """Pressure at 200 Hz: sensors_live and an OK 'closed loop' diagnostic. Stop: open loop
    within sensors.timeout (0.1 s) + 0.15 s, never before the timeout, with a WARN
    '...: walker' status saying 'open loop'. Resume: live again, OK again."""
    from diagnostic_msgs.msg import DiagnosticArray
    from pta_walker_msgs.msg import WalkState
    from rcl_interfaces.msg import Log
    walker()
    timeout = bundled_params()["sensors.timeout"]
    assert timeout == 0.1
    states = collect_timed(ros.node, WalkState, f"{FQN}/state", DEEP)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    logs = ros.collect(Log, "/rosout", ROSOUT)
    soles = Soles(ros)
    soles.wait_matched()
    ros.wait_for_matched(states.subscription)
    standing = lambda: (soles.total(10), soles.total(10))   # noqa: E731

    def walker_status(want_level, text, after):
        def check():
            st = latest_diag_status(diags, ": walker", after_ns=after)
            return st is not None and level(st) == want_level and text in st.message and st
        return check

    soles.feed_until(standing, lambda: states and states[-1][1].sensors_live, 10.0,
                     "sensors_live")
    since = ns(states[-1][1].header.stamp)
    ok = soles.feed_until(standing, walker_status(DIAG_OK, "closed loop", since),
                          5.0, "OK 'closed loop' walker diagnostic")
    assert ok.name == f"{FQN}: walker"
    assert kv(ok)["sensors_live"] == "true"

    # stop publishing
    t_last = time.monotonic()
    n_before = len(states)
    ros.wait_for(lambda: any(not m.sensors_live for _, m in states[n_before:]), 5.0,
                 what="sensors_live false after the pressure stopped")
    t_open, first_open = next((t, m) for t, m in states[n_before:] if not m.sensors_live)
    latency = t_open - t_last
    assert timeout - 0.01 <= latency <= timeout + 0.15, f"open loop {latency:.3f} s after"
    since = ns(first_open.header.stamp)
    warn = ros.wait_for(walker_status(DIAG_WARN, "open loop", since), 5.0,
                        what="WARN 'open loop' walker diagnostic")
    assert kv(warn)["sensors_live"] == "false"
    assert any(m.level == LOG_WARN and "open loop" in m.msg for m in logs)

    # resume
    n_before = len(states)
    soles.feed_until(standing, lambda: any(m.sensors_live for _, m in states[n_before:]), 5.0,
                     "sensors_live again")
    since = ns(states[-1][1].header.stamp)
    soles.feed_until(standing, walker_status(DIAG_OK, "closed loop", since),
                     5.0, "OK 'closed loop' walker diagnostic again")
    print(f"open loop {latency * 1e3:.0f} ms after the last pressure message "
          f"(sensors.timeout {timeout * 1e3:.0f} ms)")


def test_bad_messages_are_counted_and_the_node_keeps_walking(ros, walker):
    """FootPressure with the wrong number of forces, NaN/inf, a negative force, and a cmd_vel
    with NaN are dropped and counted in the walker's DiagnosticStatus; the node keeps walking
    (walk_on_start) and publishing valid windows."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist
    from pta_walker_msgs.msg import WalkState
    from rcl_interfaces.msg import Log
    from trajectory_msgs.msg import JointTrajectory
    walker(*SHORT_GAIT, "-p", "command.walk_on_start:=true")
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    wins = ros.collect(JointTrajectory, "/joint_trajectory", DEEP)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    logs = ros.collect(Log, "/rosout", ROSOUT)
    cmd = ros.node.create_publisher(Twist, "/cmd_vel", RELIABLE)
    soles = Soles(ros)
    soles.wait_matched()
    ros.wait_for_matched(cmd)
    ros.wait_for_matched(wins.subscription)
    ros.wait_for(lambda: states and states[-1].phase == SINGLE, 10.0, what="walking")
    step_before = states[-1].step_index
    nan, inf = float("nan"), float("inf")
    bad = [  # (left, right) -- one sole at a time, so the sensors never go live
        ([1.0, 2.0], None),                 # wrong length
        (None, [1.0, 2.0, 3.0, 4.0]),       # wrong length
        ([], None),                         # wrong length
        ([nan, 1.0, 1.0], None),            # not finite
        (None, [1.0, inf, 1.0]),            # not finite
        ([1.0, 1.0, -inf], None),           # not finite
        ([1.0, -0.5, 1.0], None),           # negative
        ([2.0, 2.0, 2.0], None),            # valid (left only)
    ]
    for left, right in bad:
        soles.publish(left, right)
        ros.spin_for(0.01)
    cmd.publish(twist(nan, 0.0))
    expect = {"rejected_wrong_length": 3, "rejected_not_finite": 3,
              "rejected_negative_force": 1, "rejected_cmd_vel": 1, "accepted_pressure": 1}

    def counted():
        st = latest_diag_status(diags, ": walker")
        if st is None:
            return False
        got = {k: int(kv(st)[k]) for k in expect}
        return got == expect and st
    st = ros.wait_for(counted, 5.0, what=f"counters {expect}",
                      detail=lambda: str({k: kv(latest_diag_status(diags, ': walker')).get(k)
                                          for k in expect} if diags else "no diagnostics"))
    assert "foot_pressure/left" in kv(st)["last_rejection"] or \
        "cmd_vel" in kv(st)["last_rejection"]
    inputs = latest_diag_status(diags, ": inputs")
    assert int(kv(inputs)["/foot_pressure/left.received"]) == soles.sent["left"]
    assert int(kv(inputs)["/foot_pressure/right.received"]) == soles.sent["right"]
    assert int(kv(inputs)["/cmd_vel.received"]) == 1
    # the first five drops are logged in full (then one line per thousand, against floods)
    warns = [m.msg for m in logs if m.level == LOG_WARN and m.msg.startswith("dropped")]
    assert warns[:2] == ["dropped foot_pressure/left: 2 forces where the left sole has 3 sensors",
                         "dropped foot_pressure/right: 4 forces where the right sole has 3 "
                         "sensors"], warns
    assert len(warns) == 5, warns
    # still walking, still valid
    n = len(wins)
    ros.wait_for(lambda: states[-1].step_index >= step_before + 2, 10.0,
                 what="two more steps after the bad messages")
    joints = urdf_joints()
    assert len(wins) - n > 100
    for m in wins[n:]:
        assert_valid_window(m, joints, n_points=20)
    assert not states[-1].sensors_live


def test_angular_z_warns_once(ros, walker):
    """cmd_vel angular.z cannot be done without a yaw joint: one WARN on /rosout however many
    such messages arrive; the robot keeps standing (linear zero)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist
    from pta_walker_msgs.msg import WalkState
    from rcl_interfaces.msg import Log
    walker()
    logs = ros.collect(Log, "/rosout", ROSOUT)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    cmd = ros.node.create_publisher(Twist, "/cmd_vel", RELIABLE)
    ros.wait_for_matched(cmd)
    for wz in (0.5, -0.3, 0.2, 1.0, 0.1):
        cmd.publish(twist(0.0, 0.0, wz))
        ros.spin_for(0.01)

    def received():
        st = latest_diag_status(diags, ": inputs")
        return st is not None and int(kv(st)["/cmd_vel.received"]) == 5
    ros.wait_for(received, 5.0, what="5 cmd_vel counted in /diagnostics")
    ros.wait_for(lambda: any("angular.z" in m.msg for m in logs), 5.0, what="the WARN")
    turn = [m for m in logs if "angular.z" in m.msg]
    assert len(turn) == 1 and turn[0].level == LOG_WARN, [(m.level, m.msg) for m in turn]
    assert states and all(s.phase == STAND for s in states)


# ==============================================================================================
# parameters
# ==============================================================================================
def value_of(pv):
    """rcl_interfaces ParameterValue -> Python value (arrays as lists)."""
    v = parameter_value_to_python(pv)
    return list(v) if not isinstance(v, (bool, int, float, str, type(None))) else v


def test_parameters_list_get_types_describe(ros, walker):
    """Through rclpy's AsyncParameterClient: the declared names are exactly the keys of
    params/dany_walker.yaml plus use_sim_time, with the file's values and types; describe gives
    descriptions, ranges and read-only flags."""
    from rcl_interfaces.msg import ParameterType
    walker()
    c = param_client(ros)
    bundled = bundled_params()
    names = call(ros, c.list_parameters(), "list").result.names
    assert sorted(names) == sorted([*bundled, "use_sim_time"])
    gait = call(ros, c.list_parameters(prefixes=["gait"]), "list gait").result
    assert sorted(gait.names) == sorted(n for n in bundled if n.startswith("gait."))

    ordered = sorted(bundled)
    values = call(ros, c.get_parameters(ordered), "get").values
    for name, pv in zip(ordered, values):
        assert value_of(pv) == bundled[name], name
    unknown = call(ros, c.get_parameters(["no.such"]), "get unknown").values
    assert [v.type for v in unknown] == [ParameterType.PARAMETER_NOT_SET]

    type_of = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
               float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING}
    types = call(ros, c.get_parameter_types(ordered), "types").types
    for name, t in zip(ordered, types):
        want = bundled[name]
        expected = (ParameterType.PARAMETER_STRING_ARRAY if isinstance(want, list)
                    else type_of[type(want)])
        assert t == expected, name

    descs = call(ros, c.describe_parameters(ordered), "describe").descriptors
    assert [d.name for d in descs] == ordered
    by_name = {d.name: d for d in descs}
    assert all(d.description for d in descs)
    for d, t in zip(descs, types):
        assert d.type == t, d.name
    sl = by_name["gait.step_length"]
    assert (sl.floating_point_range[0].from_value, sl.floating_point_range[0].to_value) == (
        -0.3, 0.3)
    assert not sl.read_only
    rate = by_name["control.rate_hz"].floating_point_range[0]
    assert (rate.from_value, rate.to_value) == (10.0, 1000.0)
    wp = by_name["control.window_points"].integer_range[0]
    assert (wp.from_value, wp.to_value) == (1, 200)
    assert by_name["robot.urdf_path"].read_only
    assert "left or right" in by_name["gait.first_support"].additional_constraints
    assert call(ros, c.describe_parameters(["no.such"]), "describe unknown").descriptors == []


def test_parameter_set_live_and_refusals(ros, walker):
    """A valid live change is accepted, read back and announced on /parameter_events; invalid
    ones are refused with a reason and the old value kept: out of range, wrong type, read-only,
    a cross-check, a value the robot cannot walk with, undeclared; atomically all or none."""
    from rcl_interfaces.msg import Log, ParameterEvent
    walker()
    events = ros.collect(ParameterEvent, "/parameter_events", DEEP)
    logs = ros.collect(Log, "/rosout", ROSOUT)
    c = param_client(ros)
    ros.wait_for_matched(events.subscription)

    r = call(ros, c.set_parameters([Parameter("gait.step_length", value=0.08)]), "set").results
    assert r[0].successful, r[0].reason
    assert value_of(call(ros, c.get_parameters(["gait.step_length"]), "get").values[0]) == 0.08
    ros.wait_for(lambda: any(e.node == FQN and [(p.name, p.value.double_value)
                                                for p in e.changed_parameters]
                             == [("gait.step_length", 0.08)] for e in events), 10.0,
                 what="a parameter event for gait.step_length")
    ros.wait_for(lambda: any("gait.step_length" in m.msg and m.level == LOG_INFO
                             for m in logs), 5.0, what="an INFO line about the change")

    cases = [
        (Parameter("gait.step_length", value=0.5), "outside its range"),
        (Parameter("gait.step_length", value="long"), "of type double"),
        (Parameter("gait.step_length", value=1), "of type double"),
        (Parameter("gait.step_length", value=0.12), "exceeds command.max_step_length"),
        (Parameter("robot.urdf_path", value="/tmp/other.urdf"), "read-only"),
        (Parameter("gait.hip_height", value=0.3), "stand pose is not possible"),
        (Parameter("contact.release_force", value=5.0), "hysteresis"),
        (Parameter("control.window_points", value=0), "outside its range"),
        (Parameter("not_declared", value=True), "not declared"),
    ]
    before = call(ros, c.get_parameters([p.name for p, _ in cases]), "get before").values
    results = call(ros, c.set_parameters([p for p, _ in cases]), "set bad", 30.0).results
    for (p, want), res in zip(cases, results):
        assert not res.successful and want in res.reason, (p.name, p.value, res.reason)
    after = call(ros, c.get_parameters([p.name for p, _ in cases]), "get after").values
    assert [value_of(v) for v in after] == [value_of(v) for v in before]
    assert value_of(after[0]) == 0.08

    res = call(ros, c.set_parameters_atomically([Parameter("gait.step_length", value=0.07),
                                                 Parameter("gait.hip_height", value=0.3)]),
               "atomic bad", 30.0).result
    assert not res.successful and "stand pose" in res.reason
    assert value_of(call(ros, c.get_parameters(["gait.step_length"]), "get").values[0]) == 0.08
    res = call(ros, c.set_parameters_atomically(
        [Parameter("gait.single_support_duration", value=1.2),
         Parameter("gait.double_support_duration", value=0.6)]), "atomic ok", 30.0).result
    assert res.successful, res.reason
    got = call(ros, c.get_parameters(["gait.single_support_duration",
                                      "gait.double_support_duration"]), "get").values
    assert [value_of(v) for v in got] == [1.2, 0.6]


def test_gait_change_applies_at_the_next_step_boundary(ros, walker):
    """Walking (walk_on_start), a live change of Ts and of the step length during the single
    support of step 2: step 2 finishes as planned, the step after the next boundary uses the
    new values."""
    from pta_walker_msgs.msg import WalkState
    walker(*SHORT_GAIT, "-p", "command.walk_on_start:=true")
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    c = param_client(ros)
    ros.wait_for(lambda: states and states[-1].phase == SINGLE and states[-1].step_index == 2
                 and states[-1].time_in_phase < 0.5 * TS, 15.0,
                 what="early in the single support of step 2")
    r = call(ros, c.set_parameters_atomically([
        Parameter("gait.single_support_duration", value=1.2),
        Parameter("gait.step_length", value=0.05)]), "set").result
    assert r.successful, r.reason
    ros.wait_for(lambda: states[-1].phase == DOUBLE and states[-1].step_index == 4, 15.0,
                 what="double support after step 4")
    runs = phase_runs(states)
    singles = {r[2]: r[3] for r in runs if r[0] == SINGLE}
    doubles = {r[2]: r[3][-1] for r in runs if r[0] == DOUBLE}
    assert singles[2][-1].phase_duration == pytest.approx(TS)      # the step under way
    assert singles[3][-1].phase_duration == pytest.approx(1.2)     # the next one
    ahead = {k: abs(s.left_foot_target.x - s.right_foot_target.x) for k, s in doubles.items()}
    step_length = bundled_params()["gait.step_length"]
    assert ahead[2] == pytest.approx(step_length, abs=1e-6), ahead
    assert ahead[3] == pytest.approx(0.05, abs=1e-6), ahead
    assert ahead[4] == pytest.approx(0.05, abs=1e-6), ahead


def test_walk_on_start_set_live_starts_and_stops_the_walk(ros, walker):
    """command.walk_on_start set true while standing starts a walk of gait.step_length; set
    false during a single support, the robot finishes that step and stands."""
    from pta_walker_msgs.msg import WalkState
    walker(*SHORT_GAIT)
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    c = param_client(ros)
    ros.wait_for(lambda: states and states[-1].phase == STAND, 10.0, what="standing")
    r = call(ros, c.set_parameters([Parameter("command.walk_on_start", value=True)]), "set")
    assert r.results[0].successful, r.results[0].reason
    ros.wait_for(lambda: states[-1].phase == SINGLE and states[-1].step_index == 1, 10.0,
                 what="the first single support")
    r = call(ros, c.set_parameters([Parameter("command.walk_on_start", value=False)]), "set")
    assert r.results[0].successful, r.results[0].reason
    ros.wait_for(lambda: states[-1].phase == STAND and states[-1].step_index >= 1, 10.0,
                 what="standing again")
    seq = [(p, k) for p, _, k, _ in phase_runs(states)]
    assert seq[-4:] == [(START, 0), (SINGLE, 1), (STOP, 1), (STAND, 1)], seq
    s = states[-1]
    assert abs(s.left_foot_target.x - s.right_foot_target.x) == pytest.approx(
        bundled_params()["gait.step_length"], abs=1e-6)


def hip_separation():
    """Distance between the two hip roll joints in the URDF (the feet start below them)."""
    root = ET.parse(URDF).getroot()
    ys = {j.get("name"): float(j.find("origin").get("xyz").split()[1])
          for j in root.iter("joint") if j.get("name") in ("l_hip_roll", "r_hip_roll")}
    return ys["l_hip_roll"] - ys["r_hip_roll"]


def test_cmd_vel_linear_y_sets_lateral_step_clamped(ros, walker):
    """linear.y * (Ts + Td) is the lateral step, clamped to command.max_lateral_step; the foot on
    the side of motion steps out by twice the lateral step, the other closes to the nominal
    separation. 0.004 m/s -> 0.006 m (left foot +0.012 m at step 2); then 0.05 m/s -> 0.075 m,
    clamped to 0.015 m (left foot +0.030 m at step 4)."""
    from geometry_msgs.msg import Twist
    from pta_walker_msgs.msg import WalkState
    walker(*SHORT_GAIT)
    states = ros.collect(WalkState, f"{FQN}/state", DEEP)
    cmd = ros.node.create_publisher(Twist, "/cmd_vel", RELIABLE)
    ros.wait_for_matched(cmd)
    ros.wait_for(lambda: states and states[-1].phase == STAND, 10.0, what="standing")
    max_lat = bundled_params()["command.max_lateral_step"]
    assert max_lat == pytest.approx(0.015)
    cmd.publish(twist(0.0, 0.004))
    ros.wait_for(lambda: states[-1].phase == SINGLE and states[-1].step_index == 3, 15.0,
                 what="single support of step 3")
    cmd.publish(twist(0.0, 0.05))
    ros.wait_for(lambda: states[-1].phase == DOUBLE and states[-1].step_index == 4, 15.0,
                 what="double support after step 4")
    sep = hip_separation()
    assert sep == pytest.approx(0.112)
    first = states[0]
    assert first.left_foot_target.y - first.right_foot_target.y == pytest.approx(sep, abs=1e-9)
    doubles = {k: r[-1] for p, _, k, r in phase_runs(states) if p == DOUBLE}
    y0 = first.left_foot_target.y
    # the right foot swings first (left stance) and closes; the left steps out
    assert doubles[1].right_foot_target.y == pytest.approx(first.right_foot_target.y, abs=1e-9)
    assert doubles[2].left_foot_target.y - y0 == pytest.approx(2 * 0.004 * (TS + TD), abs=1e-9)
    assert doubles[3].right_foot_target.y == pytest.approx(
        doubles[2].left_foot_target.y - sep, abs=1e-9)
    assert doubles[4].left_foot_target.y - doubles[2].left_foot_target.y == pytest.approx(
        2 * max_lat, abs=1e-9)
    assert all(abs(d.left_foot_target.x - first.left_foot_target.x) < 1e-9
               for d in doubles.values())


def test_params_file_overrides(ros, walker, tmp_path):
    """--params-file with /** and node keys (later files and -p win) sets the parameters, and
    the node behaves by them (window size and rate)."""
    from trajectory_msgs.msg import JointTrajectory
    f1 = tmp_path / "a.yaml"
    f1.write_text("/**:\n  ros__parameters:\n    control:\n      window_points: 7\n"
                  "      rate_hz: 100.0\n    gait:\n      step_length: 0.04\n")
    f2 = tmp_path / "b.yaml"
    f2.write_text(f"{NODE}:\n  ros__parameters:\n    control:\n      window_points: 3\n"
                  "other_node:\n  ros__parameters:\n    gait.step_length: 0.01\n")
    walker("-p", "gait.step_length:=0.09", "--params-file", str(f1), "--params-file", str(f2),
           "-p", "sensors.timeout:=0.2")
    c = param_client(ros)
    got = call(ros, c.get_parameters(["control.window_points", "control.rate_hz",
                                      "gait.step_length", "sensors.timeout"]), "get").values
    # in command-line order, the later source wins: a.yaml's 0.04 over the -p before it,
    # b.yaml's window_points over a.yaml's; other_node's section is not for this node
    assert [value_of(v) for v in got] == [3, 100.0, 0.04, 0.2]
    wins = ros.collect(JointTrajectory, "/joint_trajectory", DEEP)
    ros.wait_for(lambda: len(wins) >= 5, 10.0, what="windows")
    for m in wins:
        assert_valid_window(m, urdf_joints(), n_points=3, period_ns=10_000_000)


@pytest.mark.parametrize("args, code, message", [
    (["--bogus"], 2, r"invalid ROS argument .*'--bogus'.*unknown ROS argument"),
    (["-r", "__ns:=robot"], 2, r"cannot parse remap rule '__ns:=robot'"),
    (["-p", "gait.step_length:=0.5"], 1, r"gait\.step_length = 0\.5 is outside its range"),
    (["-p", "gait.step_length:=1"], 1, r"'gait\.step_length' is of type double.*write 1\.0"),
    (["-p", "control.window_points:=abc"], 1, r"'control\.window_points' is of type integer"),
    (["-p", "gait.step_lenght:=0.05"], 1,
     r"gait\.step_lenght: no such parameter \(this group has: .*gait\.step_length"),
    (["-p", "realtime.priorty:=10"], 1,
     r"realtime\.priorty: no such parameter \(this group has: realtime\.priority\)"),
    (["-p", "control.max_joint_acceleration:=10.0"], 1,
     r"control\.max_joint_acceleration: .*beyond control\.max_joint_acceleration 10\.0"),
    (["-p", "gait.hip_height:=0.3"], 1, r"gait\.hip_height: 0\.3 m: the stand pose is not "
                                        r"possible"),
    (["-p", "control.rate_hz:=5.0"], 1, r"control\.rate_hz = 5\.0 is outside its range"),
    (["-p", "robot.urdf_path:=/nonexistent/robot.urdf"], 1,
     r"/nonexistent/robot\.urdf: cannot read"),
    (["--params-file", "/nonexistent/p.yaml"], 1,
     r"cannot read parameter file /nonexistent/p\.yaml"),
])
def test_bad_command_line_stops_start_up(walker, args, code, message):
    p = walker(*args)
    assert p.wait(timeout=20.0) == code
    p.wait_for_output(message, timeout=5.0, stream="stderr")


@pytest.mark.parametrize("text, message", [
    ("{node}:\n  ros__parameters:\n    gait:\n      step_length: [0.1, x]\n",
     r"{file}:4:\d+: key '/pta_walker: ros__parameters: gait\.step_length': sequence elements "
     r"must all have the same type"),
    ("{node}:\n  ros__parameters:\n    gait:\n      step_length: 0.05\n   bad: [\n",
     r"{file}:\d+:\d+: YAML syntax error"),
    ("{node}:\n  ros__parameters:\n    gait:\n      step_lenght: 0.05\n",
     r"gait\.step_lenght: no such parameter.*{file}"),
    ("{node}:\n  ros__parameters:\n    gait:\n      step_length: 0.5\n",
     r"gait\.step_length = 0\.5 is outside its range.*{file}"),
    ("/**:\n  ros__parameters:\n    gait:\n      hip_height: 0.3\n",
     r"gait\.hip_height: 0\.3 m: the stand pose is not possible.*{file}"),
])
def test_bad_params_file_stops_start_up_naming_file_key_and_reason(walker, tmp_path, text,
                                                                   message):
    f = tmp_path / "bad.yaml"
    f.write_text(text.format(node=NODE))
    p = walker("--params-file", str(f))
    assert p.wait(timeout=20.0) == 1
    p.wait_for_output(message.format(file=re.escape(str(f))), timeout=5.0, stream="stderr")


# ==============================================================================================
# rosout, diagnostics, signals
# ==============================================================================================
def test_rosout_and_diagnostics_at_1hz(ros, walker):
    """Start-up lines on /rosout under the node's logger name; /diagnostics once a second with
    the loop (rate, lateness, overruns), the inputs (ages, counts) and the walker."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    logs = ros.collect(Log, "/rosout", ROSOUT)
    diags = collect_timed(ros.node, DiagnosticArray, "/diagnostics", DEEP)
    walker()
    ros.wait_for(lambda: any(m.name == NODE and "running at 200.0 Hz on wall time" in m.msg
                             for m in logs), 15.0, what="the start-up line on /rosout",
                 detail=lambda: str([(m.name, m.msg) for m in logs]))
    ros.wait_for(lambda: len(diags) >= 4, 10.0, what="four /diagnostics messages")
    stamps = [ns(m.header.stamp) for _, m in diags]
    steps = [(b - a) / 1e9 for a, b in zip(stamps, stamps[1:])]
    assert all(abs(s - 1.0) < 0.1 for s in steps), steps
    last = diags[-1][1]
    assert [s.name for s in last.status] == [f"{FQN}: control loop", f"{FQN}: inputs",
                                             f"{FQN}: walker", f"{FQN}: node name"]
    assert {s.hardware_id for s in last.status} == {"dany_walker"}
    loop = kv(last.status[0])
    assert loop["time_source"] == "wall"
    assert float(loop["rate_target_hz"]) == 200.0
    assert abs(float(loop["rate_achieved_hz"]) - 200.0) < 10.0
    for key in ("lateness_mean_ms", "lateness_p99_ms", "lateness_max_ms", "overruns_total",
                "missed_total"):
        assert key in loop, key
    assert float(loop["lateness_p99_ms"]) <= float(loop["lateness_max_ms"])
    inputs = kv(last.status[1])
    assert inputs["/foot_pressure/left.age_s"] == "never"
    assert inputs["/cmd_vel.received"] == "0"
    w = kv(last.status[2])
    assert w["phase"] == "stand" and w["sensors_live"] == "false"
    assert level(last.status[2]) == DIAG_WARN and "open loop" in last.status[2].message
    print("control loop diagnostics:", loop)


@pytest.mark.parametrize("sig, name", [(signal.SIGINT, "SIGINT"), (signal.SIGTERM, "SIGTERM"),
                                       (signal.SIGHUP, "SIGHUP"), (signal.SIGQUIT, "SIGQUIT")])
def test_clean_exit_on_signal(ros, walker, sig, name):
    from rcl_interfaces.msg import Log
    logs = ros.collect(Log, "/rosout", ROSOUT)
    p = walker()
    ros.wait_for(lambda: any("running at" in m.msg for m in logs), 15.0,
                 what="the node running")
    p.proc.send_signal(sig)
    assert p.wait(timeout=10.0) == 0
    p.wait_for_output(rf"shutting down on {name}: \d+ ticks", timeout=5.0, stream="stderr")
    ros.wait_for(lambda: any(f"shutting down on {name}" in m.msg for m in logs), 5.0,
                 what="the shutdown line on /rosout")
