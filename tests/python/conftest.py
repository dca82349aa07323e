"""Shared fixtures of the rclpy integration tests (helpers: ros_harness.py).

  ros_domain_id   a ROS_DOMAIN_ID leased for this test only (set in os.environ, so child
                  processes inherit it); loopback-only discovery for the whole session.
  ros             a RosSession: an rclpy context + node + executor for this test, with
                  wait_for() and the graph helpers; ros.add_peer() makes a second context
                  (a second DDS participant) for real pub/sub between two participants.
  wait_for        ros.wait_for(predicate, timeout=10.0, what=None, detail=None)
  node_process    factory starting an executable (default: the pta_walker release binary) as
                  a separate process with its output captured to files; stopped at teardown.
"""
import itertools
import os
from pathlib import Path
from typing import Iterator

import pytest

from ros_harness import DEFAULT_NODE_BINARY, NodeProcess, RosSession, acquire_domain_id


@pytest.fixture
def ros_domain_id(monkeypatch) -> Iterator[int]:
    """A ROS_DOMAIN_ID used by no other test on this machine while this test runs."""
    with acquire_domain_id() as lease:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(lease.domain_id))
        yield lease.domain_id


@pytest.fixture
def ros(ros_domain_id) -> Iterator[RosSession]:
    """rclpy context + node + executor on this test's own domain; shut down after the test."""
    session = RosSession(ros_domain_id)
    try:
        yield session
    finally:
        session.close()


@pytest.fixture(name="wait_for")
def wait_for_fixture(ros):
    """ros.wait_for(predicate, timeout=10.0, what=None, detail=None)."""
    return ros.wait_for


_PROCS_KEY = pytest.StashKey[list]()


@pytest.fixture
def node_process(request, tmp_path, ros_domain_id):
    """Factory: node_process(*args, executable=None, env=None, name=None, cwd=None) starts a
    NodeProcess (default executable: $PTA_WALKER_BIN or target/release/pta_walker) on this test's
    ROS domain, logs in the test's tmp dir. All are stopped (SIGTERM, then SIGKILL) at teardown;
    if the test fails, the tail of their output is added to the report."""
    procs: list = []
    request.node.stash[_PROCS_KEY] = procs
    counter = itertools.count()

    def start(*args, executable=None, env=None, name=None, cwd=None) -> NodeProcess:
        base = name or Path(executable or os.environ.get("PTA_WALKER_BIN")
                            or DEFAULT_NODE_BINARY).name
        proc = NodeProcess(args, executable=executable, env=env, cwd=cwd,
                           log_dir=tmp_path / "processes", name=f"{base}-{next(counter)}")
        procs.append(proc)
        return proc.start()

    yield start
    for proc in reversed(procs):
        proc.stop()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.when == "call" and report.failed:
        for proc in item.stash.get(_PROCS_KEY, []):
            state = ("running" if proc.running else f"exit code {proc.returncode}")
            report.sections.append(
                (f"process {proc.name} ({state}): {' '.join(proc.command)}",
                 proc.describe_output(lines=60)))
