"""Self-tests of the test infrastructure: conftest helpers, the skip policy, check_junit.py."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy

from ros_harness import (DOMAIN_ID_MAX, DOMAIN_ID_MIN, REPO_ROOT, NodeProcess,
                         acquire_domain_id, wait_for)

TESTS_DIR = REPO_ROOT / "tests"


def write_script(tmp_path, name, body):
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return path


# --- domains and environment --------------------------------------------------------------------
def test_domain_id_leased_and_exported(ros_domain_id):
    assert DOMAIN_ID_MIN <= ros_domain_id <= DOMAIN_ID_MAX
    assert os.environ["ROS_DOMAIN_ID"] == str(ros_domain_id)
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    # a second lease never hands out the same id while the first is held
    with acquire_domain_id() as other:
        assert other.domain_id != ros_domain_id
        assert DOMAIN_ID_MIN <= other.domain_id <= DOMAIN_ID_MAX


def test_domain_lease_is_exclusive_across_processes(ros_domain_id, tmp_path):
    """Another process cannot take the lock file of a leased domain (flock)."""
    lock = Path(tempfile.gettempdir()) / "pta_walker_ros_domains" / f"{ros_domain_id}.lock"
    probe = write_script(tmp_path, "probe.py", f"""
        import fcntl, os, sys
        fd = os.open({str(lock)!r}, os.O_RDWR)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            sys.exit(7)
        sys.exit(0)
    """)
    assert subprocess.run([sys.executable, str(probe)], timeout=30).returncode == 7


def test_ros_session_uses_leased_domain(ros, ros_domain_id):
    assert ros.context.get_domain_id() == ros_domain_id
    assert ros.node.get_name().startswith("pytest_")


# --- wait_for -----------------------------------------------------------------------------------
def test_wait_for_returns_when_condition_holds(ros):
    fired = []
    ros.node.create_timer(0.05, lambda: fired.append(time.monotonic()))
    start = time.monotonic()
    assert ros.wait_for(lambda: len(fired) >= 3, timeout=10.0)
    assert time.monotonic() - start < 5.0  # returned on the condition, not on the limit


def test_wait_for_timeout_names_what_it_waited_for(ros):
    start = time.monotonic()
    with pytest.raises(AssertionError, match=r"timed out after .* waiting for: the moon"):
        ros.wait_for(lambda: False, timeout=0.3, what="the moon", detail=lambda: "no moon")
    elapsed = time.monotonic() - start
    assert 0.3 <= elapsed < 3.0


def test_wait_for_describes_lambda_source():
    with pytest.raises(AssertionError, match=r"lambda: 1 \+ 1 == 3"):
        wait_for(lambda: 1 + 1 == 3, timeout=0.05)


# --- graph helpers ------------------------------------------------------------------------------
def test_wait_for_publishers_and_subscribers(ros):
    from std_msgs.msg import String

    peer = ros.add_peer("graph_peer")
    peer.node.create_publisher(String, "graph_test", 10)
    infos = ros.wait_for_publishers("graph_test", node_name="graph_peer", timeout=15.0)
    assert infos[0].topic_type == "std_msgs/msg/String"
    ros.node.create_subscription(String, "graph_test", lambda m: None, 10)
    ros.wait_for_subscribers("/graph_test", timeout=15.0)
    with pytest.raises(AssertionError, match=r"publisher\(s\) on /no_such_topic"):
        ros.wait_for_publishers("no_such_topic", timeout=0.3)


# --- NodeProcess ----------------------------------------------------------------------------------
def test_node_process_sigterm(node_process):
    proc = node_process("30", executable="/bin/sleep")
    assert proc.running and proc.returncode is None
    assert proc.stop(timeout=5.0) == -signal.SIGTERM
    assert not proc.killed and not proc.running


def test_node_process_kills_when_sigterm_ignored(node_process, tmp_path):
    script = write_script(tmp_path, "stubborn.py", """
        import signal, time
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        print("ready", flush=True)
        while True:
            time.sleep(1)
    """)
    proc = node_process(str(script), executable=sys.executable, name="stubborn")
    proc.wait_for_output(r"^ready$", timeout=30.0, stream="stdout")
    start = time.monotonic()
    assert proc.stop(timeout=0.5) == -signal.SIGKILL
    assert proc.killed
    assert time.monotonic() - start < 10.0


def test_node_process_captures_output_and_exit_code(node_process, tmp_path):
    script = write_script(tmp_path, "talk.py", """
        import os, sys
        print("to stdout", os.environ.get("ROS_DOMAIN_ID"), os.environ.get("EXTRA"))
        print("to stderr", os.environ.get("DROPPED", "absent"), file=sys.stderr)
        sys.exit(3)
    """)
    os.environ["DROPPED"] = "present"
    try:
        proc = node_process(str(script), executable=sys.executable,
                            env={"EXTRA": "x1", "DROPPED": None})
    finally:
        del os.environ["DROPPED"]
    assert proc.wait(timeout=30.0) == 3
    assert proc.returncode == 3
    assert proc.stdout().strip() == f"to stdout {os.environ['ROS_DOMAIN_ID']} x1"
    assert proc.stderr().strip() == "to stderr absent"
    assert proc.stdout_path.parent.is_dir()


def test_node_process_exit_before_output_fails_fast(node_process):
    proc = node_process("-c", "exit 2", executable="/bin/sh")
    start = time.monotonic()
    with pytest.raises(AssertionError, match=r"exited with 2 before printing"):
        proc.wait_for_output("never", timeout=20.0)
    assert time.monotonic() - start < 10.0


def test_node_process_missing_executable(tmp_path):
    proc = NodeProcess(executable=tmp_path / "missing_binary", log_dir=tmp_path)
    with pytest.raises(AssertionError, match="does not exist"):
        proc.start()


def test_node_process_default_is_release_binary(monkeypatch):
    monkeypatch.delenv("PTA_WALKER_BIN", raising=False)
    assert NodeProcess().executable == REPO_ROOT / "target" / "release" / "pta_walker"


def test_foot_pressure_from_child_process_same_domain_only(ros, node_process, tmp_path):
    """A separate rclpy process on the test's domain is discovered over loopback and its
    FootPressure samples arrive; a second one on another domain stays invisible."""
    from pta_walker_msgs.msg import FootPressure

    script = write_script(tmp_path, "talker.py", """
        import sys, rclpy
        from rclpy.qos import qos_profile_sensor_data
        from pta_walker_msgs.msg import FootPressure
        rclpy.init()
        node = rclpy.create_node(sys.argv[1])
        pub = node.create_publisher(FootPressure, "foot_pressure/right", qos_profile_sensor_data)
        msg = FootPressure()
        msg.header.frame_id = "r_sole"
        msg.forces = [1.0, 2.0, float(sys.argv[2])]
        node.create_timer(0.05, lambda: pub.publish(msg))
        print("publishing", flush=True)
        rclpy.spin(node)
    """)
    received = ros.collect(FootPressure, "foot_pressure/right", QoSProfile(
        depth=5, reliability=ReliabilityPolicy.BEST_EFFORT))
    with acquire_domain_id() as other:
        node_process(str(script), "talker_same", "3.5", executable=sys.executable, name="same")
        node_process(str(script), "talker_other", "9.5", executable=sys.executable, name="other",
                     env={"ROS_DOMAIN_ID": str(other.domain_id)})
        ros.wait_for_publishers("foot_pressure/right", node_name="talker_same", timeout=20.0)
        ros.wait_for(lambda: received, timeout=10.0, what="FootPressure from the child process")
        ros.spin_for(1.0)  # the other domain's talker has had the same time to show up
        names = {i.node_name for i in ros.node.get_publishers_info_by_topic("/foot_pressure/right")}
        assert names == {"talker_same"}
        assert {tuple(m.forces) for m in received} == {(1.0, 2.0, 3.5)}
        assert received[0].header.frame_id == "r_sole"


# --- the skip policy and the JUnit check ------------------------------------------------------------
def run_inner_pytest(tmp_path, test_source):
    """Run pytest on one test file under tests/conftest.py's rules; returns the result."""
    shutil.copy(TESTS_DIR / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "pytest.ini").write_text("[pytest]\n")
    (tmp_path / "test_inner.py").write_text(textwrap.dedent(test_source))
    junit = tmp_path / "report.xml"
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", f"--junitxml={junit}",
         str(tmp_path / "test_inner.py")],
        cwd=tmp_path, capture_output=True, text=True, timeout=120)
    return result, junit


