"""Records the regression bag tests/data/walk_bag (replayed by tests/replay_bag.rs).

    .venv/bin/python tests/python/make_walk_bag.py tests/data/walk_bag

(after `bash tests/run_all.sh` has built the venv and target/release/pta_walker; the output
directory must not exist: `rm -rf tests/data/walk_bag` first). Runs the release node with
`--record`, on a ROS domain of its own and loopback-only discovery, at a low control rate with
short windows so that the bag stays small (~6 s of walking, ~80 kB): FakeGround publishes
foot pressure at 40 Hz following the node's ~/state, one cmd_vel starts the walk, and
feedback.zmp_gain is changed live after 2.5 s (a recorded parameter change). Stopped with
SIGINT, so the bag is complete. Prints the bag's message counts.
"""
from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bag_session import CMD_QOS, FakeGround  # noqa: E402
from ros_harness import NodeProcess, RosSession, acquire_domain_id  # noqa: E402

NODE_ARGS = ["--ros-args", "-p", "control.rate_hz:=20.0", "-p", "control.window_points:=1"]
SECONDS = 5.5


def main(out: Path) -> int:
    from geometry_msgs.msg import Twist
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    if out.exists():
        print(f"{out} exists: remove it first", file=sys.stderr)
        return 2
    with acquire_domain_id() as lease:
        session = RosSession(lease.domain_id)
        proc = NodeProcess(["--record", str(out), *NODE_ARGS],
                           env={"ROS_DOMAIN_ID": lease.domain_id}, name="pta_walker")
        try:
            proc.start()
            ground = FakeGround(session.node, rate_hz=40.0)
            cmd = session.node.create_publisher(Twist, "/cmd_vel", CMD_QOS)
            session.wait_for_matched(cmd, 1, timeout=30)
            for side in ("left", "right"):
                session.wait_for_matched(ground.pub[side], 1, timeout=30)
            session.wait_for_matched(ground.state_sub, 1, timeout=30)
            client = AsyncParameterClient(session.node, "/pta_walker")
            session.wait_for(client.services_are_ready, 15, what="parameter services")
            ground.start()
            session.wait_for(lambda: ground.state is not None, 15, what="~/state")
            t = Twist()
            t.linear.x = 0.03
            cmd.publish(t)
            t0 = time.monotonic()
            session.spin_for(2.5)
            fut = client.set_parameters([Parameter("feedback.zmp_gain", value=0.5)])
            session.wait_for(fut.done, 15, what="set_parameters")
            result = fut.result().results[0]
            if not result.successful:
                raise RuntimeError(f"feedback.zmp_gain refused: {result.reason}")
            # at least 1 s after the change, so that the node applies it before stopping
            session.spin_for(max(1.0, SECONDS - (time.monotonic() - t0)))
            ground.stop()
            rc = proc.stop(sig=signal.SIGINT, timeout=20)
        finally:
            proc.stop()
            session.close()
    if rc != 0:
        print(proc.describe_output(), file=sys.stderr)
        return 1
    print((out / "metadata.yaml").read_text())
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(Path(sys.argv[1])))
