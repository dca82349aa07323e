"""Helpers of the rclpy integration tests (the fixtures around them are in conftest.py).

  acquire_domain_id()  lease a ROS domain id no other test on this machine uses
  wait_for()           spin executors until a condition holds, bounded; AssertionError naming
                       what it waited for otherwise
  RosSession/RosPeer   rclpy context + node + executor; graph helpers (wait_for_publishers,
                       wait_for_subscribers, wait_for_matched), collect()
  NodeProcess          an executable (default: the pta_walker release binary) as a separate
                       process with captured output; stop() = SIGTERM, bounded wait, SIGKILL

Importing this module makes the process loopback-only for ROS discovery (see below).
Rules: never sleep a fixed guess -- wait for a condition with a bounded timeout.
"""
from __future__ import annotations

import contextlib
import fcntl
import inspect
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path
from typing import Callable, Mapping, Optional, Sequence

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_NODE_BINARY = REPO_ROOT / "target" / "release" / "pta_walker"

# --- network isolation ------------------------------------------------------------------------
# Set before any rclpy.init() in this process, inherited by every child process. rmw_fastrtps
# (Kilted) honours ROS_AUTOMATIC_DISCOVERY_RANGE: LOCALHOST = no multicast discovery, the only
# initial peer is 127.0.0.1, so nothing is sent to other hosts (checked with tcpdump on the
# outward interface: the default SUBNET range multicasts there, LOCALHOST sends nothing).
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
for _var in ("ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY", "ROS_DISCOVERY_SERVER"):
    os.environ.pop(_var, None)
# rclpy and the message packages need no ROS variables when everything is installed into the
# venv (ros_wheels_bootstrapper sets LD_LIBRARY_PATH at interpreter start), but
# ament_index_python (get_package_share_directory) needs AMENT_PREFIX_PATH: the venv is the prefix.
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

# --- ROS domain ids ---------------------------------------------------------------------------
# Valid for Fast DDS on Linux: 0..101 (higher ids collide with the ephemeral port range).
# 0 is the default everyone else uses, so the tests take 1..101.
DOMAIN_ID_MIN = 1
DOMAIN_ID_MAX = 101
_LOCK_DIR = Path(tempfile.gettempdir()) / "pta_walker_ros_domains"


class DomainLease:
    """Exclusive use of one ROS domain id on this machine, held by an flock on a file in
    /tmp/pta_walker_ros_domains/. The kernel drops the lock if the process dies, so a crashed
    run never leaks a domain."""

    def __init__(self, domain_id: int, fd: int):
        self.domain_id = domain_id
        self._fd: Optional[int] = fd

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "DomainLease":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


# Round robin from a pid-dependent start: concurrent runs start far apart, consecutive tests of
# one run use different domains (no leftovers of the previous test's processes in discovery).
_next_domain_offset = os.getpid()