def check_junit(junit):
    return subprocess.run([sys.executable, str(TESTS_DIR / "check_junit.py"), str(junit)],
                          capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("source", [
    "import pytest\ndef test_a():\n    pytest.skip('no robot')\n",
    "import pytest\n@pytest.mark.skip(reason='no robot')\ndef test_a():\n    pass\n",
    "import pytest\n@pytest.mark.xfail(reason='no robot')\ndef test_a():\n    assert False\n",
    "import pytest\npytest.importorskip('no_such_module_xyz')\ndef test_a():\n    pass\n",
], ids=["skip-call", "skip-mark", "xfail", "importorskip"])
def test_skips_are_failures(tmp_path, source):
    result, junit = run_inner_pytest(tmp_path, source)
    # 1: tests failed; 2: a module failed to collect
    assert result.returncode in (1, 2), result.stdout + result.stderr
    assert "never skip silently" in result.stdout
    assert check_junit(junit).returncode == 1


def test_passing_inner_suite_passes(tmp_path):
    result, junit = run_inner_pytest(tmp_path, "def test_a():\n    assert 1 + 1 == 2\n")
    assert result.returncode == 0, result.stdout + result.stderr
    checked = check_junit(junit)
    assert checked.returncode == 0 and checked.stdout.strip() == "1"


def test_check_junit_rejects_empty_and_skipped_reports(tmp_path):
    empty = tmp_path / "empty.xml"
    empty.write_text('<testsuites><testsuite name="pytest" tests="0" failures="0" errors="0" '
                     'skipped="0"></testsuite></testsuites>')
    result = check_junit(empty)
    assert result.returncode == 1 and "no tests ran" in result.stderr
    skipped = tmp_path / "skipped.xml"
    skipped.write_text('<testsuites><testsuite name="pytest" tests="2" failures="0" errors="0" '
                       'skipped="1"><testcase classname="m" name="a"/><testcase classname="m" '
                       'name="b"><skipped message="x"/></testcase></testsuite></testsuites>')
    result = check_junit(skipped)
    assert result.returncode == 1 and "m::b" in result.stderr
