"""Bags recorded by the pta_walker node itself (`--record DIR`), read by third-party readers,
replayed (`pta_walker replay`) and reported on (`pta_walker report`).

The live recording (module fixture `live_bag`, ~10 s of walking): rclpy publishes foot
pressure on both soles at ~200 Hz (FakeGround, following the node's ~/state) and one cmd_vel
that starts the walk, and sets one parameter live; a second rclpy participant (LiveLog)
subscribes to every recorded topic. Then SIGINT finishes the bag.

What "equal to what the subscriber saw" means, given DDS:
- the node's outputs (joint_trajectory, ~/state, ~/zmp, /diagnostics) are reliable: every
  message the subscriber received is in the bag, field for field (floats by value, NaN == NaN),
  and between the first and the last message it received the bag holds exactly the same
  messages (same count, same order) -- the subscriber cannot see what was published before it
  matched or after it stopped listening;
- the inputs are what the node took: each recorded foot-pressure message is one that was
  published (same content, publication order), the subscriber's copies too, and the bag holds
  exactly as many as the node's own /diagnostics counter says it received; the one reliable
  cmd_vel is in the bag once.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from bag_session import (CMD_QOS, FakeGround, LiveLog, read_mcap_ros2, read_rosbags,
                         read_streaming, same, stamp_ns, to_plain, topics)
from ros_harness import DEFAULT_NODE_BINARY, NodeProcess, RosSession, acquire_domain_id

OUTPUTS = ["/joint_trajectory", "/pta_walker/state", "/pta_walker/zmp", "/diagnostics"]
FEET = ["/foot_pressure/left", "/foot_pressure/right"]
RECORD_SECONDS = 10.0
EXPECTED_PLOTS = {"hip_feet.png": (1200, 1000), "joints.png": (1200, 800),
                  "zmp.png": (1200, 600), "margin.png": (1200, 500)}


def binary() -> Path:
    return Path(os.environ.get("PTA_WALKER_BIN") or DEFAULT_NODE_BINARY)


def run_cli(*args, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary()), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def twist(vx: float):
    from geometry_msgs.msg import Twist
    t = Twist()
    t.linear.x = vx
    return t


def start_session(session: RosSession, proc: NodeProcess, live: bool):
    """FakeGround on the session's node, cmd_vel publisher, LiveLog on a second participant;
    waits (bounded) until everything matched and the node's state arrives."""
    log = LiveLog(session.domain_id) if live else None
    ground = FakeGround(session.node, rate_hz=200.0, imu=live)
    cmd = session.node.create_publisher(type(twist(0.0)), "/cmd_vel", CMD_QOS)
    subscribers = 2 if live else 1  # the node (+ the live log)
    try:
        session.wait_for_matched(cmd, subscribers, timeout=30)
        for side in ("left", "right"):
            session.wait_for_matched(ground.pub[side], subscribers, timeout=30)
        if ground.imu_pub is not None:
            session.wait_for_matched(ground.imu_pub, 1, timeout=30)       # the node
        session.wait_for_matched(ground.state_sub, 1, timeout=30)
        if log:
            for topic in OUTPUTS:
                session.wait_for_matched(log.subscriptions[topic], 1, timeout=30)
            for topic in FEET + ["/cmd_vel"]:
                session.wait_for_matched(log.subscriptions[topic], 1, timeout=30)
    except AssertionError as e:
        if log:
            log.close()
        raise AssertionError(f"{e}\n{proc.describe_output()}") from None
    ground.start()
    session.wait_for(lambda: ground.state is not None, 15, what="the node's ~/state")
    return ground, cmd, log


