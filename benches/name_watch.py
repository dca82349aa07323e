#!/usr/bin/env python3
"""How fast the node reports another node with its name, and what the check costs it.

    .venv/bin/python benches/name_watch.py [--rounds 10] [--binary target/release/pta_walker]

A harness, not a test (no assertions on time). Starts the release binary on a leased ROS
domain over loopback and, each round, after a random pause (so rounds do not fall into step
with the node's 1 Hz check):
  - new participant: a new rclpy context with a node /pta_walker; the time from creating it to
    the node's ERROR on /rosout, and from shutting that context down to the INFO;
  - existing participant: a node /pta_walker added to the harness's own context; the same two
    times (the announcement changes; no DDS discovery needed).
With --kill, once at the end: a separate rclpy process and a second pta_walker, each with the
name, killed with SIGKILL; the time until the node says it left (the participant's DDS lease).
It also collects `check_ms` of the node's `node name` status in /diagnostics (what the check
cost the control thread), with and without a duplicate present.
"""
import argparse
import os
import random
import signal
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

from ros_harness import NodeProcess, RosSession, acquire_domain_id  # noqa: E402

STATUS = "/pta_walker: node name"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--binary", default=None, help="default: $PTA_WALKER_BIN or the release build")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--kill", action="store_true", help="also time SIGKILLed duplicates")
    a = ap.parse_args()
    random.seed(a.seed)

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    deep = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
    rosout = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)

    times = {k: ([], []) for k in ("new participant", "existing participant",
                                   "SIGKILLed rclpy process", "SIGKILLed pta_walker process")}
    with acquire_domain_id() as lease:
        os.environ["ROS_DOMAIN_ID"] = str(lease.domain_id)
        ros = RosSession(lease.domain_id)
        logs = ros.collect(Log, "/rosout", rosout)
        diags = ros.collect(DiagnosticArray, "/diagnostics", deep)
        node = NodeProcess(["--ros-args"], executable=a.binary, name="pta_walker").start()
        try:
            ros.wait_for(lambda: any("running at" in m.msg for m in logs), 30.0,
                         what="the node running")

            def timed(make, remove, kind):
                ros.spin_for(random.uniform(0.0, 1.0))
                n0 = len(logs)
                t = time.monotonic()
                handle = make()
                ros.wait_for(lambda: any(m.level == 40 and "another node named" in m.msg
                                         for m in logs[n0:]), 30.0, what="the ERROR")
                times[kind][0].append(time.monotonic() - t)
                ros.spin_for(random.uniform(0.0, 1.0))
                n1 = len(logs)
                t = time.monotonic()
                remove(handle)
                ros.wait_for(lambda: any("has left the ROS graph" in m.msg
                                         for m in logs[n1:]), 90.0, what="the INFO")
                times[kind][1].append(time.monotonic() - t)

            def new_node():
                n = rclpy.create_node("pta_walker", context=ros.context)
                ros.executor.add_node(n)
                return n

            def drop_node(n):
                ros.executor.remove_node(n)
                n.destroy_node()

            def new_context():
                ctx = rclpy.Context()
                rclpy.init(context=ctx, domain_id=lease.domain_id)
                return ctx, rclpy.create_node("pta_walker", context=ctx)

            def drop_context(h):
                ctx, n = h
                n.destroy_node()
                rclpy.try_shutdown(context=ctx)

            for _ in range(a.rounds):
                timed(new_context, drop_context, "new participant")
                timed(new_node, drop_node, "existing participant")
            if a.kill:
                child = ("import rclpy, time; rclpy.init(); rclpy.create_node('pta_walker'); "
                         "time.sleep(600)")
                for label, args, exe in (("rclpy process", ["-c", child], sys.executable),
                                         ("pta_walker process", ["--ros-args"], a.binary)):
                    proc = []
                    timed(lambda: proc.append(NodeProcess(args, executable=exe,
                                                          name="dup").start()),
                          lambda _: proc[0].stop(sig=signal.SIGKILL), f"SIGKILLed {label}")
        finally:
            node.stop()
            ros.close()

    print(f"{a.rounds} rounds, load average {os.getloadavg()[0]:.1f}")
    for kind, (up, down) in times.items():
        if not up:
            continue
        print(f"{kind:22s} appear -> ERROR: median {statistics.median(up):.2f} s, "
              f"max {max(up):.2f} s; leave -> INFO: median {statistics.median(down):.2f} s, "
              f"max {max(down):.2f} s")
    for present in (False, True):
        ms = sorted(float(s_kv["check_ms"]) for arr in diags for s in arr.status
                    if s.name == STATUS
                    for s_kv in [{v.key: v.value for v in s.values}]
                    if (s_kv["duplicates"] != "0") == present)
        if ms:
            print(f"check_ms {'with' if present else 'without'} a duplicate: n={len(ms)} "
                  f"median {statistics.median(ms):.3f} p90 {ms[int(0.9 * (len(ms) - 1))]:.3f} "
                  f"max {ms[-1]:.3f}")


if __name__ == "__main__":
    main()
