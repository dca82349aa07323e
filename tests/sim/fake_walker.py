#!/usr/bin/env python3
"""A stand-in for the pta_walker node: the node's side of the simulator's lockstep protocol,
playing the node's own open-loop plan. For testing tests/sim/ptasim/rosnode.py until (and
besides) the real node; run it like the node:

  fake_walker.py --ros-args -p use_sim_time:=true --params-file F \\
      -p command.walk_on_start:=true -p command.steps:=N [-p fake.stop_answering_at:=T]

At start it runs `pta_walker plan --params F --steps N --rate R` (the binary: parameter
fake.plan_binary, else $PTA_WALKER_BIN, else target/release/pta_walker; R = control.rate_hz)
and loads the CSV; velocities and accelerations are finite differences of its positions.

Protocol (what the real node must do as well):
- subscribes /clock (best effort) and foot_pressure/left|right (best effort, keep last 5);
  publishes joint_trajectory (reliable, keep last 10) and ~/state (pta_walker_msgs/WalkState).
- ticks once per grid time t_k = k / control.rate_hz when /clock reaches it (the first tick is
  the first grid time it sees; the plan's row 0 belongs to it). For tick t_k it uses the
  foot_pressure stamped t_k of both soles: it waits for them after /clock arrives, at most
  fake.pressure_wait_s of wall time, then takes the newest it has.
- publishes a JointTrajectory stamped t_k with control.window_points points, point i at
  time_from_start (i + 1) dt holding plan row (tick + i + 1) (the last row repeated, at rest,
  past the plan's end), with positions, velocities, accelerations; then the WalkState stamped
  t_k (phase and support from the CSV, step_index = single-support phases begun,
  sensors_live = pressure younger than sensors.timeout, swing_contact from the swing sole's
  force with contact.touchdown_force / contact.release_force hysteresis after
  contact.min_swing_fraction of the single support (reported only), zmp_measured = CoP of
  the six sensors placed at the planned sole positions (odom)).

Test knobs (parameters): fake.stop_answering_at (sim s; from then on it publishes nothing),
fake.pressure_wait_s (default 0.5), fake.plan_binary.
"""

from __future__ import annotations

import array
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ptasim import csvplan, model, nodeparams, plan, urdf_info  # noqa: E402

PHASES = {"stand": 0, "start": 1, "single": 2, "double": 3, "stop": 4, "halt": 5}
SUPPORTS = {"both": 0, "left": 1, "right": 2}


def params_files(argv: list[str]) -> list[str]:
    out = []
    in_ros = False
    for i, a in enumerate(argv):
        if a == "--ros-args":
            in_ros = True
        elif a == "--":
            in_ros = False
        elif in_ros and a == "--params-file" and i + 1 < len(argv):
            out.append(argv[i + 1])
    return out


