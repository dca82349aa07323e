"""Real-time mode (--realtime-priority N, parameter realtime.priority) and input freshness
under a foot-pressure flood, against the real binary.

The truth is the kernel's: scheduling policy and priority of each thread from
os.sched_getscheduler/os.sched_getparam on /proc/<pid>/task/<tid>, locked memory from
/proc/<pid>/status (VmLck). Refusals are made by taking the permission away from the process
(setpriv drops CAP_SYS_NICE / CAP_IPC_LOCK from its bounding set, prlimit sets RLIMIT_RTPRIO /
RLIMIT_MEMLOCK), so they hold as root too. The granted case needs a process that may use
SCHED_FIFO (root or CAP_SYS_NICE, and a cgroup that gives real-time tasks CPU time): where it
may not, that test fails and says so.
"""
import os
import re
import shutil
import time
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ros_harness import DEFAULT_NODE_BINARY

NODE = "pta_walker"
FQN = f"/{NODE}"
SENSOR = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
DEEP = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
ROSOUT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
DIAG_OK = 0


def binary() -> str:
    return str(os.environ.get("PTA_WALKER_BIN") or DEFAULT_NODE_BINARY)


def tool(name: str) -> str:
    path = shutil.which(name)
    assert path, f"{name} (util-linux) is needed to take the permission away from the node"
    return path


def threads(pid: int) -> dict:
    """tid -> (name, policy, priority, reset on fork) of every thread of pid."""
    out = {}
    for task in Path(f"/proc/{pid}/task").iterdir():
        tid = int(task.name)
        try:
            name = (task / "comm").read_text().strip()
            policy = os.sched_getscheduler(tid)
            out[tid] = (name, policy & ~os.SCHED_RESET_ON_FORK, os.sched_getparam(tid).sched_priority,
                        bool(policy & os.SCHED_RESET_ON_FORK))
        except (FileNotFoundError, ProcessLookupError):
            pass   # a thread that ended meanwhile
    return out


def vm_locked_kb(pid: int) -> int:
    status = Path(f"/proc/{pid}/status").read_text()
    return int(re.search(r"^VmLck:\s+(\d+) kB", status, re.M).group(1))


def kv(status) -> dict:
    return {v.key: v.value for v in status.values}


def latest_status(diags, suffix):
    for d in reversed(diags):
        for s in d.status:
            if s.name.endswith(suffix):
                return s
    return None


# --- refused -----------------------------------------------------------------------------------
REFUSALS = {
    # no CAP_SYS_NICE and RLIMIT_RTPRIO 0: SCHED_FIFO refused
    "sched": (["setpriv", "--bounding-set=-sys_nice", "--inh-caps=-sys_nice", "--",
               "prlimit", "--rtprio=0", "--"],
              ["--realtime-priority", "50"],
              ["--realtime-priority 50", "SCHED_FIFO at priority 50", "EPERM",
               "RLIMIT_RTPRIO is 0", "lacks CAP_SYS_NICE", "ulimit -r 50", "limits.conf"]),
    # no CAP_IPC_LOCK and RLIMIT_MEMLOCK 64 KiB: mlockall refused
    "memlock": (["setpriv", "--bounding-set=-ipc_lock", "--inh-caps=-ipc_lock", "--",
                 "prlimit", "--memlock=65536", "--"],
                ["--realtime-priority", "50"],
                ["--realtime-priority 50", "mlockall(MCL_CURRENT | MCL_FUTURE)", "ENOMEM",
                 "RLIMIT_MEMLOCK is 64 KiB", "lacks CAP_IPC_LOCK", "ulimit -l", "limits.conf"]),
    # the parameter instead of the flag: the message names the parameter
    "parameter": (["setpriv", "--bounding-set=-sys_nice", "--inh-caps=-sys_nice", "--",
                   "prlimit", "--rtprio=0", "--"],
                  ["--ros-args", "-p", "realtime.priority:=30"],
                  ["parameter realtime.priority = 30", "SCHED_FIFO at priority 30", "EPERM"]),
}