@pytest.fixture(scope="module")
def live_bag(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("live")
    bag = tmp / "live_bag"
    with acquire_domain_id() as lease:
        session = RosSession(lease.domain_id)
        proc = NodeProcess(["--record", str(bag)], env={"ROS_DOMAIN_ID": lease.domain_id},
                           log_dir=tmp / "processes", name="pta_walker")
        logs = []
        try:
            proc.start()
            ground, cmd, log = start_session(session, proc, live=True)
            logs.append(log)
            from rclpy.parameter import Parameter
            from rclpy.parameter_client import AsyncParameterClient
            client = AsyncParameterClient(session.node, "/pta_walker")
            session.wait_for(client.services_are_ready, 15, what="parameter services")
            cmd.publish(twist(0.03))          # 0.03 m/s x 3 s step period = 9 cm steps
            t_start = time.monotonic()
            session.spin_for(RECORD_SECONDS / 2)
            # one live parameter change, recorded as pta_walker.parameters.0
            fut = client.set_parameters([Parameter("feedback.zmp_gain", value=0.5)])
            session.wait_for(fut.done, 15, what="set feedback.zmp_gain")
            assert fut.result().results[0].successful, fut.result().results[0].reason
            session.spin_for(max(1.0, RECORD_SECONDS - (time.monotonic() - t_start)))
            ground.stop()
            rc = proc.stop(sig=signal.SIGINT, timeout=20)
            published = {t: [to_plain(m) for m in msgs] for t, msgs in ground.published.items()}
            log.close()
            live = log.received()
            cmd_sent = to_plain(twist(0.03))
        finally:
            proc.stop()
            for log in logs:
                log.close()
            session.close()
    assert rc == 0, f"node exit code {rc}\n{proc.describe_output()}"
    assert (bag / "metadata.yaml").is_file(), "SIGINT did not finish the bag"
    yield {"bag": bag, "mcap": bag / "live_bag_0.mcap", "published": published, "live": live,
           "cmd": cmd_sent, "proc": proc}


def last_diag_value(diags, suffix, key):
    """(log_time, value) of `key` in the status named *suffix of the last /diagnostics."""
    log_time, arr = diags[-1]
    for status in arr["status"]:
        if status["name"].endswith(suffix):
            for kv in status["values"]:
                if kv["key"] == key:
                    return log_time, kv["value"]
    raise AssertionError(f"no {key} in the {suffix} status of the last /diagnostics")


def check_against_live(read: dict, lb: dict):
    live, published = lb["live"], lb["published"]
    # outputs: reliable; the subscriber's window of the bag is exactly what it saw
    for topic in OUTPUTS:
        seen = live[topic]
        assert len(seen) >= 5, f"the live subscriber saw {len(seen)} messages on {topic}"
        recorded = read.get(topic, [])
        for log_time, m in recorded:       # log times are node times = the header stamps
            assert log_time == stamp_ns(m), f"{topic}: log time {log_time} != stamp {stamp_ns(m)}"
        lo, hi = stamp_ns(seen[0]), stamp_ns(seen[-1])
        window = [m for _, m in recorded if lo <= stamp_ns(m) <= hi]
        assert len(window) == len(seen), (
            f"{topic}: {len(seen)} received live between {lo} and {hi}, "
            f"{len(window)} in the bag ({len(recorded)} in all)")
        for i, (a, b) in enumerate(zip(window, seen)):
            d = same(a, b, f"{topic}[{i}]")
            assert d is None, d
        if topic != "/diagnostics":
            assert len(seen) >= 0.6 * len(recorded), (topic, len(seen), len(recorded))
    # inputs: what the node took, each one a published message
    diags = read["/diagnostics"]
    for topic in FEET:
        by_stamp = {stamp_ns(m): m for m in published[topic]}
        recorded = read.get(topic, [])
        assert len(recorded) >= 0.9 * len(published[topic]), (
            f"{topic}: {len(recorded)} recorded of {len(published[topic])} published")
        stamps = [stamp_ns(m) for _, m in recorded]
        assert stamps == sorted(stamps), f"{topic}: not in publication order"
        for _, m in recorded:
            assert stamp_ns(m) in by_stamp, f"{topic}: a recorded message was never published"
            d = same(m, by_stamp[stamp_ns(m)], topic)
            assert d is None, d
        for m in live[topic]:
            d = same(m, by_stamp.get(stamp_ns(m)), topic)
            assert d is None, f"live {d}"
        t_diag, received = last_diag_value(diags, ": inputs", f"{topic}.received")
        upto = sum(1 for log_time, _ in recorded if log_time <= t_diag)
        assert upto == int(received), (
            f"{topic}: {upto} recorded up to the last /diagnostics, which counts {received}")
    # the IMU (published only to the node): every recorded sample a published one, in order
    by_stamp = {stamp_ns(m): m for m in published["/imu"]}
    recorded = read.get("/imu", [])
    assert len(recorded) >= 0.9 * len(published["/imu"]), (len(recorded), len(published["/imu"]))
    for _, m in recorded:
        d = same(m, by_stamp.get(stamp_ns(m)), "/imu")
        assert d is None, d
    t_diag, received = last_diag_value(diags, ": inputs", "/imu.received")
    assert sum(1 for log_time, _ in recorded if log_time <= t_diag) == int(received)
    cmds = [m for _, m in read["/cmd_vel"]]
    assert len(cmds) == 1 and same(cmds[0], lb["cmd"]) is None, cmds
    assert len(live["/cmd_vel"]) == 1 and same(live["/cmd_vel"][0], lb["cmd"]) is None
    _, dropped = last_diag_value(diags, ": recording", "dropped_queue_full")
    assert dropped == "0", f"the recorder dropped {dropped} messages"


def test_rosbags_reads_node_bag_without_registration_equal_to_live(live_bag):
    from rosbags import highlevel
    read = read_rosbags(live_bag["bag"])
    check_against_live(read, live_bag)
    with highlevel.AnyReader([live_bag["bag"]]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        counts = {t: info.msgcount for t, info in reader.topics.items()}
    assert types["/pta_walker/state"] == "pta_walker_msgs/msg/WalkState"
    assert types["/foot_pressure/left"] == "pta_walker_msgs/msg/FootPressure"
    for topic, (_, msg_type, _) in topics().items():
        assert counts[topic] == len(read.get(topic, [])), topic   # metadata.yaml counts
    assert counts["/clock"] == 0  # wall time: no /clock


def test_mcap_ros2_reads_node_bag_equal_to_live_and_to_rosbags(live_bag):
    read, summary = read_mcap_ros2(live_bag["mcap"])
    check_against_live(read, live_bag)
    assert summary.statistics.message_count == sum(len(v) for v in read.values())
    for channel in summary.channels.values():
        assert channel.message_encoding == "cdr"
        assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    schemas = {s.name for s in summary.schemas.values()}
    assert {"pta_walker_msgs/msg/WalkState", "pta_walker_msgs/msg/FootPressure"} <= schemas
    rb = read_rosbags(live_bag["bag"])
    assert set(rb) == set(read)
    for topic in read:
        assert len(rb[topic]) == len(read[topic]), topic
        for (ta, a), (tb, b) in zip(rb[topic], read[topic]):
            assert ta == tb and same(a, b, topic) is None, topic


def test_node_bag_metadata_records(live_bag):
    import mcap.reader as mcap_reader
    with open(live_bag["mcap"], "rb") as f:
        md = {m.name: m.metadata for m in mcap_reader.make_reader(f).iter_metadata()}
    assert set(md) == {"pta_walker", "pta_walker.parameters.0", "rosbag2"}, sorted(md)
    setup = md["pta_walker"]
    assert setup["node"] == "/pta_walker" and setup["format"] == "1"
    assert "<robot" in setup["urdf"]
    assert "feedback.zmp_gain: 0.3" in setup["parameters"]
    assert setup["topic.state"] == "/pta_walker/state"
    change = md["pta_walker.parameters.0"]
    assert change["feedback.zmp_gain"] == "0.5"
    assert int(change["after_tick_ns"]) > 0


def replay_json(bag) -> tuple[int, dict, str]:
    res = run_cli("replay", bag, "--json")
    try:
        report = json.loads(res.stdout)
    except json.JSONDecodeError:
        raise AssertionError(f"replay printed no JSON (exit {res.returncode}):\n"
                             f"{res.stdout}\n{res.stderr}") from None
    return res.returncode, report, res.stderr


def test_replay_reproduces_the_live_recording(live_bag):
    rc, rep, err = replay_json(live_bag["bag"])
    assert rc == 0, json.dumps(rep, indent=1)[:3000] + err
    read, _ = read_mcap_ros2(live_bag["mcap"])
    assert rep["complete"] is True
    assert rep["ticks_compared"] == len(read["/joint_trajectory"]) > 1000
    # touchdowns and releases were reacted to out of the cycle, and replayed as ticks
    _, event_ticks = last_diag_value(read["/diagnostics"], ": control loop", "event_ticks_total")
    assert int(event_ticks) > 0
    assert rep["compared"]["/pta_walker/state"] == len(read["/pta_walker/state"])
    assert rep["compared"]["/pta_walker/zmp"] >= len(read["/pta_walker/zmp"])
    assert rep["mismatched_messages"] == 0 and rep["anomalies"] == []
    assert rep["parameter_changes"] == 1
    assert rep["recorder_dropped"] == 0
    # the walk really walked: steps were taken in the replayed (= recorded) run
    states = [m for _, m in read["/pta_walker/state"]]
    assert max(s["step_index"] for s in states) >= 2
    assert any(s["sensors_live"] for s in states)
    text = run_cli("replay", live_bag["bag"])
    assert text.returncode == 0 and "OK: every output reproduced bit for bit" in text.stdout


def test_report_writes_pngs_of_the_expected_size(live_bag, tmp_path):
    from PIL import Image
    out = tmp_path / "report"
    res = run_cli("report", live_bag["bag"], "--out", out)
    assert res.returncode == 0, res.stderr
    for name, size in EXPECTED_PLOTS.items():
        path = out / name
        assert path.stat().st_size > 10_000, f"{name}: {path.stat().st_size} bytes"
        with Image.open(path) as im:
            assert im.format == "PNG" and im.size == size, (name, im.format, im.size)
            rgb = im.convert("RGB")
            colours = rgb.getcolors(maxcolors=1 << 20)
            assert colours is not None and len(colours) > 20, f"{name}: nearly uniform"
            drawn = sum(n for n, c in colours if c != (255, 255, 255))
            assert drawn > 0.01 * size[0] * size[1], f"{name}: almost nothing drawn"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True
    assert summary["steps_completed"] >= 1
    assert summary["steps_completed"] == sum(summary["touchdowns"].values())
    assert all(e["kind"] in ("early", "on_time", "late", "no_contact", "timed")
               for e in summary["touchdown_events"])
    assert 0.5 < summary["sensors_live_fraction"] <= 1.0
    assert summary["zmp_samples"] > 0 and summary["zmp_inside_fraction"] is not None
    assert summary["model_zmp_min_margin_m"] is not None
    assert summary["rejected_messages"]["cmd_vel"] == 0
    assert summary["loop"]["rate_target_hz"] == 200.0
    assert summary["loop"]["diagnostics_messages"] >= 8
    assert summary["parameter_changes"] == 1
    assert summary["plots"] == {k: list(v) for k, v in EXPECTED_PLOTS.items()}
    md = (out / "summary.md").read_text()
    assert "steps completed" in md and "![zmp.png](zmp.png)" in md


def test_kill_9_bag_reads_up_to_the_last_second(ros, node_process, tmp_path):
    bag = tmp_path / "killed"
    proc = node_process("--record", bag)
    ground, cmd, _ = start_session(ros, proc, live=False)
    cmd.publish(twist(0.03))
    ros.wait_for(lambda: ground.state.phase != 0, 20, what="the walk to start")
    ros.spin_for(3.0)  # walking, with several flushes behind and an open chunk
    kill_ns = time.time_ns()
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    ground.stop()
    assert proc.returncode == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    read, stopped = read_streaming(bag / "killed_0.mcap")
    traj = read.get("/joint_trajectory", [])
    assert len(traj) > 200, (len(traj), stopped)
    last = max(log_time for log_time, _ in traj)
    # wall time: node time is system time; chunks are flushed at least every second
    assert kill_ns - last <= 1.5e9, f"last tick {(kill_ns - last) / 1e9:.2f} s before the kill"
    assert last <= kill_ns
    # replay reads it with its streaming reader and compares what is complete
    rc, rep, err = replay_json(bag)
    assert rc == 0, json.dumps(rep, indent=1)[:3000] + err
    assert rep["complete"] is False and "truncated" in rep["end"]
    assert rep["ticks_compared"] >= len(traj) - 1 and rep["mismatched_messages"] == 0
    text = run_cli("replay", bag)
    assert "truncated" in text.stdout and "streaming reader" in text.stdout
    out = tmp_path / "report"
    res = run_cli("report", bag, "--out", out)
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "summary.json").read_text())["complete"] is False
    # `pta_walker recover` completes it for the readers that need a summary (rosbags)
    res = run_cli("recover", bag)
    assert res.returncode == 0 and "recovered" in res.stdout, res
    assert (bag / "metadata.yaml").is_file()
    rb = read_rosbags(bag)
    assert {t: len(v) for t, v in rb.items()} == {t: len(v) for t, v in read.items()}
    rc, rep2, err = replay_json(bag)
    assert rc == 0 and rep2["recovered"] is True, json.dumps(rep2, indent=1)[:3000] + err
    assert rep2["ticks_compared"] + rep2["ticks_skipped"] == rep["ticks_compared"] + rep["ticks_skipped"]