class FakeWalker:
    def __init__(self, node, params_file: str | None):
        from rclpy.clock import Clock, ClockType
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from pta_walker_msgs.msg import FootPressure, WalkState
        from rosgraph_msgs.msg import Clock as ClockMsg
        from trajectory_msgs.msg import JointTrajectory

        self.node = node
        self.defaults = nodeparams.defaults()
        self.rate = float(self.param("control.rate_hz"))
        self.dt_ns = round(1e9 / self.rate)
        self.n_points = int(self.param("control.window_points"))
        self.steps = int(self.param("command.steps"))
        self.timeout_s = float(self.param("sensors.timeout"))
        self.on_n = float(self.param("contact.touchdown_force"))
        self.off_n = float(self.param("contact.release_force"))
        self.min_swing = float(self.param("contact.min_swing_fraction"))
        self.stop_at = float(self.param("fake.stop_answering_at", -1.0))
        self.pressure_wait_s = float(self.param("fake.pressure_wait_s", 0.5))
        binary = self.param("fake.plan_binary", "") or str(plan.default_binary())
        urdf_path = self.param("robot.urdf_path") or str(model.DEFAULT_URDF)
        info = urdf_info.load(urdf_path)
        self.names = [j.name for j in info.actuated]
        # sensor positions in their sole frames (the node reads them from the URDF as well)
        self.sensor_xy = {}
        for side, frames_key, sole_key in (("left", "sensors.left_frames", "robot.left_sole_frame"),
                                           ("right", "sensors.right_frames", "robot.right_sole_frame")):
            sole = self.param(sole_key)
            foot = info.parent_joint(sole).parent
            T_sole = info.fixed_frame_in(sole, foot)
            xy = []
            for f in self.param(frames_key):
                T = np.linalg.inv(T_sole) @ info.fixed_frame_in(f, foot)
                xy.append(T[:2, 3])
            self.sensor_xy[side] = np.array(xy)
        # the plan
        self.tmp = tempfile.TemporaryDirectory(prefix="fake_walker_")
        if params_file is None:
            params_file = nodeparams.write_params_file({}, Path(self.tmp.name) / "empty.yaml")
        csv = Path(self.tmp.name) / "plan.csv"
        self.summary = plan.run_plan_command(Path(binary), Path(params_file), self.steps, self.rate, csv,
                                             None if not self.param("robot.urdf_path") else Path(urdf_path))
        p = csvplan.load(csv, self.names)
        self.q, self.t = p.q, p.t
        self.qd = np.gradient(self.q, self.t, axis=0)
        self.qdd = np.gradient(self.qd, self.t, axis=0)
        # message arrays made once (array('d') fields skip rosidl's per-element checks)
        def arrays(m):
            return [array.array("d", row.tobytes()) for row in np.ascontiguousarray(m, dtype=float)]
        self.q_a, self.qd_a, self.qdd_a = arrays(self.q), arrays(self.qd), arrays(self.qdd)
        self.zero_a = array.array("d", bytes(8 * len(self.names)))
        ex = p.extra
        self.phase = ex["phase"]
        self.support = ex["support"]
        num = {k: np.array([float(v) for v in ex[k]]) for k in
               ("hip_x", "hip_y", "hip_z", "lfoot_x", "lfoot_y", "lfoot_z", "rfoot_x", "rfoot_y",
                "rfoot_z", "zmp_x", "zmp_y", "margin")}
        self.num = num
        # per row: single-support phases begun, phase start row and length
        n = len(self.t)
        self.step_index = np.zeros(n, int)
        self.phase_start = np.zeros(n, int)
        self.phase_len = np.zeros(n, int)
        count, start = 0, 0
        for i in range(n):
            if i > 0 and self.phase[i] != self.phase[i - 1]:
                for j in range(start, i):
                    self.phase_len[j] = i - start
                start = i
                if self.phase[i] == "single":
                    count += 1
            elif i == 0 and self.phase[0] == "single":
                count = 1
            self.step_index[i] = count
            self.phase_start[i] = start
        for j in range(start, n):
            self.phase_len[j] = n - start
        # ROS
        be = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.JointTrajectory, self.WalkState = JointTrajectory, WalkState
        node.create_subscription(ClockMsg, "/clock", self.on_clock,
                                 QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.pressure = {"left": None, "right": None}
        node.create_subscription(FootPressure, "foot_pressure/left", lambda m: self.on_fp("left", m), be)
        node.create_subscription(FootPressure, "foot_pressure/right", lambda m: self.on_fp("right", m), be)
        rel = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_traj = node.create_publisher(JointTrajectory, "joint_trajectory", rel)
        self.pub_state = node.create_publisher(WalkState, "~/state", rel)
        self.first_tick = None        # grid index of the first tick (plan row 0)
        self.next_tick = None         # grid index due next
        self.clock_ns = None
        self.clock_wall = None
        self.contact = False
        self.answered = 0
        self.stale_ticks = 0
        node.create_timer(0.01, self.maybe_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def param(self, name, default=None):
        if self.node.has_parameter(name):
            return self.node.get_parameter(name).value
        if name in self.defaults:
            return self.defaults[name]
        return default

    @staticmethod
    def ns(stamp) -> int:
        return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)

    def on_clock(self, msg):
        ns = self.ns(msg.clock)
        if self.clock_ns is None or ns > self.clock_ns:
            self.clock_ns = ns
            self.clock_wall = time.monotonic()
        if self.first_tick is None:
            k = -(-ns // self.dt_ns)          # first grid point at or after the clock
            self.first_tick = self.next_tick = k
        self.maybe_tick()

    def on_fp(self, side, msg):
        self.pressure[side] = (self.ns(msg.header.stamp), list(msg.forces), time.monotonic())
        self.maybe_tick()

    def maybe_tick(self):
        if self.next_tick is None:
            return
        t_ns = self.next_tick * self.dt_ns
        if self.clock_ns is None or self.clock_ns < t_ns:
            return
        fresh = all(p is not None and p[0] == t_ns for p in self.pressure.values())
        if not fresh and time.monotonic() - self.clock_wall < self.pressure_wait_s:
            return
        if not fresh:
            self.stale_ticks += 1
        # one tick for the latest due grid point (as the node does when /clock jumps)
        k = self.clock_ns // self.dt_ns
        self.tick(k)
        self.next_tick = k + 1

    def row(self, k: int) -> int:
        return min(max(k - self.first_tick, 0), len(self.t) - 1)

    def tick(self, k: int):
        from builtin_interfaces.msg import Duration, Time
        from trajectory_msgs.msg import JointTrajectoryPoint
        if not hasattr(self, "_tfs"):
            self._tfs = [Duration(sec=d // 1_000_000_000, nanosec=d % 1_000_000_000)
                         for d in ((i + 1) * self.dt_ns for i in range(self.n_points))]
        t_ns = k * self.dt_ns
        if self.stop_at >= 0 and t_ns * 1e-9 >= self.stop_at - 1e-12:
            return
        stamp = Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)
        last = len(self.t) - 1
        msg = self.JointTrajectory()
        msg.header.stamp = stamp
        msg.joint_names = self.names
        points = []
        for i in range(self.n_points):
            r = k - self.first_tick + i + 1
            if r <= last:
                pt = JointTrajectoryPoint(positions=self.q_a[r], velocities=self.qd_a[r],
                                          accelerations=self.qdd_a[r], time_from_start=self._tfs[i])
            else:
                pt = JointTrajectoryPoint(positions=self.q_a[last], velocities=self.zero_a,
                                          accelerations=self.zero_a, time_from_start=self._tfs[i])
            points.append(pt)
        msg.points = points
        self.pub_traj.publish(msg)
        self.pub_state.publish(self.state(k, t_ns, stamp))
        self.answered += 1

    def state(self, k, t_ns, stamp):
        i = self.row(k)
        st = self.WalkState()
        st.header.stamp = stamp
        st.header.frame_id = "odom"
        st.phase_name = self.phase[i]
        st.phase = PHASES.get(self.phase[i], 0)
        st.support = SUPPORTS.get(self.support[i], 0)
        st.step_index = int(self.step_index[i])
        st.time_in_phase = (i - self.phase_start[i]) * self.dt_ns * 1e-9
        st.phase_duration = self.phase_len[i] * self.dt_ns * 1e-9
        live = all(p is not None and 0 <= t_ns - p[0] <= self.timeout_s * 1e9
                   for p in self.pressure.values())
        st.sensors_live = live
        swing = {"left": "right", "right": "left"}.get(self.support[i])
        if (st.phase_name == "single" and live and swing
                and st.time_in_phase >= self.min_swing * st.phase_duration):
            f = sum(self.pressure[swing][1])
            self.contact = f > self.on_n if not self.contact else f > self.off_n
        else:
            self.contact = False
        st.swing_contact = bool(self.contact)
        n = self.num
        zx = zy = float("nan")
        if live:
            tot = mx = my = 0.0
            for side, px, py in (("left", n["lfoot_x"][i], n["lfoot_y"][i]),
                                 ("right", n["rfoot_x"][i], n["rfoot_y"][i])):
                for f, (sx, sy) in zip(self.pressure[side][1], self.sensor_xy[side]):
                    tot += f
                    mx += f * (px + sx)
                    my += f * (py + sy)
            if tot > 1e-6:
                zx, zy = mx / tot, my / tot
        st.zmp_measured.x, st.zmp_measured.y = zx, zy
        st.zmp_model.x, st.zmp_model.y = float(n["zmp_x"][i]), float(n["zmp_y"][i])
        st.model_margin = float(n["margin"][i])
        st.stability_margin = float(n["margin"][i])
        st.hip_target.x, st.hip_target.y, st.hip_target.z = (float(n["hip_x"][i]), float(n["hip_y"][i]),
                                                             float(n["hip_z"][i]))
        st.left_foot_target.x, st.left_foot_target.y, st.left_foot_target.z = (
            float(n["lfoot_x"][i]), float(n["lfoot_y"][i]), float(n["lfoot_z"][i]))
        st.right_foot_target.x, st.right_foot_target.y, st.right_foot_target.z = (
            float(n["rfoot_x"][i]), float(n["rfoot_y"][i]), float(n["rfoot_z"][i]))
        return st


def main(argv=None) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException

    argv = list(sys.argv if argv is None else argv)
    rclpy.init(args=argv)
    node = rclpy.create_node("pta_walker", automatically_declare_parameters_from_overrides=True)
    # It keeps its own sim clock from /clock (as the real node does); rclpy's time source would
    # only add a second /clock subscription and one more callback per tick.
    from rclpy.parameter import Parameter
    node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, False)])
    files = params_files(argv)
    try:
        fake = FakeWalker(node, files[-1] if files else None)
    except (plan.PlanCommandError, csvplan.PlanError, urdf_info.UrdfError, ValueError) as exc:
        print(f"fake_walker: {exc}", file=sys.stderr)
        node.destroy_node()
        rclpy.try_shutdown()
        return 2
    print(f"fake_walker: {len(fake.t)} plan rows, {fake.steps} steps, {fake.rate} Hz, "
          f"{fake.n_points} points per window", flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        print(f"fake_walker: answered {fake.answered} ticks, {fake.stale_ticks} without fresh "
              f"pressure", flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    sys.exit(main())
