"""The control loop's rate and lateness with CPU contention, with and without real-time mode.

A benchmark, not a test (README, "Real-time mode"). For each rate (200 Hz, 1 kHz) and each mode
(the normal scheduler; --realtime-priority P) it starts the release binary, lets it settle,
starts one busy loop per CPU (`python3 -c 'while 1: pass'`, pinned, normal priority), and for
--seconds reads:

- the node's own view, from its 1 Hz /diagnostics windows: achieved rate (ticks / seconds),
  tick lateness (wake-up after the tick's deadline) p50 (median of the windows' medians), p99
  (the worst window's p99), max, and missed ticks (grid points skipped);
- an rclpy subscriber's view of ~/state (one per tick, stamped with the tick's time): the
  arrival's delay after the stamp, p50 / p99 / max over all messages, and the longest gap
  between two arrivals. The subscriber (and its DDS threads) runs on SCHED_FIFO (70, below the node's 80 and 79) in every mode
  when it may, so that it is not the one starved (it says so when it may not); the node and the
  busy loops are started on the normal scheduler.

Usage: benches/rt/run [--seconds 30] [--priority 80] [--rates 200,1000] [--busy N]
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "python"))

import rclpy  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from ros_harness import DEFAULT_NODE_BINARY, acquire_domain_id  # noqa: E402

# children start on the normal scheduler whatever this process runs on
NORMAL = ["chrt", "--other", "0"]
DEEP = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def stamp_s(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def quantile(v, q):
    if not v:
        return float("nan")
    s = sorted(v)
    return s[min(len(s) - 1, max(0, int(q * len(s) + 0.999999) - 1))]


def kv(status) -> dict:
    return {x.key: x.value for x in status.values}


def run_one(binary, rate, priority, seconds, busy, domain):
    from diagnostic_msgs.msg import DiagnosticArray
    from pta_walker_msgs.msg import WalkState
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    args = NORMAL + [str(binary)]
    if priority:
        args += ["--realtime-priority", str(priority)]
    args += ["--ros-args", "-p", f"control.rate_hz:={float(rate)}"]
    log = tempfile.TemporaryFile()
    node = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    n = rclpy.create_node("rt_bench", context=ctx)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(n)
    arrivals = []       # (arrival wall s, stamp s)
    windows = []        # control loop diagnostic values
    measuring = [False]

    def on_state(m):
        if measuring[0]:
            arrivals.append((time.time(), stamp_s(m.header.stamp)))

    def on_diag(d):
        if not measuring[0]:
            return
        for s in d.status:
            if s.name.endswith(": control loop"):
                windows.append(kv(s))
    n.create_subscription(WalkState, "/pta_walker/state", on_state, DEEP)
    n.create_subscription(DiagnosticArray, "/diagnostics", on_diag, DEEP)
    hogs = []
    try:
        deadline = time.monotonic() + 20
        while not arrivals and time.monotonic() < deadline:
            measuring[0] = True
            ex.spin_once(timeout_sec=0.05)
        if not arrivals:
            log.seek(0)
            raise RuntimeError("no ~/state from the node:\n" + log.read().decode(errors="replace"))
        ex.spin_once(timeout_sec=2.0)       # settle
        arrivals.clear()
        windows.clear()
        for cpu in range(busy):
            hogs.append(subprocess.Popen(
                NORMAL + [sys.executable, "-c",
                 f"import os; os.sched_setaffinity(0, {{{cpu % os.cpu_count()}}})\nwhile 1: pass"]))
        t0 = time.monotonic()
        while time.monotonic() - t0 < seconds:
            ex.spin_once(timeout_sec=0.05)
        measuring[0] = False
    finally:
        for h in hogs:
            h.kill()
            h.wait()
        node.send_signal(signal.SIGTERM)
        try:
            node.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(node.pid, signal.SIGKILL)
            node.wait()
        ex.shutdown()
        n.destroy_node()
        rclpy.shutdown(context=ctx)
    log.seek(0)
    out = log.read().decode(errors="replace")
    summary = next((ln for ln in out.splitlines() if "shutting down on" in ln), "")
    ticks = sum(int(w["window_ticks"]) for w in windows)
    secs = sum(float(w["window_s"]) for w in windows)
    delays = [(a - s) * 1e3 for a, s in arrivals]
    gaps = [(b[0] - a[0]) * 1e3 for a, b in zip(arrivals, arrivals[1:])]
    return {
        "rate_hz": rate,
        "mode": f"SCHED_FIFO {priority}" if priority else "normal",
        "scheduling": windows[-1]["scheduling"] if windows else "?",
        "windows": len(windows),
        "achieved_hz": ticks / secs if secs else float("nan"),
        "late_p50_ms": quantile([float(w["lateness_p50_ms"]) for w in windows], 0.5),
        "late_p99_ms": max((float(w["lateness_p99_ms"]) for w in windows), default=float("nan")),
        "late_max_ms": max((float(w["lateness_max_ms"]) for w in windows), default=float("nan")),
        "missed": sum(int(w["window_missed"]) for w in windows),
        "sub_p50_ms": quantile(delays, 0.5),
        "sub_p99_ms": quantile(delays, 0.99),
        "sub_max_ms": max(delays, default=float("nan")),
        "sub_max_gap_ms": max(gaps, default=float("nan")),
        "sub_msgs": len(arrivals),
        "node_summary": summary.split("]: ", 1)[-1],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--priority", type=int, default=80)
    ap.add_argument("--rates", default="200,1000")
    ap.add_argument("--sub-priority", type=int, default=70,
                    help="SCHED_FIFO priority of the measuring subscriber (below the node's)")
    ap.add_argument("--busy", type=int, default=os.cpu_count(), help="busy loops (one per CPU)")
    ap.add_argument("--binary", default=os.environ.get("PTA_WALKER_BIN") or DEFAULT_NODE_BINARY)
    ap.add_argument("--json", help="write the results here too")
    a = ap.parse_args()
    try:
        # inherited by rclpy's DDS threads; the node and the busy loops are started through
        # `chrt --other 0` (NORMAL), so they begin on the normal scheduler
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(a.sub_priority))
        me = f"subscriber on SCHED_FIFO {a.sub_priority}"
    except PermissionError:
        me = "subscriber on the normal scheduler (SCHED_FIFO not permitted)"
    print(f"{os.cpu_count()} CPUs, {a.busy} busy loops, {a.seconds:.0f} s per run, {me}, "
          f"load average {os.getloadavg()[0]:.1f} before", flush=True)
    results = []
    with acquire_domain_id() as lease:
        for rate in [int(r) for r in a.rates.split(",")]:
            for prio in (0, a.priority):
                r = run_one(a.binary, rate, prio, a.seconds, a.busy, lease.domain_id)
                results.append(r)
                print(json.dumps(r), flush=True)
    print()
    print("| rate | scheduling | achieved | lateness p50 / p99 / max [ms] | missed ticks "
          "| ~/state at a subscriber: delay p50 / p99 / max, longest gap [ms] |")
    print("|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r['rate_hz']} Hz | {r['scheduling']} | {r['achieved_hz']:.1f} Hz "
              f"| {r['late_p50_ms']:.3f} / {r['late_p99_ms']:.2f} / {r['late_max_ms']:.2f} "
              f"| {r['missed']} | {r['sub_p50_ms']:.2f} / {r['sub_p99_ms']:.2f} / "
              f"{r['sub_max_ms']:.1f}, {r['sub_max_gap_ms']:.1f} |")
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