@pytest.mark.parametrize("sig, name", [(signal.SIGHUP, "SIGHUP"), (signal.SIGQUIT, "SIGQUIT")])
def test_signal_hup_and_quit_finish_the_bag(ros, node_process, tmp_path, sig, name):
    """SIGHUP (the terminal closed) and SIGQUIT stop the node as SIGINT does (`live_bag`): exit
    0, the summary line, and a finished bag (metadata.yaml, readable without recovery)."""
    bag = tmp_path / "signalled"
    proc = node_process("--record", bag)
    ground, _, _ = start_session(ros, proc, live=False)
    ros.spin_for(1.5)  # more than one chunk flush
    ground.stop()
    rc = proc.stop(sig=sig, timeout=20)
    assert rc == 0 and not proc.killed, f"exit code {rc}\n{proc.describe_output()}"
    proc.wait_for_output(rf"shutting down on {name}: \d+ ticks", timeout=1.0, stream="stderr")
    assert (bag / "metadata.yaml").is_file(), f"{name} did not finish the bag"
    rb = read_rosbags(bag)
    assert len(rb.get("/joint_trajectory", [])) > 100, {t: len(v) for t, v in rb.items()}


def test_replay_and_report_refuse_a_missing_bag_clearly(tmp_path):
    missing = tmp_path / "nope"
    for args in (("replay", missing), ("report", missing, "--out", tmp_path / "o")):
        res = run_cli(*args)
        assert res.returncode == 2, res
        assert str(missing) in res.stderr and "no such file" in res.stderr, res.stderr


