#!/usr/bin/env python3
"""Touchdown latency of pta_walker next to a minimal rclpy relay (benches/latency/README.md).

What is measured: the wall time from publishing a foot-pressure sample that loads the swing sole
(an rclpy publisher in this process) to the arrival, in this process, of the first
pta_walker_msgs/msg/WalkState that reflects it. Both instants are taken with
time.monotonic_ns() in this process: t_pub just before Publisher.publish(), t_recv on entry to
the subscription callback (after rclpy has taken and deserialised the message).

Targets (each a separate process, started and stopped here, on its own ROS domain):
  node-contact-R    pta_walker at R Hz; event: the swing sole is loaded in mid swing,
                    reflected by WalkState.swing_contact = true (contact.min_swing_fraction 1.0:
                    no phase change, so the swing goes on and events repeat every few ticks)
  node-touchdown-R  pta_walker at R Hz; event: a real early touchdown, reflected by the end of
                    the single support (phase, step or phase_duration changes); the node re-plans
                    the next step in that tick
  relay-event-R     benches/latency/relay.py --mode event: decode, hysteresis, publish a WalkState
                    from the subscription callback; sensors streamed at R Hz
  relay-timer-R     relay.py --mode timer --rate R: the same, published on an rclpy timer at R Hz
                    (a fixed-rate loop like the node's)

Between events every sole keeps publishing at the control rate (stance loaded, swing unloaded),
so sensor data stays live; an event is fired at a random delay after the target is ready,
uniform over two control periods, so its phase against the target's tick grid is uniform.

Bounded: a per-event timeout (counted and reported), a timeout cap, an idle limit (no event
could be fired) and a wall-time limit per target. Exit status 0 when every target collected its events, 1 when one fell short, 2 when a
target did not start (its output is printed).
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import dataclasses
import gc
import json
import math
import os
import platform
import random
import struct
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "tests" / "python"))
import ros_harness  # noqa: E402  (importing it makes ROS discovery loopback-only)
from ros_harness import NodeProcess, acquire_domain_id  # noqa: E402

RATES = (200.0, 1000.0)

# Forces per sensor [N], 3 sensors per sole (toe_left, toe_right, heel). The robot weighs
# 2.055 kg = 20.2 N.
STANCE = (6.0, 6.0, 8.2)      # single support: the whole weight
HALF = (3.0, 3.0, 4.1)        # double support: half each
UNLOADED = (0.0, 0.0, 0.0)    # swing, in the air
TOUCH = (1.5, 1.5, 2.0)       # swing sole touching: 5 N, above touchdown_force (2 N)

# pta_walker_msgs/msg/WalkState constants
PHASE_SINGLE = 2
SUPPORT_BOTH, SUPPORT_LEFT, SUPPORT_RIGHT = 0, 1, 2


class StartFailure(RuntimeError):
    """A target process did not come up (or its topics never matched)."""


@dataclass
class Target:
    key: str
    kind: str            # node | relay
    event: str           # contact | touchdown
    rate: float          # control rate of the node / timer rate of the relay / sensor stream rate
    relay_mode: str = ""  # event | timer
    binary: str = ""     # node targets: this binary instead of --binary (--binary-b)
    label: str = ""      # its --label-b; the key is then "<target>@<label>"

    @property
    def period(self) -> float:
        return 1.0 / self.rate

    @property
    def ticked(self) -> bool:
        """Publishes on a fixed-rate grid (quantises latency by one period)."""
        return self.kind == "node" or self.relay_mode == "timer"

    def describe(self) -> str:
        if self.kind == "node":
            what = ("swing_contact" if self.event == "contact" else "early touchdown (phase change)")
            return f"pta_walker {self.rate:g} Hz, {what}" + (f" [{self.label}]" if self.label
                                                              else "")
        if self.relay_mode == "event":
            return f"rclpy relay, per sample (sensors at {self.rate:g} Hz)"
        return f"rclpy relay, timer {self.rate:g} Hz"


def all_targets() -> list[Target]:
    out = []
    for r in RATES:
        out.append(Target(f"node-contact-{r:g}", "node", "contact", r))
    for r in RATES:
        out.append(Target(f"node-touchdown-{r:g}", "node", "touchdown", r))
    for r in RATES:
        out.append(Target(f"relay-event-{r:g}", "relay", "contact", r, "event"))
    for r in RATES:
        out.append(Target(f"relay-timer-{r:g}", "relay", "contact", r, "timer"))
    return out


def with_binary_b(targets: list[Target], binary: str, label: str) -> list[Target]:
    """Each node target followed by the same target on `binary`, keyed "<key>@<label>", so that
    within a round the two binaries alternate."""
    out = []
    for t in targets:
        out.append(t)
        if t.kind == "node":
            out.append(dataclasses.replace(t, key=f"{t.key}@{label}", binary=binary, label=label))
    return out


def node_args(t: Target) -> list[str]:
    p = {
        "control.rate_hz": f"{t.rate:.1f}",
        "command.walk_on_start": "true",
    }
    # Start-up checks every walk cmd_vel may ask for (up to command.max_*) against the joint
    # limits and the ZMP: the maxima are lowered to the step the walk uses.
    if t.event == "contact":
        # A long single support in which a loaded swing sole never ends the swing.
        p.update({
            "gait.single_support_duration": "20.0",
            "gait.step_length": "0.05",
            "command.max_step_length": "0.05",
            "command.max_lateral_step": "0.0",
            "contact.min_swing_fraction": "1.0",
        })
    else:
        # Steps whose swing the touchdown ends a few tens of ms after lift-off (any time in the
        # swing counts: min_swing_fraction 0); a low apex and a short step keep the "higher
        # ground" each touchdown finds tiny (< 0.1 mm). Td = 0.4 s is about the shortest double
        # support whose weight shift keeps the model ZMP inside the soles.
        p.update({
            "gait.single_support_duration": "1.0",
            "gait.double_support_duration": "0.4",
            "gait.step_length": "0.01",
            "command.max_step_length": "0.01",
            "command.max_lateral_step": "0.0",
            "gait.swing_height": "0.005",
            "contact.min_swing_fraction": "0.0",
        })
    args = ["--ros-args"]
    for k, v in p.items():
        args += ["-p", f"{k}:={v}"]
    return args


def percentile(sorted_values: list, q: float) -> float:
    """Nearest-rank percentile (q in 0..100) of an ascending list."""
    if not sorted_values:
        return float("nan")
    k = max(0, math.ceil(q / 100.0 * len(sorted_values)) - 1)
    return sorted_values[min(k, len(sorted_values) - 1)]


def stats_ms(values_ns: list) -> dict:
    v = sorted(x / 1e6 for x in values_ns)
    if not v:
        return {"n": 0}
    return {
        "n": len(v), "min": v[0], "p50": percentile(v, 50), "p90": percentile(v, 90),
        "p99": percentile(v, 99), "max": v[-1], "mean": sum(v) / len(v),
    }


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def raw_header_stamp_ns(data: bytes) -> Optional[int]:
    """header.stamp of a CDR-serialised message that starts with a std_msgs/Header."""
    if len(data) < 12:
        return None
    fmt = "<iI" if data[1] & 1 else ">iI"
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nsec


@dataclass
class EventRecord:
    index: int
    t_pub: int            # monotonic ns, before publish()
    t_pub_wall: int       # CLOCK_REALTIME ns, right after t_pub
    t_recv: int = 0       # monotonic ns, on entry to the WalkState callback
    t_recv_wall: int = 0
    dds_received: int = 0  # rmw received_timestamp of that WalkState (system clock ns)
    stamp: int = 0        # WalkState.header.stamp (the node's tick time)
    reflected_by: str = ""
    timed_out: bool = False
    traj_recv: int = 0    # monotonic ns: arrival of the JointTrajectory window of the same tick
    traj_dds_received: int = 0  # its rmw received_timestamp (system clock ns)

    @property
    def latency(self) -> int:
        return self.t_recv - self.t_pub


@dataclass
class Result:
    target: Target
    domain_id: int
    events: list = field(default_factory=list)
    timeouts: int = 0
    states: int = 0
    state_gaps: int = 0          # consecutive states more than 1.5 periods apart (ticked targets)
    states_lost: int = 0         # jumps in the writer's sequence numbers: written, never taken
    largest_gap_ms: float = 0.0
    largest_gap_at_s: float = 0.0  # when it ended, seconds after the first WalkState
    diagnostics: dict = field(default_factory=dict)
    exit_code: Optional[int] = None
    wall_s: float = 0.0
    aborted: str = ""
    reflect_kinds: dict = field(default_factory=dict)
    loadavg: list = field(default_factory=list)   # 1-min load average at start and end
    cpu_percent: Optional[float] = None           # the target process, over its lifetime
    rss_kb: Optional[int] = None                  # its resident set at the end (VmRSS)
    rss_peak_kb: Optional[int] = None             # its peak resident set (VmHWM)
    probe_cpu_percent: Optional[float] = None     # this process, same interval


class Probe:
    """The measuring side for one target: sensor stream out, WalkState (+ trajectory) in."""

    def __init__(self, target: Target, domain_id: int, args):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from diagnostic_msgs.msg import DiagnosticArray
        from pta_walker_msgs.msg import FootPressure, WalkState
        from trajectory_msgs.msg import JointTrajectory

        self.t = target
        self.args = args
        self.FootPressure = FootPressure
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("latency_probe", context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        foot_qos = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT,
                              durability=DurabilityPolicy.VOLATILE,
                              history=HistoryPolicy.KEEP_LAST, depth=5)
        out_qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE,
                             history=HistoryPolicy.KEEP_LAST, depth=10)
        self.pubs = [self.node.create_publisher(FootPressure, f"foot_pressure/{s}", foot_qos)
                     for s in ("left", "right")]
        self.frames = ("l_sole", "r_sole")
        state_topic = "/pta_walker/state" if target.kind == "node" else "/latency_relay/state"
        self.inbox: list = []
        self.state_sub = self.node.create_subscription(
            WalkState, state_topic, self._on_state, out_qos)
        self.traj: list = []       # (stamp ns, recv monotonic ns, rmw received ns) per window
        self.diag: dict = {}
        self.diag_count = 0
        # the largest value of these over the run's 1 s diagnostics windows
        self.diag_max = {"lateness_p99_ms": 0.0, "lateness_max_ms": 0.0, "work_p99_ms": 0.0,
                         "work_max_ms": 0.0}
        self.traj_sub = self.diag_sub = None
        if target.kind == "node":
            # A reliable reader of the trajectory, as a joint_trajectory_controller would be;
            # raw: only the header stamp is read (no deserialisation cost here).
            self.traj_sub = self.node.create_subscription(
                JointTrajectory, "/joint_trajectory", self._on_traj, out_qos, raw=True)
            self.diag_sub = self.node.create_subscription(
                DiagnosticArray, "/diagnostics", self._on_diag, out_qos)
        self.load = [STANCE, STANCE]

    # --- callbacks: timestamp first, work later -------------------------------------------
    def _on_state(self, msg, info):
        self.inbox.append((time.monotonic_ns(), time.time_ns(), info["received_timestamp"],
                           info.get("publication_sequence_number"), msg))

    def _on_traj(self, data, info):
        now = time.monotonic_ns()
        s = raw_header_stamp_ns(data)
        if s is not None:
            self.traj.append((s, now, info["received_timestamp"]))

    def _on_diag(self, msg):
        values = {}
        for st in msg.status:
            for kv in st.values:
                values[kv.key] = kv.value
        self.diag = values
        self.diag_count += 1
        for k in self.diag_max:
            with contextlib.suppress(KeyError, ValueError):
                self.diag_max[k] = max(self.diag_max[k], float(values[k]))

    # --- helpers ---------------------------------------------------------------------------
    def spin(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=max(0.0, timeout))

    def publish_sole(self, i: int) -> int:
        m = self.FootPressure()
        now_wall = time.time_ns()
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(now_wall, 1_000_000_000)
        m.header.frame_id = self.frames[i]
        m.forces = list(self.load[i])
        t = time.monotonic_ns()
        self.pubs[i].publish(m)
        return t

    def wait_matched(self, proc: NodeProcess, timeout: float) -> None:
        """Both foot-pressure publishers matched by the target, our WalkState reader matched by
        its writer, and one WalkState received -- or StartFailure naming what is missing."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not proc.running:
                raise StartFailure(f"{self.t.key}: process exited with {proc.returncode} "
                                   f"during start-up\n{proc.describe_output()}")
            for i in (0, 1):
                self.publish_sole(i)  # keeps the target's sensor data live from the start
            self.spin(0.01)
            ok = (all(p.get_subscription_count() >= 1 for p in self.pubs)
                  and self.state_sub.get_publisher_count() >= 1 and self.inbox)
            if ok and (self.traj_sub is None or self.traj_sub.get_publisher_count() >= 1):
                return
        raise StartFailure(
            f"{self.t.key}: not matched after {timeout:.0f} s (foot_pressure readers "
            f"{[p.get_subscription_count() for p in self.pubs]}, WalkState writers "
            f"{self.state_sub.get_publisher_count()}, WalkState received {len(self.inbox)})\n"
            + proc.describe_output())

    def close(self) -> None:
        import rclpy
        with contextlib.suppress(Exception):
            self.executor.shutdown(timeout_sec=1.0)
        with contextlib.suppress(Exception):
            self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def desired_loads(s, event_side: Optional[int], landing_margin: float) -> list:
    """Sole loads following the target's phase: the stance sole carries the weight, the swing
    sole is unloaded, except while an event holds it down or when the swing lands on time."""
    if s is None or s.phase != PHASE_SINGLE or s.support == SUPPORT_BOTH:
        return [HALF, HALF]
    stance = 0 if s.support == SUPPORT_LEFT else 1
    swing = 1 - stance
    loads = [None, None]
    loads[stance] = STANCE
    landing = s.phase_duration > 0 and s.time_in_phase > s.phase_duration - landing_margin
    loads[swing] = TOUCH if (event_side == swing or landing) else UNLOADED
    return loads