@pytest.mark.parametrize("case", sorted(REFUSALS))
def test_realtime_not_permitted_stops_start_up_with_the_reason(node_process, case):
    wrapper, args, expect = REFUSALS[case]
    wrapper = [tool(w) if i == 0 or wrapper[i - 1] == "--" else w
               for i, w in enumerate(wrapper)]
    proc = node_process(*wrapper[1:], binary(), *args, executable=wrapper[0], name=NODE)
    code = proc.wait(timeout=30)
    assert code == 1, (code, proc.describe_output())
    line = next((ln for ln in proc.stderr().splitlines()
                 if ln.startswith("pta_walker: real-time mode")), None)
    assert line, proc.describe_output()
    for text in expect:
        assert text in line, (text, line)
    assert "ready:" not in proc.stdout() + proc.stderr(), "the node must not have started walking"


def test_realtime_priority_out_of_range_is_a_usage_error(node_process):
    for bad in ("0", "100", "high"):
        proc = node_process("--realtime-priority", bad, name=NODE)
        assert proc.wait(timeout=30) == 2, proc.describe_output()
        assert "--realtime-priority" in proc.stderr(), proc.stderr()
    proc = node_process("--ros-args", "-p", "realtime.priority:=100", name=NODE)
    assert proc.wait(timeout=30) == 1, proc.describe_output()
    assert "realtime.priority" in proc.stderr(), proc.stderr()


# --- granted -----------------------------------------------------------------------------------
def test_realtime_mode_puts_the_loop_and_the_receive_thread_on_fifo_with_memory_locked(
        ros, node_process):
    from diagnostic_msgs.msg import DiagnosticArray
    assert os.sched_get_priority_max(os.SCHED_FIFO) >= 20
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    proc = node_process("--realtime-priority", "20", name=NODE)
    proc.wait_for_output(r"real-time mode: control thread SCHED_FIFO 20", timeout=20)
    if not proc.running:
        pytest.fail("this machine does not permit SCHED_FIFO (root or CAP_SYS_NICE and a cgroup "
                    "with real-time CPU time are needed):\n" + proc.describe_output())
    ros.wait_for(lambda: latest_status(diags, ": control loop") is not None, 15.0,
                 what="a control loop diagnostic")
    t = threads(proc.pid)
    fifo = {tid: v for tid, v in t.items() if v[1] == os.SCHED_FIFO}
    # the control loop is the main thread (tid = pid); RustDDS's event loop one below
    # (threads it starts later, like the recorder, go back to SCHED_OTHER: reset on fork)
    assert t[proc.pid][1:] == (os.SCHED_FIFO, 20, True), t
    rx = [v for v in t.values() if v[0].startswith("RustDDS Partici")]
    assert rx and all(v[1:3] == (os.SCHED_FIFO, 19) for v in rx), t
    assert len(fifo) == 1 + len(rx), f"only those two on SCHED_FIFO: {t}"
    others = [v for v in t.values() if v[0] in ("ros-executor", "ros-log")]
    assert others and all(v[1] == os.SCHED_OTHER for v in others), t
    assert vm_locked_kb(proc.pid) > 10_000, "mlockall: VmLck"
    loop = kv(latest_status(diags, ": control loop"))
    assert loop["scheduling"] == "SCHED_FIFO 20", loop
    assert proc.stop() == 0, proc.describe_output()


def test_without_realtime_mode_nothing_is_fifo_or_locked(ros, node_process):
    from diagnostic_msgs.msg import DiagnosticArray
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    proc = node_process(name=NODE)
    ros.wait_for(lambda: latest_status(diags, ": control loop") is not None, 15.0,
                 what="a control loop diagnostic")
    t = threads(proc.pid)
    assert all(v[1] == os.SCHED_OTHER for v in t.values()), t
    assert vm_locked_kb(proc.pid) == 0
    assert kv(latest_status(diags, ": control loop"))["scheduling"] == "SCHED_OTHER"