def test_unwritable_record_path_is_reported_and_the_node_walks_on(ros, node_process):
    from trajectory_msgs.msg import JointTrajectory
    bad = "/proc/pta_walker_no_such_dir/bag"   # /proc refuses new directories, even to root
    proc = node_process("--record", bad)
    proc.wait_for_output(r"not recording: .*pta_walker_no_such_dir.*walking on", timeout=20)
    got = ros.collect(JointTrajectory, "/joint_trajectory", topics()["/joint_trajectory"][2])
    ros.wait_for(lambda: len(got) >= 20, 20, what="joint_trajectory from the node")
    assert proc.running


def test_full_disk_stops_the_recording_not_the_node(ros, node_process, tmp_path):
    """A 160 kB tmpfs fills within seconds of walking: the recorder reports the error in
    /diagnostics (and the log), the node keeps publishing, and what was flushed before the
    disk filled still reads."""
    from diagnostic_msgs.msg import DiagnosticArray
    from trajectory_msgs.msg import JointTrajectory
    mnt = tmp_path / "small_disk"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=160k", "tmpfs", str(mnt)],
                         capture_output=True, text=True)
    assert res.returncode == 0, f"cannot mount a tmpfs (the test needs root): {res.stderr}"
    try:
        proc = node_process("--record", mnt / "bag")
        ground, cmd, _ = start_session(ros, proc, live=False)
        cmd.publish(twist(0.03))
        diags = ros.collect(DiagnosticArray, "/diagnostics", topics()["/diagnostics"][2])

        def recording_error():
            for arr in diags:
                for s in arr.status:
                    if s.name.endswith(": recording") and to_plain(s)["level"] == 2:  # ERROR
                        return s
            return None
        status = ros.wait_for(recording_error, 40, what="a recording error in /diagnostics")
        assert "No space left on device" in status.message, status.message
        got = ros.collect(JointTrajectory, "/joint_trajectory", topics()["/joint_trajectory"][2])
        ros.wait_for(lambda: len(got) >= 50, 20, what="joint_trajectory after the disk filled")
        assert proc.running
        ground.stop()
        proc.wait_for_output(r"recording stopped: .*No space left on device.*walking on", 10)
        assert proc.stop(sig=signal.SIGINT, timeout=20) == 0
        read, _ = read_streaming(mnt / "bag" / "bag_0.mcap")
        assert len(read.get("/joint_trajectory", [])) > 0
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)