def measure(t: Target, probe: Probe, proc: NodeProcess, res: Result, n_events: int,
            rng: random.Random, args) -> None:
    P = t.period
    ev_timeout_ns = int(args.event_timeout * 1e9)
    deadline = time.monotonic() + args.target_time_limit
    landing_margin = 0.5
    last = None              # latest WalkState
    last_stamp = None
    last_seq = None
    first_stamp = None
    sm = "idle"              # idle -> armed -> wait -> idle
    fire_at = 0.0
    ev: Optional[EventRecord] = None
    ev_side: Optional[int] = None
    ev_step = ev_dur = None
    last_event_step = None
    next_stream = time.monotonic()
    start = time.monotonic()
    progress = start         # when the last event was fired (or the measurement began)
    if probe.inbox:          # states from start-up: only the newest one counts, as the state
        last = probe.inbox[-1][-1]
        probe.inbox = []

    def ready(s) -> bool:
        if s is None or s.phase != PHASE_SINGLE or not s.sensors_live or s.swing_contact:
            return False
        if t.event == "contact":
            return s.phase_duration <= 0 or (
                0.2 < s.time_in_phase < s.phase_duration - landing_margin)
        return (s.step_index != last_event_step
                and s.time_in_phase < s.phase_duration - landing_margin)

    def reflected(s) -> str:
        if t.event == "contact":
            return "swing_contact" if s.swing_contact else ""
        if s.phase != PHASE_SINGLE:
            return s.phase_name or str(s.phase)
        if s.step_index != ev_step:
            return "step"
        if s.phase_duration < ev_dur - 1e-6:
            return "phase_duration"
        return ""

    def apply_loads(now_state) -> None:
        want = desired_loads(now_state, ev_side, landing_margin)
        for i in (0, 1):
            if want[i] != probe.load[i]:
                probe.load[i] = want[i]
                probe.publish_sole(i)

    while len(res.events) < n_events:
        now = time.monotonic()
        if now > deadline:
            res.aborted = f"wall-time limit {args.target_time_limit:.0f} s reached"
            break
        if not proc.running:
            res.aborted = f"process exited with {proc.returncode}"
            break
        if res.timeouts > args.max_timeouts:
            res.aborted = f"more than {args.max_timeouts} timeouts"
            break
        if now - progress > args.idle_limit:
            res.aborted = (f"no event could be fired for {args.idle_limit:g} s; last state: "
                           + (f"phase {last.phase_name!r}, sensors_live {last.sensors_live}, "
                              f"swing_contact {last.swing_contact}, time_in_phase "
                              f"{last.time_in_phase:.2f} s" if last is not None else "none"))
            break
        # the sensor stream, one sample per sole per period
        if now >= next_stream:
            for i in (0, 1):
                probe.publish_sole(i)
            next_stream += P
            if now - next_stream > P:
                next_stream = now + P
        if sm == "armed" and now >= fire_at:
            if ready(last):
                ev_side = 1 if last.support == SUPPORT_LEFT else 0
                ev_step, ev_dur = last.step_index, last.phase_duration
                probe.load[ev_side] = TOUCH
                t_pub = probe.publish_sole(ev_side)
                ev = EventRecord(len(res.events), t_pub, time.time_ns())
                sm = "wait"
                progress = now
            else:
                sm = "idle"
        if sm == "wait" and time.monotonic_ns() - ev.t_pub > ev_timeout_ns:
            res.timeouts += 1
            ev.timed_out = True
            sm, ev_side, ev = "idle", None, None
            apply_loads(last)
        wake = next_stream
        if sm == "armed":
            wake = min(wake, fire_at)
        probe.spin(min(wake - time.monotonic(), 0.005))
        inbox, probe.inbox = probe.inbox, []
        for t_recv, t_recv_wall, dds_rx, seq, s in inbox:
            res.states += 1
            st = stamp_ns(s.header.stamp)
            first_stamp = st if first_stamp is None else first_stamp
            if seq is not None:
                if last_seq is not None and seq > last_seq + 1:
                    res.states_lost += seq - last_seq - 1
                last_seq = seq
            if t.ticked and last_stamp is not None:
                gap = (st - last_stamp) / 1e9
                if gap > 1.5 * P:
                    res.state_gaps += 1
                    if gap * 1e3 > res.largest_gap_ms:
                        res.largest_gap_ms = gap * 1e3
                        res.largest_gap_at_s = (st - first_stamp) / 1e9
            last_stamp = st
            last = s
            if sm == "wait" and t_recv > ev.t_pub:
                kind = reflected(s)
                if kind:
                    ev.t_recv, ev.t_recv_wall, ev.dds_received, ev.stamp = (
                        t_recv, t_recv_wall, dds_rx, st)
                    ev.reflected_by = kind
                    res.reflect_kinds[kind] = res.reflect_kinds.get(kind, 0) + 1
                    res.events.append(ev)
                    if t.event == "touchdown":
                        last_event_step = ev_step
                    sm, ev_side, ev = "idle", None, None
            if sm == "idle" and ready(s):
                fire_at = time.monotonic() + args.min_gap + rng.uniform(0.0, 2.0 * P)
                sm = "armed"
            apply_loads(s)
    res.wall_s = time.monotonic() - start