def acquire_domain_id() -> DomainLease:
    """Lease the next free domain id in DOMAIN_ID_MIN..DOMAIN_ID_MAX."""
    global _next_domain_offset
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    span = DOMAIN_ID_MAX - DOMAIN_ID_MIN + 1
    for _ in range(span):
        domain_id = DOMAIN_ID_MIN + _next_domain_offset % span
        _next_domain_offset += 1
        fd = os.open(_LOCK_DIR / f"{domain_id}.lock", os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        return DomainLease(domain_id, fd)
    raise AssertionError(
        f"all ROS domain ids {DOMAIN_ID_MIN}..{DOMAIN_ID_MAX} are in use by other test runs "
        f"(locks in {_LOCK_DIR})")


# --- waiting ----------------------------------------------------------------------------------
def describe(predicate: Callable[[], object]) -> str:
    """A readable name for a predicate: the source of a lambda, else the function's name."""
    name = getattr(predicate, "__name__", None)
    if name and name != "<lambda>":
        return name
    try:
        src = inspect.getsource(predicate).strip()
    except (OSError, TypeError):
        return repr(predicate)
    match = re.search(r"lambda\b.*", src)
    return (match.group(0) if match else src).rstrip(",)")[:200]


def wait_for(
    predicate: Callable[[], object],
    timeout: float,
    *,
    executors: Sequence = (),
    what: Optional[str] = None,
    detail: Optional[Callable[[], str]] = None,
    poll: float = 0.02,
):
    """Spin `executors` (round robin, each for at most `poll` s) until `predicate()` is truthy;
    return its value. Raises AssertionError naming what it waited for after `timeout` seconds
    (and `detail()` if given, e.g. the state it saw). With no executors it just polls."""
    deadline = time.monotonic() + timeout
    start = time.monotonic()
    while True:
        value = predicate()
        if value:
            return value
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            break
        if executors:
            for executor in executors:
                executor.spin_once(timeout_sec=max(0.0, min(poll, remaining) / len(executors)))
        else:
            time.sleep(min(poll, remaining))
    value = predicate()
    if value:
        return value
    msg = f"timed out after {time.monotonic() - start:.2f} s (limit {timeout} s) waiting for: "
    msg += what or describe(predicate)
    if detail is not None:
        msg += f"\n  state: {detail()}"
    raise AssertionError(msg)


# --- rclpy session ----------------------------------------------------------------------------
class RosPeer:
    """One rclpy context (= one DDS participant) with one node and its executor."""

    def __init__(self, domain_id: int, node_name: str):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self.domain_id = domain_id
        self.context = rclpy.Context()
        # No rclpy signal handlers: pytest (and pytest-timeout) own the signals.
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(node_name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self) -> None:
        import rclpy

        with contextlib.suppress(Exception):
            self.executor.shutdown(timeout_sec=2.0)
        with contextlib.suppress(Exception):
            self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


class RosSession:
    """The `ros` fixture: a node in its own context on the test's domain, plus helpers.
    Every wait spins the executors of all peers (see add_peer)."""

    def __init__(self, domain_id: int):
        self.domain_id = domain_id
        self._peers = [RosPeer(domain_id, f"pytest_{uuid.uuid4().hex[:8]}")]

    # the main peer
    @property
    def node(self):
        return self._peers[0].node

    @property
    def executor(self):
        return self._peers[0].executor

    @property
    def context(self):
        return self._peers[0].context

    def add_peer(self, node_name: Optional[str] = None) -> RosPeer:
        """A second rclpy context (its own DDS participant) on the same domain."""
        peer = RosPeer(self.domain_id, node_name or f"pytest_peer_{uuid.uuid4().hex[:8]}")
        self._peers.append(peer)
        return peer

    @property
    def executors(self):
        return [p.executor for p in self._peers]

    def close(self) -> None:
        for peer in reversed(self._peers):
            peer.close()
        self._peers.clear()

    # waiting
    def wait_for(self, predicate, timeout: float = 10.0, what: Optional[str] = None,
                 detail: Optional[Callable[[], str]] = None):
        """Spin until predicate() holds, at most `timeout` s; AssertionError otherwise."""
        return wait_for(predicate, timeout, executors=self.executors, what=what, detail=detail)

    def spin_for(self, duration: float) -> None:
        """Keep spinning for `duration` s -- only for checking that something does NOT happen
        within a window, after a positive control; never as a guess for 'long enough'."""
        end = time.monotonic() + duration
        while (remaining := end - time.monotonic()) > 0:
            for executor in self.executors:
                executor.spin_once(timeout_sec=min(0.02, remaining))

    # graph
    def resolve(self, topic: str) -> str:
        """Fully qualified name of a (possibly relative) topic, as the graph APIs want it."""
        return self.node.resolve_topic_name(topic)

    def _graph_state(self, topic: str) -> str:
        name = self.resolve(topic)
        pubs = [f"{i.node_namespace.rstrip('/')}/{i.node_name} [{i.topic_type}]"
                for i in self.node.get_publishers_info_by_topic(name)]
        subs = [f"{i.node_namespace.rstrip('/')}/{i.node_name} [{i.topic_type}]"
                for i in self.node.get_subscriptions_info_by_topic(name)]
        topics = sorted(t for t, _ in self.node.get_topic_names_and_types())
        return f"{name}: publishers={pubs} subscribers={subs}; all topics={topics}"

    def wait_for_publishers(self, topic: str, count: int = 1, timeout: float = 15.0,
                            node_name: Optional[str] = None) -> list:
        """Wait until the ROS graph shows >= count publishers on `topic` (optionally: of the node
        `node_name`). Own publishers count too. Returns their TopicEndpointInfo list."""
        name = self.resolve(topic)

        def found():
            infos = self.node.get_publishers_info_by_topic(name)
            if node_name is not None:
                infos = [i for i in infos if i.node_name == node_name]
            return infos if len(infos) >= count else None

        return self.wait_for(found, timeout, what=f">= {count} publisher(s) on {name}"
                             + (f" from node {node_name}" if node_name else ""),
                             detail=lambda: self._graph_state(topic))

    def wait_for_subscribers(self, topic: str, count: int = 1, timeout: float = 15.0,
                             node_name: Optional[str] = None) -> list:
        """Wait until the ROS graph shows >= count subscriptions on `topic`."""
        name = self.resolve(topic)

        def found():
            infos = self.node.get_subscriptions_info_by_topic(name)
            if node_name is not None:
                infos = [i for i in infos if i.node_name == node_name]
            return infos if len(infos) >= count else None

        return self.wait_for(found, timeout, what=f">= {count} subscriber(s) on {name}"
                             + (f" from node {node_name}" if node_name else ""),
                             detail=lambda: self._graph_state(topic))

    def wait_for_matched(self, endpoint, count: int = 1, timeout: float = 15.0) -> int:
        """Wait until a local Publisher has >= count matched subscriptions, or a local
        Subscription >= count matched publishers (DDS matching: QoS-compatible endpoints, which
        is stronger than the graph showing them)."""
        if hasattr(endpoint, "get_subscription_count"):
            get, kind = endpoint.get_subscription_count, "matched subscription(s)"
        else:
            get, kind = endpoint.get_publisher_count, "matched publisher(s)"
        return self.wait_for(lambda: get() >= count and get(), timeout,
                             what=f">= {count} {kind} on {endpoint.topic_name}",
                             detail=lambda: f"count={get()}; " + self._graph_state(endpoint.topic_name))

    def collect(self, msg_type, topic: str, qos, node=None) -> "Received":
        """Subscribe; returns the list that received messages are appended to while spinning
        (its .subscription is the rclpy Subscription, e.g. for wait_for_matched)."""
        received = Received()
        received.subscription = (node or self.node).create_subscription(
            msg_type, topic, received.append, qos)
        return received


class Received(list):
    """Messages received by RosSession.collect, in arrival order."""
    subscription = None


# --- processes --------------------------------------------------------------------------------
class NodeProcess:
    """An executable run as a separate process (by default the pta_walker release binary), with
    stdout/stderr captured to files. stop() sends SIGTERM, waits bounded, then SIGKILLs the
    process group; returncode is the exit code (negative: killed by that signal)."""

    def __init__(self, args: Sequence[str] = (), *, executable: Optional[os.PathLike] = None,
                 env: Optional[Mapping[str, Optional[str]]] = None,
                 cwd: Optional[os.PathLike] = None, log_dir: Optional[os.PathLike] = None,
                 name: Optional[str] = None):
        exe = Path(executable or os.environ.get("PTA_WALKER_BIN") or DEFAULT_NODE_BINARY)
        if not exe.is_absolute() and os.sep in str(exe):
            exe = REPO_ROOT / exe
        self.executable = exe
        self.args = [str(a) for a in args]
        self.name = name or exe.name
        self.cwd = Path(cwd) if cwd else REPO_ROOT
        self.log_dir = Path(log_dir) if log_dir else Path(tempfile.mkdtemp(prefix="nodeproc_"))
        self.env = dict(os.environ)
        for key, value in (env or {}).items():
            if value is None:
                self.env.pop(key, None)
            else:
                self.env[key] = str(value)
        self.stdout_path = self.log_dir / f"{self.name}.stdout.log"
        self.stderr_path = self.log_dir / f"{self.name}.stderr.log"
        self.proc: Optional[subprocess.Popen] = None
        self.killed = False  # True if it had to be SIGKILLed

    @property
    def command(self) -> list:
        return [str(self.executable), *self.args]

    def start(self) -> "NodeProcess":
        if self.proc is not None:
            raise RuntimeError(f"{self.name} already started")
        resolved = self.executable if os.sep in str(self.executable) else None
        if resolved is not None and not (resolved.is_file() and os.access(resolved, os.X_OK)):
            raise AssertionError(
                f"executable {resolved} does not exist or is not executable"
                + (" -- build it first: cargo build --release (tests/run_all.sh does)"
                   if resolved == DEFAULT_NODE_BINARY else ""))
        self.log_dir.mkdir(parents=True, exist_ok=True)
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            self.proc = subprocess.Popen(
                self.command, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                env=self.env, cwd=self.cwd, start_new_session=True)
        return self

    # state
    @property
    def pid(self) -> int:
        self._require_started()
        return self.proc.pid

    @property
    def returncode(self) -> Optional[int]:
        """Exit code once it has exited (negative = killed by that signal), else None."""
        return None if self.proc is None else self.proc.poll()

    @property
    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stdout(self) -> str:
        return self.stdout_path.read_text(errors="replace") if self.stdout_path.exists() else ""

    def stderr(self) -> str:
        return self.stderr_path.read_text(errors="replace") if self.stderr_path.exists() else ""

    def describe_output(self, lines: int = 40) -> str:
        def tail(text):
            return "\n".join(text.splitlines()[-lines:]) or "(empty)"
        return (f"--- {self.name} stdout ({self.stdout_path}) ---\n{tail(self.stdout())}\n"
                f"--- {self.name} stderr ({self.stderr_path}) ---\n{tail(self.stderr())}")

    # waiting
    def wait_for_output(self, pattern: str, timeout: float = 10.0, stream: str = "both",
                        ros: Optional[RosSession] = None) -> re.Match:
        """Wait until `pattern` (a regex) appears in stdout/stderr/both; fails early if the
        process exits without printing it. Spins `ros` meanwhile, if given."""
        regex = re.compile(pattern, re.MULTILINE)

        def text():
            parts = []
            if stream in ("stdout", "both"):
                parts.append(self.stdout())
            if stream in ("stderr", "both"):
                parts.append(self.stderr())
            return "\n".join(parts)

        def check():
            match = regex.search(text())
            if match:
                return match
            if not self.running:
                match = regex.search(text())  # output written just before exiting
                if match:
                    return match
                raise AssertionError(
                    f"{self.name} exited with {self.returncode} before printing /{pattern}/\n"
                    + self.describe_output())
            return None

        return wait_for(check, timeout, executors=ros.executors if ros else (),
                        what=f"/{pattern}/ in {self.name} {stream}",
                        detail=self.describe_output)

    def wait(self, timeout: float = 10.0) -> int:
        """Wait for the process to exit by itself; return its exit code."""
        self._require_started()
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{self.name} still running after {timeout} s\n"
                                 + self.describe_output()) from None

    def stop(self, timeout: float = 5.0, sig: int = signal.SIGTERM) -> Optional[int]:
        """Send `sig` (SIGTERM) to the process, wait up to `timeout` s, then SIGKILL its whole
        process group. Returns the exit code. Safe to call repeatedly."""
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.killed = True
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10)
        # children it left behind in its session
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.proc.pid, signal.SIGKILL)
        return self.proc.returncode

    def _require_started(self):
        if self.proc is None:
            raise RuntimeError(f"{self.name} not started")

    def __enter__(self) -> "NodeProcess":
        if self.proc is None:
            self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