# --- a flood ------------------------------------------------------------------------------------
def test_foot_pressure_flood_keeps_the_node_closed_loop(ros, node_process):
    """Both soles flooded as fast as rclpy publishes (several kHz, many samples per 200 Hz
    tick) for 6 s: the node stays closed loop all along -- every WalkState during the flood says
    sensors_live, no 'no fresh foot pressure' on /rosout, the walker diagnostic says 'closed
    loop' after it."""
    from diagnostic_msgs.msg import DiagnosticArray
    from pta_walker_msgs.msg import FootPressure, WalkState
    from rcl_interfaces.msg import Log
    proc = node_process("--ros-args", name=NODE)
    states = []
    ros.node.create_subscription(WalkState, f"{FQN}/state",
                                 lambda m: states.append((time.monotonic(), m)), DEEP)
    diags = ros.collect(DiagnosticArray, "/diagnostics", DEEP)
    logs = ros.collect(Log, "/rosout", ROSOUT)
    left = ros.node.create_publisher(FootPressure, "/foot_pressure/left", SENSOR)
    right = ros.node.create_publisher(FootPressure, "/foot_pressure/right", SENSOR)
    ros.wait_for_matched(left)
    ros.wait_for_matched(right)

    def msg(frame):
        m = FootPressure()
        m.header.frame_id = frame
        m.forces = [10.0 / 3] * 3
        return m
    ml, mr = msg("l_sole"), msg("r_sole")
    sent = 0

    def send(n):
        nonlocal sent
        for _ in range(n):
            left.publish(ml)
            right.publish(mr)
        sent += n
    # live first, at 200 Hz
    deadline = time.monotonic() + 15.0
    while not (states and states[-1][1].sensors_live):
        assert time.monotonic() < deadline, "sensors_live at 200 Hz"
        send(1)
        ros.spin_for(0.005)
    # the flood
    sent_before = sent
    t0 = time.monotonic()
    while time.monotonic() - t0 < 6.0:
        send(20)
        ros.executor.spin_once(timeout_sec=0)
    t1, t1_wall = time.monotonic(), time.time()
    flood = sent - sent_before
    # keep it live while the last states and diagnostics come in
    n_during = sum(1 for t, _ in states if t0 <= t <= t1)

    def after_flood():
        d = diags[-1] if diags else None
        return d is not None and d.header.stamp.sec + d.header.stamp.nanosec * 1e-9 > t1_wall
    deadline = time.monotonic() + 10.0
    while not after_flood():
        assert time.monotonic() < deadline, "a /diagnostics after the flood"
        send(1)
        ros.spin_for(0.005)
    inputs = latest_status(diags, ": inputs")
    during = [m for t, m in states if t0 <= t <= t1]
    # the flood was one: the node received more than 5 samples per sole per 200 Hz tick
    v = kv(inputs)
    got = min(int(v["/foot_pressure/left.received"]), int(v["/foot_pressure/right.received"]))
    rate = flood / (t1 - t0)
    loop = kv(latest_status(diags, ": control loop"))
    print(f"\nflood: {rate:.0f} samples/s per sole for {t1 - t0:.1f} s ({flood} each), "
          f"node received {got}, {n_during} WalkStates came meanwhile, "
          f"node loop: {loop['rate_achieved_hz']} Hz, "
          f"lateness max {loop['lateness_max_ms']} ms")
    # the flood was one
    assert got > 5 * 200 * (t1 - t0), (got, flood, t1 - t0)
    assert during, "WalkStates during the flood"
    assert all(m.sensors_live for m in during), \
        f"{sum(not m.sensors_live for m in during)} of {len(during)} states open loop"
    stale = [m.msg for m in logs if "no fresh foot pressure" in m.msg]
    assert not stale, stale
    walker = latest_status(diags, ": walker")
    assert walker.level == bytes([DIAG_OK]) and "closed loop" in walker.message, walker
    assert "/foot_pressure/left.superseded" in v, v
    assert proc.stop() == 0, proc.describe_output()