def final_diagnostics(probe: Probe, timeout: float) -> dict:
    """The node's /diagnostics published after the measurement (bounded wait)."""
    seen = probe.diag_count
    deadline = time.monotonic() + timeout
    while probe.diag_count <= seen and time.monotonic() < deadline:
        for i in (0, 1):
            probe.publish_sole(i)
        probe.spin(0.01)
    keys = ("rate_achieved_hz", "ticks_total", "missed_total", "overruns_total",
            "trajectory_refused", "early_touchdowns", "synchronous_searches",
            "accepted_pressure", "clamped_setpoints", "unreachable_setpoints", "steps_total")
    out = {k: probe.diag[k] for k in keys if k in probe.diag}
    out.update({f"max_window_{k}": v for k, v in probe.diag_max.items()})
    return out


def loadavg() -> float:
    try:
        return float(Path("/proc/loadavg").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return float("nan")


def cpu_seconds(pid: int) -> Optional[float]:
    """utime + stime of a process (and its waited-for children) from /proc."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return sum(int(x) for x in fields[11:15]) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def rss_kb(pid: int) -> tuple[Optional[int], Optional[int]]:
    """(VmRSS, VmHWM) of a process in kB, from /proc."""
    got = {}
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                got[key] = int(value.split()[0])
    except (OSError, ValueError, IndexError):
        pass
    return got.get("VmRSS"), got.get("VmHWM")


def run_target(t: Target, n_events: int, args, rng: random.Random, log_dir: Path) -> Result:
    with acquire_domain_id() as lease:
        res = Result(t, lease.domain_id)
        res.loadavg.append(loadavg())
        env = {"ROS_DOMAIN_ID": str(lease.domain_id), "RUST_LOG": None}
        if t.kind == "node":
            proc = NodeProcess(node_args(t), executable=t.binary or args.binary, env=env,
                               log_dir=log_dir, name=t.key)
        else:
            rargs = [str(HERE / "relay.py"), "--mode", t.relay_mode, "--rate", f"{t.rate:g}",
                     "--stance", "left"]
            proc = NodeProcess(rargs, executable=sys.executable, env=env, log_dir=log_dir,
                               name=t.key)
        probe = None
        try:
            proc.start()
            started = time.monotonic()
            own0 = sum(os.times()[:2])
            probe = Probe(t, lease.domain_id, args)
            probe.wait_matched(proc, args.start_timeout)
            # No cyclic garbage collection while measuring: a full collection over the ~10^5
            # objects a long run holds stalls this process for tens of ms, the WalkState
            # reader's keep-last-10 history then overflows (gaps) and latencies grow by the
            # stall. Nothing measured here creates reference cycles; collect between targets.
            gc.collect()
            gc.disable()
            try:
                measure(t, probe, proc, res, n_events, rng, args)
            finally:
                gc.enable()
            if t.kind == "node":
                res.diagnostics = final_diagnostics(probe, 2.5)
                res.diagnostics["trajectory_windows_received"] = len(probe.traj)
                # the trajectory window of the reflecting tick (same header stamp)
                by_stamp = {}
                for s, r, rx in probe.traj:
                    by_stamp.setdefault(s, (r, rx))
                for e in res.events:
                    e.traj_recv, e.traj_dds_received = by_stamp.get(e.stamp, (0, 0))
        finally:
            if proc.running:
                cpu = cpu_seconds(proc.pid)
                if cpu is not None:
                    res.cpu_percent = 100.0 * cpu / (time.monotonic() - started)
                res.rss_kb, res.rss_peak_kb = rss_kb(proc.pid)
                res.probe_cpu_percent = (100.0 * (sum(os.times()[:2]) - own0)
                                         / (time.monotonic() - started))
            if probe is not None:
                probe.close()
            res.exit_code = proc.stop(timeout=5.0)
            res.loadavg.append(loadavg())
        if res.exit_code not in (0, None):
            res.aborted = (res.aborted + "; " if res.aborted else "") + (
                f"exit status {res.exit_code} after SIGTERM")
        return res


def summarize(results: list[Result]) -> list[dict]:
    rows = []
    by_key: dict = {}
    for r in results:
        by_key.setdefault(r.target.key, []).append(r)
    for key, rs in by_key.items():
        t = rs[0].target
        evs = [e for r in rs for e in r.events]
        lat = stats_ms([e.latency for e in evs])
        after_tick = stats_ms([e.t_recv_wall - e.stamp for e in evs])
        dds = stats_ms([e.dds_received - e.t_pub_wall for e in evs if e.dds_received])
        traj = stats_ms([e.traj_recv - e.t_pub for e in evs if e.traj_recv])
        traj_dds = stats_ms([e.traj_dds_received - e.t_pub_wall for e in evs
                             if e.traj_dds_received])
        row = {
            "target": key, "what": t.describe(), "rate_hz": t.rate,
            "tick_ms": 1e3 / t.rate if t.ticked else None,
            "events": len(evs), "timeouts": sum(r.timeouts for r in rs),
            "latency_ms": lat, "tick_to_arrival_ms": after_tick, "to_dds_reception_ms": dds,
            "trajectory_ms": traj, "trajectory_at_dds_reception_ms": traj_dds,
            "states": sum(r.states for r in rs), "state_gaps": sum(r.state_gaps for r in rs),
            "states_lost": sum(r.states_lost for r in rs),
            "largest_gap_ms": max(r.largest_gap_ms for r in rs),
            "largest_gap_at_s": [r.largest_gap_at_s for r in rs],
            "reflected_by": {}, "aborted": [r.aborted for r in rs if r.aborted],
            "exit_codes": [r.exit_code for r in rs], "domains": [r.domain_id for r in rs],
            "wall_s": sum(r.wall_s for r in rs), "diagnostics": [r.diagnostics for r in rs],
            "loadavg": [r.loadavg for r in rs],
            "cpu_percent": [r.cpu_percent for r in rs],
            "rss_kb": [r.rss_kb for r in rs], "rss_peak_kb": [r.rss_peak_kb for r in rs],
            "probe_cpu_percent": [r.probe_cpu_percent for r in rs],
        }
        for r in rs:
            for k, v in r.reflect_kinds.items():
                row["reflected_by"][k] = row["reflected_by"].get(k, 0) + v
        rows.append(row)
    return rows


def fmt(x, digits=2) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def table(rows: list[dict]) -> str:
    """The main table: latency from publishing the touchdown sample to the arrival of the first
    WalkState reflecting it."""
    lines = ["| target | rate [Hz] | tick [ms] | events | timeouts | min [ms] | p50 [ms] "
             "| p99 [ms] | max [ms] |", "|" + "---|" * 9]
    for r in rows:
        lat = r["latency_ms"]
        lines.append(
            f"| {r['what']} | {r['rate_hz']:g} | {fmt(r['tick_ms'])} | {r['events']} "
            f"| {r['timeouts']} | {fmt(lat.get('min'))} | {fmt(lat.get('p50'))} "
            f"| {fmt(lat.get('p99'))} "
            f"| {fmt(lat.get('max'))} |")
    return "\n".join(lines)


def decomposition(rows: list[dict]) -> str:
    """Where the time goes, for the same events: the WalkState at DDS reception in this process
    (rmw received_timestamp, before rclpy dispatches the callback; system clock), from the tick
    that published it (its header stamp) to its arrival, and the JointTrajectory window of that
    tick at DDS reception (published just before the WalkState)."""
    def pair(d):
        return f"{fmt(d.get('p50'))} / {fmt(d.get('p99'))}" if d.get("n") else "-"
    lines = ["| target | at DDS reception p50 / p99 [ms] | tick stamp → arrival p50 / p99 [ms] "
             "| trajectory window at DDS reception p50 / p99 [ms] | WalkState gaps / lost "
             "| target CPU |",
             "|" + "---|" * 6]
    for r in rows:
        cpu = [c for c in r["cpu_percent"] if c is not None]
        lines.append(
            f"| {r['what']} | {pair(r['to_dds_reception_ms'])} | {pair(r['tick_to_arrival_ms'])} "
            f"| {pair(r['trajectory_at_dds_reception_ms'])} "
            f"| {r['state_gaps']} / {r.get('states_lost', '?')} of {r['states']} "
            f"| {fmt(sum(cpu) / len(cpu), 0) + ' %' if cpu else '-'} |")
    return "\n".join(lines)


def comparison(rows: list[dict], label_a: str) -> str:
    """--binary-b: each node target next to the same target on the second binary."""
    by_key = {r["target"]: r for r in rows}

    def mean(xs):
        xs = [x for x in xs if x is not None]
        return sum(xs) / len(xs) if xs else None

    lines = ["| target | binary | events | p50 [ms] | p99 [ms] | max [ms] | node CPU "
             "| RSS end / peak [MB] |", "|" + "---|" * 8]
    for r in rows:
        if "@" in r["target"] or r["tick_ms"] is None or r["target"].startswith("relay"):
            continue
        pair = [(label_a, r)] + [(k.split("@", 1)[1], v) for k, v in by_key.items()
                                 if k.startswith(r["target"] + "@")]
        for label, x in pair:
            lat, cpu = x["latency_ms"], mean(x["cpu_percent"])
            rss, peak = mean(x.get("rss_kb", [])), mean(x.get("rss_peak_kb", []))
            lines.append(
                f"| {r['target']} | {label} | {x['events']} | {fmt(lat.get('p50'))} "
                f"| {fmt(lat.get('p99'))} | {fmt(lat.get('max'))} "
                f"| {fmt(cpu, 1) + ' %' if cpu is not None else '-'} "
                f"| {fmt(rss / 1024 if rss else None, 1)} / "
                f"{fmt(peak / 1024 if peak else None, 1)} |")
    return "\n".join(lines)


def health(rows: list[dict]) -> str:
    out = []
    for r in rows:
        bits = [f"{r['target']}: {r['states']} states, {r['state_gaps']} gaps, "
                f"{r.get('states_lost', '?')} lost (sequence-number jumps)"
                + (f" (largest {r['largest_gap_ms']:.1f} ms, ending "
                   f"{r.get('largest_gap_at_s')} s after the first)" if r["state_gaps"] else "")
                + f", reflected by {r['reflected_by']}, exit {r['exit_codes']}, "
                f"target CPU {[fmt(c, 0) + ' %' for c in r['cpu_percent']]}, "
                f"RSS end/peak {[f'{(a or 0) / 1024:.1f}/{(b or 0) / 1024:.1f} MB' for a, b in zip(r.get('rss_kb', []), r.get('rss_peak_kb', []))]}, "
                f"harness CPU {[fmt(c, 0) + ' %' for c in r['probe_cpu_percent']]}, "
                f"load average {r['loadavg']}"]
        if r["to_dds_reception_ms"].get("n"):
            d = r["to_dds_reception_ms"]
            bits.append(f"to DDS reception p50 {d['p50']:.2f} / p99 {d['p99']:.2f} ms")
        for d in r["diagnostics"]:
            if d:
                bits.append("node: " + ", ".join(f"{k}={v}" for k, v in d.items()))
        if r["aborted"]:
            bits.append("ABORTED: " + "; ".join(r["aborted"]))
        out.append("; ".join(bits))
    return "\n".join(out)


def machine() -> str:
    cpu = ""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return (f"{os.cpu_count()} cores ({cpu}), {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}, loopback only "
            f"(ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')}), "
            f"RMW {os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp (default)')}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="targets: " + ", ".join(t.key for t in all_targets()))
    ap.add_argument("--events", type=int, default=500, help="events per target (default 500)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="split the events of every target over this many rounds, the targets "
                         "alternating within each round (default 1)")
    ap.add_argument("--only", default="", help="comma-separated target keys (default: all)")
    ap.add_argument("--binary", default=str(Path(os.environ.get("PTA_WALKER_BIN") or
                                                 REPO / "target" / "release" / "pta_walker")))
    ap.add_argument("--binary-b", metavar="PATH",
                    help="a second pta_walker binary: every node target is also run on it, as "
                         "<target>@<label-b>, alternating with the first within each round; "
                         "adds a comparison table")
    ap.add_argument("--label-b", default="b", help="name of --binary-b in target keys (default b)")
    ap.add_argument("--label", default="primary",
                    help="name of --binary in the comparison table (default primary)")
    ap.add_argument("--out", default=str(REPO / "target" / "latency"),
                    help="directory for events.csv, summary.json, table.md and process logs")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--event-timeout", type=float, default=1.0,
                    help="seconds until an event counts as timed out (default 1)")
    ap.add_argument("--max-timeouts", type=int, default=25, help="per target and round")
    ap.add_argument("--min-gap", type=float, default=0.01,
                    help="seconds from 'ready' to the next event, plus U(0, 2 periods)")
    ap.add_argument("--start-timeout", type=float, default=30.0)
    ap.add_argument("--idle-limit", type=float, default=30.0,
                    help="give a target up when no event could be fired for this long [s]")
    ap.add_argument("--target-time-limit", type=float, default=600.0,
                    help="wall-time limit per target and round [s]")
    ap.add_argument("--sched", choices=("other", "fifo"), default="other",
                    help="fifo: run this harness and (inherited) every target process under "
                         "SCHED_FIFO at --priority, as a robot would run its control loop; "
                         "default: the normal time-sharing scheduler")
    ap.add_argument("--priority", type=int, default=40, help="SCHED_FIFO priority (1..99)")
    ap.add_argument("--table-from", metavar="SUMMARY_JSON",
                    help="print the tables of an earlier run's summary.json and exit")
    args = ap.parse_args(argv)
    if args.table_from:
        data = json.loads(Path(args.table_from).read_text())
        print(f"machine: {data['meta']['machine']}; scheduling: "
              f"{data['meta'].get('sched', 'other')}; command: {data['meta']['command']}\n")
        text = table(data["rows"]) + "\n\n" + decomposition(data["rows"])
        if data["meta"].get("binary_b"):
            text += "\n\n" + comparison(data["rows"], data["meta"].get("label", "primary"))
        print(text + "\n\n" + health(data["rows"]))
        return 0

    targets = all_targets()
    if args.only:
        want = [k.strip() for k in args.only.split(",") if k.strip()]
        unknown = sorted(set(want) - {t.key for t in targets})
        if unknown:
            ap.error(f"unknown targets {unknown}; known: {[t.key for t in targets]}")
        targets = [t for t in targets if t.key in want]
    if args.events < 1 or args.rounds < 1:
        ap.error("--events and --rounds must be >= 1")
    if any(t.kind == "node" for t in targets) and not os.access(args.binary, os.X_OK):
        print(f"error: node binary {args.binary} missing or not executable "
              "(build it: cargo build --release, or bash tests/run_all.sh)", file=sys.stderr)
        return 2
    if args.binary_b:
        if not os.access(args.binary_b, os.X_OK):
            print(f"error: --binary-b {args.binary_b} missing or not executable", file=sys.stderr)
            return 2
        if not args.label_b or any(c in args.label_b for c in "@, /"):
            ap.error("--label-b must be non-empty, without '@', ',', '/' or spaces")
        targets = with_binary_b(targets, str(Path(args.binary_b).resolve()), args.label_b)

    if args.sched == "fifo":
        # Set before any thread or child exists: DDS threads and the target processes inherit it.
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.priority))
        except (PermissionError, OSError) as e:
            print(f"error: cannot switch to SCHED_FIFO ({e}); run as root or without --sched",
                  file=sys.stderr)
            return 2
    out = Path(args.out)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    run_dir = out / stamp
    run_dir.mkdir(parents=True, exist_ok=True)
    rng = random.Random(args.seed)
    print(f"latency harness: {len(targets)} targets x {args.events} events "
          f"({args.rounds} round(s)), scheduling {args.sched}; machine: {machine()}", flush=True)
    print(f"output: {run_dir}", flush=True)

    results: list[Result] = []
    per_round = [args.events // args.rounds + (1 if i < args.events % args.rounds else 0)
                 for i in range(args.rounds)]
    t_start = time.monotonic()
    try:
        for rnd, n in enumerate(per_round):
            for t in targets:
                print(f"[round {rnd + 1}/{args.rounds}] {t.key}: {n} events ...", end="",
                      flush=True)
                r = run_target(t, n, args, rng, run_dir / "logs")
                results.append(r)
                lat = stats_ms([e.latency for e in r.events])
                print(f" {len(r.events)} in {r.wall_s:.1f} s, p50 {fmt(lat.get('p50'))} ms, "
                      f"p99 {fmt(lat.get('p99'))} ms, timeouts {r.timeouts}"
                      + (f"  ABORTED: {r.aborted}" if r.aborted else ""), flush=True)
    except StartFailure as e:
        print(f"\nerror: a target did not start: {e}", file=sys.stderr)
        return 2

    with open(run_dir / "events.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["target", "round", "index", "latency_ns", "t_pub_mono_ns", "t_recv_mono_ns",
                    "t_pub_wall_ns", "t_recv_wall_ns", "dds_received_ns", "state_stamp_ns",
                    "trajectory_recv_mono_ns", "trajectory_dds_received_ns", "reflected_by"])
        rounds_seen: dict = {}
        for r in results:
            rnd = rounds_seen.get(r.target.key, 0)
            rounds_seen[r.target.key] = rnd + 1
            for e in r.events:
                w.writerow([r.target.key, rnd, e.index, e.latency, e.t_pub, e.t_recv,
                            e.t_pub_wall, e.t_recv_wall, e.dds_received, e.stamp, e.traj_recv,
                            e.traj_dds_received, e.reflected_by])
    rows = summarize(results)
    meta = {"machine": machine(), "command": " ".join(["benches/latency/run", *sys.argv[1:]]),
            "events_per_target": args.events, "rounds": args.rounds, "seed": args.seed,
            "sched": args.sched, "binary": args.binary, "label": args.label,
            "binary_b": args.binary_b, "label_b": args.label_b if args.binary_b else None,
            "wall_s": time.monotonic() - t_start, "node_args": {
                t.key: node_args(t) for t in targets if t.kind == "node"}}
    (run_dir / "summary.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    text = table(rows) + "\n\n" + decomposition(rows)
    if args.binary_b:
        text += "\n\n" + comparison(rows, args.label)
    (run_dir / "table.md").write_text(
        f"machine: {meta['machine']}\nscheduling: {args.sched}\n\n{text}\n\n{health(rows)}\n")
    print()
    print(text)
    print()
    print(health(rows))
    print(f"\nmachine: {machine()}; total {meta['wall_s']:.0f} s; files in {run_dir}")
    short = [r["target"] for r in rows if r["events"] < args.events]
    if short:
        print(f"incomplete: {short}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
