#!/usr/bin/env python3
"""Reproduces a discovery defect between RustDDS and Fast DDS (README, Known limitations): two
RustDDS participants (here two pta_walker processes) started within ~100 ms of each other on one
machine never get their node-level endpoints (/rosout, parameter services, ros_discovery_info)
into rclpy's graph, so rclpy has no node names for them; started `--delay` seconds apart they
are found at once. Not a test (the defect is not fixed); run it in the suite's environment:

  tests/python/repro_two_walkers_start.py [--trials N] [--delay S] [--walkers K]

with the variables `tests/run_all.sh` sets for pytest (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
RMW_IMPLEMENTATION=rmw_fastrtps_cpp, PTA_WALKER_BIN, the venv's python). Each trial leases its
own ROS domain; it prints per trial whether every walker's /joint_trajectory publisher carried
the node name within 12 s, and, if not, the endpoints rclpy knows per participant."""
import argparse
import os
import sys
import time
from pathlib import Path

import ros_harness as rh


def prefix(gid) -> str:
    return ".".join(f"{b:02x}" for b in bytes(gid)[:12])


def trial(n: int, walkers: int, delay: float, binary: str, logs: Path) -> bool:
    with rh.acquire_domain_id() as lease:
        os.environ["ROS_DOMAIN_ID"] = str(lease.domain_id)
        ros = rh.RosSession(lease.domain_id)
        procs = []
        try:
            for k in range(walkers):
                procs.append(rh.NodeProcess(("--ros-args",), executable=binary,
                                            log_dir=logs / f"trial{n}", name=f"w{k}").start())
                time.sleep(delay)
            t0 = time.time()
            named = []
            while time.time() - t0 < 12.0:
                for ex in ros.executors:
                    ex.spin_once(timeout_sec=0.05)
                infos = ros.node.get_publishers_info_by_topic("/joint_trajectory")
                named = [i for i in infos if i.node_name == "pta_walker"]
                if len(named) == walkers:
                    break
            ok = len(named) == walkers
            print(f"trial {n}: domain {lease.domain_id}, {'found' if ok else 'NOT found'} "
                  f"after {time.time() - t0:.1f} s")
            if not ok:
                known = {}
                for topic, _ in ros.node.get_topic_names_and_types():
                    for i in ros.node.get_publishers_info_by_topic(topic):
                        known.setdefault(prefix(i.endpoint_gid), set()).add(topic)
                for p, topics in sorted(known.items()):
                    print(f"  {p}: {len(topics)} topics published: {sorted(topics)}")
            return ok
        finally:
            for p in procs:
                p.stop()
            ros.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--walkers", type=int, default=2)
    ap.add_argument("--delay", type=float, default=0.0, help="seconds between the starts")
    args = ap.parse_args()
    binary = os.environ.get("PTA_WALKER_BIN", str(rh.DEFAULT_NODE_BINARY))
    logs = Path(os.environ.get("TMPDIR", "/tmp")) / "repro_two_walkers_start"
    found = sum(trial(n, args.walkers, args.delay, binary, logs) for n in range(args.trials))
    print(f"{found} of {args.trials} trials found every walker's node name")
    return 0 if found == args.trials else 1


if __name__ == "__main__":
    sys.exit(main())
