#!/usr/bin/env python3
"""The baseline of the latency harness: a minimal rclpy node doing what pta_walker does between
a foot-pressure sample and a WalkState that reflects it, and nothing else.

  in   foot_pressure/left, foot_pressure/right  pta_walker_msgs/msg/FootPressure
       (best effort, volatile, keep last 5 -- the node's QoS)
  out  ~/state                                  pta_walker_msgs/msg/WalkState
       (reliable, volatile, keep last 10 -- the node's QoS)

Per sample: decode (the message is deserialised by rclpy), check it as the node does (the
expected number of forces, finite, not negative; a bad one is dropped and counted), keep it as
the sole's latest reading. Contact as the node computes it: data is live when both soles have a
reading younger than --timeout; per sole, with hysteresis, contact on at a total force >=
--touchdown-force, off at <= --release-force; no contact while not live. The published WalkState
says single support on the --stance side, swing_contact = contact of the other sole.

  --mode event   publish a WalkState from the subscription callback, on every sample (the
                 fastest an rclpy node can react)
  --mode timer   publish on an rclpy timer at --rate Hz from the latest readings, like the
                 node's fixed-rate control loop

Stops on SIGTERM or SIGINT (exit status 0). Not part of the test suite.
"""
from __future__ import annotations

import argparse
import math
import signal
import sys
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mode", choices=("event", "timer"), required=True)
    ap.add_argument("--rate", type=float, default=200.0, help="timer rate [Hz] (--mode timer)")
    ap.add_argument("--stance", choices=("left", "right"), default="left")
    ap.add_argument("--sensors", type=int, default=3, help="forces per sole")
    ap.add_argument("--touchdown-force", type=float, default=2.0)
    ap.add_argument("--release-force", type=float, default=0.8)
    ap.add_argument("--timeout", type=float, default=0.1, help="sensor data older is not live [s]")
    ap.add_argument("--name", default="latency_relay", help="node name")
    args = ap.parse_args(argv)

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from pta_walker_msgs.msg import FootPressure, WalkState

    stop = False

    def on_signal(_sig, _frame):
        nonlocal stop
        stop = True

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # ROS_DOMAIN_ID from the env
    node = rclpy.create_node(args.name)
    foot_qos = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.VOLATILE,
                          history=HistoryPolicy.KEEP_LAST, depth=5)
    state_qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE,
                           history=HistoryPolicy.KEEP_LAST, depth=10)
    pub = node.create_publisher(WalkState, "~/state", state_qos)

    sides = ("left", "right")
    stance = sides.index(args.stance)
    swing = 1 - stance
    total = [0.0, 0.0]          # latest accepted total force per sole
    received = [None, None]     # monotonic time of the latest accepted reading
    contact = [False, False]
    rejected = 0
    clock = time.monotonic

    def update_contact(now: float) -> bool:
        live = all(r is not None and now - r <= args.timeout for r in received)
        for i in range(2):
            if not live:
                contact[i] = False
            elif contact[i]:
                if total[i] <= args.release_force:
                    contact[i] = False
            elif total[i] >= args.touchdown_force:
                contact[i] = True
        return live

    def publish(live: bool) -> None:
        m = WalkState()
        m.header.stamp = node.get_clock().now().to_msg()
        m.header.frame_id = "odom"
        m.phase = WalkState.PHASE_SINGLE_SUPPORT
        m.phase_name = "single"
        m.support = WalkState.SUPPORT_LEFT if stance == 0 else WalkState.SUPPORT_RIGHT
        m.sensors_live = live
        m.swing_contact = live and contact[swing]
        pub.publish(m)

    def take(i: int, msg) -> bool:
        nonlocal rejected
        f = msg.forces
        if len(f) != args.sensors or not all(math.isfinite(x) and x >= 0.0 for x in f):
            rejected += 1
            return False
        total[i] = math.fsum(f)
        received[i] = clock()
        return True

    def on_foot(i: int):
        if args.mode == "event":
            def cb(msg):
                if take(i, msg):
                    publish(update_contact(clock()))
        else:
            def cb(msg):
                take(i, msg)
        return cb

    for i, side in enumerate(sides):
        node.create_subscription(FootPressure, f"foot_pressure/{side}", on_foot(i), foot_qos)
    if args.mode == "timer":
        node.create_timer(1.0 / args.rate, lambda: publish(update_contact(clock())))

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    print(f"{node.get_fully_qualified_name()}: {args.mode} relay"
          + (f" at {args.rate:g} Hz" if args.mode == "timer" else "")
          + f", stance {args.stance}; publishing {pub.topic_name}", flush=True)
    try:
        while not stop:
            executor.spin_once(timeout_sec=0.05)
    finally:
        print(f"relay stopping: {rejected} samples rejected", flush=True)
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
