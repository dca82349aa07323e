"""The node as the rest of ROS sees it (issue 13), from rclpy: legged odometry on /tf and
`odom`, the URDF on `robot_description` for a subscriber that comes late, marker arrays on
`~/markers`; and the recording of the same walk, whose markers mcap_ros2 decodes as rclpy did
and which `pta_walker replay` reproduces bit for bit.

One node for the whole module (module fixture `walk`, ~10 s): walking on start, open loop (no
foot pressure: the odometry then uses the commanded joints), recording, with the planned sole
targets on /tf. Truth: the walker's own plan in ~/state (the odometry inverts its IK through the
URDF's forward kinematics, so it must land on the planned hip), the URDF file, and what rclpy
decoded from the wire.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
from collections import defaultdict
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bag_session import read_mcap_ros2, same, to_plain
from ros_harness import DEFAULT_NODE_BINARY, NodeProcess, RosSession, acquire_domain_id

REPO = Path(__file__).resolve().parents[2]
URDF = REPO / "urdf" / "dany_walker.urdf"
WALK_SECONDS = 8.0
DEEP = QoSProfile(depth=5000, history=HistoryPolicy.KEEP_LAST,
                  reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_ns(t) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


def binary() -> Path:
    return Path(os.environ.get("PTA_WALKER_BIN") or DEFAULT_NODE_BINARY)


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    from nav_msgs.msg import Odometry
    from pta_walker_msgs.msg import WalkState
    from std_msgs.msg import String
    from tf2_msgs.msg import TFMessage
    from trajectory_msgs.msg import JointTrajectory
    from visualization_msgs.msg import MarkerArray

    tmp = tmp_path_factory.mktemp("odometry")
    bag = tmp / "walk_bag"
    with acquire_domain_id() as lease:
        session = RosSession(lease.domain_id)
        proc = NodeProcess(["--record", str(bag), "--ros-args",
                            "-p", "command.walk_on_start:=true",
                            "-p", "odometry.sole_target_frames:=true"],
                           env={"ROS_DOMAIN_ID": lease.domain_id},
                           log_dir=tmp / "processes", name="pta_walker")
        try:
            proc.start()
            got = {name: session.collect(t, topic, DEEP) for name, t, topic in (
                ("tf", TFMessage, "/tf"), ("odom", Odometry, "/odom"),
                ("markers", MarkerArray, "/pta_walker/markers"),
                ("traj", JointTrajectory, "/joint_trajectory"),
                ("state", WalkState, "/pta_walker/state"))}
            for r in got.values():
                session.wait_for_matched(r.subscription, 1, timeout=30)
            session.wait_for(lambda: len(got["traj"]) > 0, 15, what="a first joint_trajectory")
            session.spin_for(WALK_SECONDS)
            # A subscriber that comes now, long after the node published the URDF once.
            late = session.collect(String, "/robot_description", LATCHED)
            session.wait_for(lambda: len(late) > 0, 20, what="robot_description (transient local)")
            rc = proc.stop(sig=signal.SIGINT, timeout=20)
        finally:
            proc.stop()
            session.close()
    assert rc == 0, f"node exit code {rc}\n{proc.describe_output()}"
    return {"bag": bag, "mcap": next(bag.glob("*.mcap")), "late": list(late),
            **{k: list(v) for k, v in got.items()}}


def transforms(walk):
    return [t for m in walk["tf"] for t in m.transforms]


def walking_stamps(walk) -> list[int]:
    """Stamps of the ticks after the walk began (phase other than stand)."""
    return sorted(stamp_ns(s.header.stamp) for s in walk["state"] if s.phase != 0)


def test_tf_tree_one_parent_unit_quaternions_stamps_on_the_node_clock(walk):
    parents = defaultdict(set)
    ticks = {stamp_ns(m.header.stamp) for m in walk["traj"]}
    for t in transforms(walk):
        parents[t.child_frame_id].add(t.header.frame_id)
        q = t.transform.rotation
        assert abs(math.sqrt(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2) - 1.0) < 1e-9, t
        # the tick's time, as joint_trajectory's stamps (the node's clock); the last ticks'
        # windows may still have been on their way when the fixture stopped listening
        ns = stamp_ns(t.header.stamp)
        assert ns in ticks or ns > max(ticks), t.header.stamp
    assert dict(parents) == {"base_link": {"odom"}, "l_sole_target": {"odom"},
                             "r_sole_target": {"odom"}}
    # no frame is its own ancestor: every parent is a root here
    assert not set(parents) & {p for ps in parents.values() for p in ps}


def test_tf_odom_to_base_link_every_tick_while_walking(walk):
    stamps = walking_stamps(walk)
    assert stamps[-1] - stamps[0] > 4e9, "walked for less than 4 s"
    tf_stamps = {stamp_ns(t.header.stamp) for t in transforms(walk)
                 if t.child_frame_id == "base_link"}
    have = [s for s in stamps if s in tf_stamps]
    rate = (len(have) - 1) / ((have[-1] - have[0]) * 1e-9)
    # one per control tick (~/state's stamps): at the control rate, whatever rate the loop
    # reached on this machine; and at least 50 Hz
    print(f"/tf odom -> base_link: {len(have)} of {len(stamps)} walking ticks, {rate:.1f} Hz")
    assert len(have) >= 0.99 * len(stamps), (len(have), len(stamps))
    assert rate >= 50.0, rate


def test_odometry_follows_the_planned_hip_through_the_steps(walk):
    states = {stamp_ns(s.header.stamp): s for s in walk["state"]}
    tf = {stamp_ns(t.header.stamp): t for t in transforms(walk) if t.child_frame_id == "base_link"}
    soles = {(stamp_ns(t.header.stamp), t.child_frame_id): t.transform.translation
             for t in transforms(walk) if t.child_frame_id.endswith("_target")}
    n = 0
    for o in walk["odom"]:
        ns = stamp_ns(o.header.stamp)
        assert o.header.frame_id == "odom" and o.child_frame_id == "base_link"
        p = o.pose.pose.position
        t = tf[ns].transform.translation
        assert (p.x, p.y, p.z) == (t.x, t.y, t.z)
        if ns in states:
            h = states[ns].hip_target
            assert math.dist((p.x, p.y, p.z), (h.x, h.y, h.z)) < 1e-6, (ns, p, h)
            for side, f in (("l", states[ns].left_foot_target), ("r", states[ns].right_foot_target)):
                s = soles[(ns, f"{side}_sole_target")]
                assert math.dist((s.x, s.y, s.z), (f.x, f.y, f.z)) < 1e-12
            n += 1
        cov = list(o.pose.covariance)
        assert len(cov) == 36 and all(c >= 0 for c in cov[::7])
    assert n > 1000
    first, last = walk["odom"][0], walk["odom"][-1]
    assert last.pose.pose.position.x - first.pose.pose.position.x > 0.05, "no forward motion"
    # the x variance grows with the steps taken
    assert last.pose.covariance[0] > first.pose.covariance[0]
    # twist: base frame, the change of pose over the tick (10 cm steps: a few cm/s forward)
    vx = [o.twist.twist.linear.x for o in walk["odom"]]
    assert max(vx) > 0.005 and all(abs(v) < 0.5 for v in vx)


def test_markers_non_empty_at_a_modest_rate(walk):
    arrays = walk["markers"]
    assert arrays and all(len(a.markers) > 0 for a in arrays)
    stamps = [stamp_ns(a.markers[0].header.stamp) for a in arrays]
    rate = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
    assert 4.5 <= rate <= 5.5, rate           # markers.rate_hz 5 by the node's clock
    last = {(m.ns, m.id): m for m in arrays[-1].markers}
    assert {ns for ns, _ in last} == {"support_polygon", "zmp_model", "zmp_measured", "cop",
                                      "sensors", "footsteps", "hip_path"}
    poly = last[("support_polygon", 0)]
    assert len(poly.points) >= 5 and poly.points[0] == poly.points[-1]
    assert last[("zmp_model", 0)].action == 0           # the model ZMP is always there
    assert last[("zmp_measured", 0)].action == 2        # open loop: no measured ZMP
    feet = [m for (ns, _), m in last.items() if ns == "footsteps" and m.action == 0]
    assert len(feet) >= 2 and all(abs(m.scale.x - 0.10) < 1e-9 for m in feet)
    assert all(m.header.frame_id == "odom" for a in arrays for m in a.markers)


def test_late_subscriber_gets_the_urdf_on_robot_description(walk):
    assert len(walk["late"]) == 1
    assert walk["late"][0].data == URDF.read_text()


def test_recorded_markers_tf_odom_decode_with_mcap_ros2_as_with_rclpy(walk):
    read, _ = read_mcap_ros2(walk["mcap"])
    for topic, key in (("/pta_walker/markers", "markers"), ("/tf", "tf"), ("/odom", "odom")):
        bag = {}
        for _, m in read[topic]:
            m = to_plain(m)
            stamp = (m["markers"][0] if key == "markers" else
                     m["transforms"][0] if key == "tf" else m)["header"]["stamp"]
            bag[stamp["sec"] * 10**9 + stamp["nanosec"]] = m
        seen = 0
        for m in walk[key]:
            head = m.markers[0] if key == "markers" else m.transforms[0] if key == "tf" else m
            rec = bag[stamp_ns(head.header.stamp)]
            assert same(to_plain(m), rec) is None, (topic, same(to_plain(m), rec))
            seen += 1
        assert seen > 0 and len(bag) >= seen
    (_, desc), = read["/robot_description"]
    assert desc["data"] == URDF.read_text()


def test_replay_reproduces_tf_odom_and_markers(walk):
    res = subprocess.run([str(binary()), "replay", str(walk["bag"]), "--json"],
                         capture_output=True, text=True, timeout=300)
    rep = json.loads(res.stdout)
    assert res.returncode == 0, json.dumps(rep, indent=1)[:3000] + res.stderr
    read, _ = read_mcap_ros2(walk["mcap"])
    for topic in ("/tf", "/odom", "/pta_walker/markers"):
        assert rep["compared"][topic] == len(read[topic]) > 0, topic
    assert rep["mismatched_messages"] == 0 and rep["anomalies"] == []
