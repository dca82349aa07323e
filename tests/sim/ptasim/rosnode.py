"""The simulator as an rclpy node, in lockstep with the pta_walker node on sim time.

  tests/sim/run_scenario SCENARIO --report FILE.json [--binary PATH] [--render DIR]
  (= python -m ptasim.rosnode ..., with tests/sim on sys.path and the repo's venv)

What a run does:
 1. Loads the scenario and writes its node_parameters as a ROS 2 parameter file
    (<report stem>.params.yaml). Plans the same walk with `pta_walker plan` (the plan binary,
    by default target/release/pta_walker) for the robot's start pose (the plan's first row,
    unless the scenario gives start.joint_positions) and for the report's reference figures.
 2. Builds the MuJoCo model, places the robot and lets it settle for run.settle_s (rounded up to
    the control grid) with the servos holding the start pose. Nothing is published yet.
 3. Leases a fresh ROS_DOMAIN_ID (flock, like tests/python/ros_harness.py), creates its
    publishers and subscriptions, and starts the node:
        BINARY --ros-args -p use_sim_time:=true --params-file <params> \\
               -p command.walk_on_start:=true -p command.steps:=N [--node-arg ...]
    with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (a BINARY ending in .py runs with this Python).
    Waits (bounded) until the node subscribes /clock and foot_pressure/left|right and publishes
    joint_trajectory.
 4. Lockstep, per control period dt = 1 / control.rate_hz, at t_k = k dt (integer nanoseconds):
    (1) reads the foot sensors of the state at t_k and publishes foot_pressure/left|right
        (stamp t_k, frame_id = the sole frame), joint_states (when anyone subscribes it), the
        true pose of the robot's root link on /tf (TRUE_PARENT -> <root>_true, stamp t_k), then
        /clock = t_k;
    (2) spins until a JointTrajectory stamped exactly t_k has arrived (and, if the node has a
        pta_walker/state publisher, the WalkState stamped t_k: at most state_timeout_s more,
        then it is counted missing), re-publishing the same sensor
        readings and /clock every `republish_s` of wall time; gives up after `answer_timeout_s`
        of wall time ("node did not answer at t=..."), or as soon as the node process exits;
    (3) hands the window to the follower (joint_trajectory_controller semantics) and steps the
        physics from t_k to t_{k+1} in 1 ms steps.
    Nothing depends on wall time except the bounds, so a run gives the same report on an idle
    and on a loaded machine; the keys in NONDETERMINISTIC_KEYS are the only exceptions.
 5. Ends at a fall (+ fall.stop_after_s), at run.duration_s after settling, at run.stop_after_steps
    touchdowns, at a stall (run.stall_s without a true step, report.py), or `stand_after_s`
    after the node's WalkState reports it stands again after walking (phase stand: with
    step_index >= steps the walk is finished, with fewer it stopped short).
    Also published per tick: `imu` (sensor_msgs/Imu at base_link, seeded noise and bias),
    with model error foot_pressure drop-outs and delay (_make_sensor_msgs). Stops the node (SIGTERM, bounded, then SIGKILL) and writes
    the report (everything run_open_loop.py reports, plus "node", "protocol", "plan_summary").

Odometry: the node's nav_msgs/Odometry on `odom` is logged by stamp next to the true pose at the
same t_k; the report's "odometry" says how far the estimate drifted from the truth (both taken
relative to their poses at the first logged tick, the estimate turned by the yaw between the two
starting poses): at the end of the run and the largest over it.

QoS: /clock RELIABLE keep last 1 (a reliable writer also matches best-effort readers);
foot_pressure BEST_EFFORT keep last 5; joint_states RELIABLE keep last 10; joint_trajectory and
pta_walker/state subscribed RELIABLE keep last 10.

Exit status: 0 run done (the report says whether the robot fell); 1 the robot fell and
--fail-on-fall was given; 2 bad input (scenario, URDF, binary, arguments): no report;
3 the node failed (did not start, did not appear, stopped answering, exited, protocol error):
a report with "completed": false and "error" is still written when the run had begun.
"""

from __future__ import annotations

import argparse
import array
import contextlib
import dataclasses
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from . import csvplan, model, plan, scenario, urdf_info
from .follower import Point, TrajectoryError, Window
from .sim import Simulation
from .urdf_info import UrdfError

HERE = Path(__file__).resolve().parent
SIM_DIR = HERE.parent
REPO_ROOT = HERE.parents[2]
sys.path.insert(0, str(REPO_ROOT / "tests" / "python"))
import ros_harness  # noqa: E402  (loopback-only discovery, domain leases, NodeProcess)

EXIT_OK, EXIT_FELL, EXIT_BAD_INPUT, EXIT_NODE = 0, 1, 2, 3

# Report keys that depend on the machine's speed or on this particular process; everything else
# in a report is a function of the scenario, the node and the simulator alone. "odometry" is
# among them: the node's odometry uses the measured joints of the newest joint_states it has
# at a tick, and whether the sample published for t_k arrived before the node ticked at t_k is
# a race the lockstep does not close (the walker's own inputs, foot_pressure and /clock, it
# does); its figures can differ in the last digits from run to run (a CI run of the batch
# determinism test showed it).
NONDETERMINISTIC_KEYS = ("wall_time_s", "realtime_factor", "run_info", "odometry")

NODE_NAME = "pta_walker"
IMU_TOPIC = "imu"
# The frame the simulator's true pose hangs from on /tf (the MuJoCo world), and the suffix of
# the robot's root link in that tree: world -> base_link_true, beside the node's odom -> base_link.
TRUE_PARENT = "world"
TRUE_SUFFIX = "_true"
STATE_TOPIC = f"{NODE_NAME}/state"
PHASE_STAND = 0


class RunError(Exception):
    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


@dataclasses.dataclass
class Options:
    binary: Path = dataclasses.field(default_factory=plan.default_binary)
    plan_binary: Path | None = None         # default: `binary` if it is pta_walker, else the default
    node_args: list = dataclasses.field(default_factory=list)
    urdf: Path = model.DEFAULT_URDF
    discovery_timeout_s: float = 30.0
    state_discovery_s: float = 2.0          # extra wait for the node's ~/state publisher
    answer_timeout_s: float = 10.0
    first_answer_timeout_s: float = 30.0    # the first tick: DDS may still be matching
    state_timeout_s: float = 2.0
    republish_s: float = 0.2
    stand_after_s: float = 1.0
    max_wall_s: float = 3600.0
    trace: Path | None = None
    seed: int | None = None                 # replaces the scenario's seed
    sets: list = dataclasses.field(default_factory=list)   # KEY=VALUE (scenario.set_value)


# ---- time on the control grid, in integer nanoseconds -------------------------------------

def _to_time_msg(ns: int):
    from builtin_interfaces.msg import Time
    return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


def _ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _darray(v) -> array.array:
    return array.array("d", np.ascontiguousarray(v, dtype=float).tobytes())


def _dur_s(d) -> float:
    return int(d.sec) + int(d.nanosec) * 1e-9


def _diag_cov(sigma: float) -> array.array:
    v = float(sigma) ** 2
    return array.array("d", [v, 0, 0, 0, v, 0, 0, 0, v])


def window_from_msg(msg) -> Window:
    """trajectory_msgs/JointTrajectory -> follower.Window (empty velocity/acceleration arrays
    mean 'not given', as in joint_trajectory_controller)."""
    pts = []
    for p in msg.points:
        pts.append(Point(_dur_s(p.time_from_start), list(p.positions),
                         list(p.velocities) if len(p.velocities) else None,
                         list(p.accelerations) if len(p.accelerations) else None))
    return Window(stamp=_ns(msg.header.stamp) * 1e-9, joint_names=list(msg.joint_names), points=pts)


def resolve_binary(text: str) -> Path:
    """An executable given on the command line: a path (relative to the current directory;
    the node runs in the repository root) or a bare name looked up on PATH."""
    if os.sep not in text:
        found = shutil.which(text)
        return Path(found) if found else Path(text).absolute()
    return Path(text).absolute()


def node_command(binary: Path, params_file: Path, steps: int, extra=()) -> list[str]:
    exe = [sys.executable, str(binary)] if str(binary).endswith(".py") else [str(binary)]
    return exe + ["--ros-args", "-p", "use_sim_time:=true", "--params-file", str(params_file),
                  "-p", "command.walk_on_start:=true", "-p", f"command.steps:={int(steps)}",
                  *[str(a) for a in extra]]


# ---- the run ---------------------------------------------------------------------------------

class LockstepRun:
    def __init__(self, sc: scenario.Scenario, report_path: Path, opts: Options):
        self.sc, self.opts = sc, opts
        self.report_path = Path(report_path)
        self.out_dir = self.report_path.parent
        self.stem = self.report_path.with_suffix("").name
        rate = sc.control_rate_hz
        self.dt_ns = round(1e9 / rate)
        steps_per_tick = self.dt_ns / 1e6          # physics steps of 1 ms
        if abs(self.dt_ns * rate - 1e9) > 1e-3 or abs(steps_per_tick - round(steps_per_tick)) > 1e-9:
            raise RunError(f"scenario '{sc.name}': control.rate_hz = {rate} gives a control period "
                           f"that is not a whole number of 1 ms physics steps", EXIT_BAD_INPUT)
        self.steps_per_tick = int(round(steps_per_tick))
        self.dt = self.dt_ns * 1e-9
        self.window_points = int(sc.node_parameter("control.window_points"))
        # robot model first: a URDF that cannot be loaded is bad input, before any process runs
        try:
            self.joint_names = [j.name for j in urdf_info.load(opts.urdf).actuated]
        except UrdfError as exc:
            raise RunError(str(exc), EXIT_BAD_INPUT) from None
        opts.binary = Path(opts.binary).absolute()
        try:
            plan.check_executable(opts.binary, "node binary")
        except plan.PlanCommandError as exc:
            raise RunError(str(exc), EXIT_BAD_INPUT) from None
        self.out_dir.mkdir(parents=True, exist_ok=True)
        plan_binary = opts.plan_binary or (opts.binary if Path(opts.binary).name == "pta_walker"
                                           else plan.default_binary())
        urdf_arg = None if Path(opts.urdf) == model.DEFAULT_URDF else opts.urdf
        try:
            self.plan_csv, self.params_file, self.plan_summary = plan.make(
                sc, self.out_dir, binary=plan_binary, urdf=urdf_arg, stem=self.stem)
            self.plan = csvplan.load(self.plan_csv, self.joint_names)
        except (plan.PlanCommandError, csvplan.PlanError) as exc:
            raise RunError(f"reference plan: {exc}", EXIT_BAD_INPUT) from None
        start = sc.start_joints or self.plan.initial_positions()
        try:
            self.sim = Simulation(sc, initial_joints=start, urdf_path=opts.urdf,
                                  sensor_clock="external")
        except (model.ModelError, UrdfError, ValueError) as exc:
            raise RunError(str(exc), EXIT_BAD_INPUT) from None
        self.k0 = int(math.ceil(sc.settle_s / self.dt - 1e-9))
        # bookkeeping
        self.windows: dict[int, object] = {}
        self.states: dict[int, object] = {}
        self.state_log: list[dict] = []
        self.windows_received = 0
        self.windows_rejected = 0
        self.trajectory_errors: list[str] = []
        self.late_windows = 0
        self.future_windows = 0
        self.late_states = 0
        self.states_missing = 0
        self.ticks = 0
        self.republished = 0
        self.error: str | None = None
        self.failure: RunError | None = None
        self.stopped_reason: str | None = None
        self.walk_finished_at: float | None = None
        me = self.sim.model_error
        self._fp_history: list = []
        self._fp_delay_ticks = int(round(me.get("sensor_delay_s", 0.0) / self.dt))
        self._dropout = me.get("sensor_dropout", 0.0)
        self._imu_dropout = self.sim.cfg["imu"]["dropout"]
        self._drop_rng = np.random.default_rng([int(sc.seed), 6, 3])
        self._imu_msg = None
        self.dropped = {"foot_pressure": 0, "imu": 0}
        self.base_frame = urdf_info.load(opts.urdf).root_link()
        self.odom_log: dict[int, tuple] = {}      # stamp ns -> (position, quaternion xyzw)
        self.true_log: dict[int, tuple] = {}
        self.wall = {"setup_s": 0.0, "discovery_s": 0.0, "lockstep_s": 0.0, "waiting_for_node_s": 0.0,
                     "first_answer_s": None}

    # -- ROS entities -------------------------------------------------------------------------
    def _ros_up(self, domain_id: int):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from pta_walker_msgs.msg import FootPressure, WalkState
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import Imu, JointState
        from trajectory_msgs.msg import JointTrajectory

        self._msg = {"FootPressure": FootPressure, "Clock": Clock, "JointState": JointState,
                     "Imu": Imu}
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("ptasim", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

        def qos(rel, depth):
            return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=rel,
                              durability=DurabilityPolicy.VOLATILE)
        R, BE = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
        n = self.node
        self.pub_clock = n.create_publisher(Clock, "/clock", qos(R, 1))
        self.pub_fp = {s: n.create_publisher(FootPressure, f"foot_pressure/{s}", qos(BE, 5))
                       for s in self.sim.sides}
        self.pub_js = n.create_publisher(JointState, "joint_states", qos(R, 10))
        self.pub_imu = n.create_publisher(Imu, IMU_TOPIC, qos(BE, 5))
        self.sub_traj = n.create_subscription(JointTrajectory, "joint_trajectory", self._on_traj,
                                              qos(R, 10))
        self.sub_state = n.create_subscription(WalkState, STATE_TOPIC, self._on_state, qos(R, 10))
        from nav_msgs.msg import Odometry
        from tf2_msgs.msg import TFMessage
        from geometry_msgs.msg import TransformStamped
        self._msg.update(TFMessage=TFMessage, TransformStamped=TransformStamped)
        self.pub_tf = n.create_publisher(TFMessage, "/tf", qos(R, 100))
        self.sub_odom = n.create_subscription(Odometry, "odom", self._on_odom, qos(R, 10))
        self.root_link = self.sim.m.body(self.sim.sm.base_body).name

    def _ros_down(self):
        import rclpy
        if getattr(self, "executor", None) is not None:
            with contextlib.suppress(Exception):
                self.executor.shutdown(timeout_sec=2.0)
        if getattr(self, "node", None) is not None:
            with contextlib.suppress(Exception):
                self.node.destroy_node()
        if getattr(self, "context", None) is not None:
            rclpy.try_shutdown(context=self.context)

    def _on_traj(self, msg):
        self.windows_received += 1
        ns = _ns(msg.header.stamp)
        if ns < self._tick_ns:
            self.late_windows += 1
        elif ns > self._tick_ns:
            self.future_windows += 1
        else:
            self.windows[ns] = msg

    def _on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.odom_log[_ns(msg.header.stamp)] = ((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))

    def _true_pose(self):
        """The root link's pose in the MuJoCo world: position, quaternion (x, y, z, w)."""
        b = self.sim.sm.base_body
        p, q = self.sim.d.xpos[b], self.sim.d.xquat[b]      # MuJoCo: w, x, y, z
        return (float(p[0]), float(p[1]), float(p[2])), (float(q[1]), float(q[2]), float(q[3]),
                                                         float(q[0]))

    def _true_tf(self, stamp):
        (px, py, pz), (qx, qy, qz, qw) = self._true_pose()
        t = self._msg["TransformStamped"]()
        t.header.stamp = stamp
        t.header.frame_id = TRUE_PARENT
        t.child_frame_id = self.root_link + TRUE_SUFFIX
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = px, py, pz
        r = t.transform.rotation
        r.x, r.y, r.z, r.w = qx, qy, qz, qw
        return self._msg["TFMessage"](transforms=[t])

    def _on_state(self, msg):
        ns = _ns(msg.header.stamp)
        if ns == self._tick_ns:
            self.states[ns] = msg
        else:
            self.late_states += 1

    # -- publishing -----------------------------------------------------------------------
    def _make_sensor_msgs(self, t_ns: int):
        """The messages of tick t_ns. Model error: a foot_pressure message is left out with
        probability sensor_dropout (per side and tick), and carries the reading (and stamp) of
        sensor_delay_s earlier (whole ticks; the oldest there is at the start); the IMU message
        is left out with probability imu.dropout."""
        FootPressure, JointState = self._msg["FootPressure"], self._msg["JointState"]
        stamp = _to_time_msg(t_ns)
        fps = []
        readings = self.sim.sample_sensors()
        self._fp_history.append((t_ns, readings))
        if len(self._fp_history) > self._fp_delay_ticks + 1:
            self._fp_history.pop(0)
        src_ns, src = self._fp_history[0]
        for side, (frame, _t, forces) in src.items():
            if self._dropout > 0 and self._drop_rng.random() < self._dropout:
                self.dropped["foot_pressure"] += 1
                continue
            m = FootPressure()
            m.header.stamp = _to_time_msg(src_ns)
            m.header.frame_id = frame
            m.forces = array.array("d", forces)
            fps.append((side, m))
        self._imu_msg = None
        if not (self._imu_dropout > 0 and self._drop_rng.random() < self._imu_dropout):
            r = self.sim.imu_reading(forward=False)
            im = self._msg["Imu"]()
            im.header.stamp = stamp
            im.header.frame_id = self.base_frame
            q = r.orientation_xyzw.tolist()
            im.orientation.x, im.orientation.y, im.orientation.z, im.orientation.w = q
            w, acc = r.angular_velocity.tolist(), r.linear_acceleration.tolist()
            im.angular_velocity.x, im.angular_velocity.y, im.angular_velocity.z = w
            im.linear_acceleration.x, im.linear_acceleration.y, im.linear_acceleration.z = acc
            cfg = self.sim.cfg["imu"]
            im.orientation_covariance = _diag_cov(cfg["orientation_noise_rad"])
            im.angular_velocity_covariance = _diag_cov(math.hypot(cfg["gyro_noise_radps"],
                                                                  cfg["gyro_bias_radps"]))
            im.linear_acceleration_covariance = _diag_cov(math.hypot(cfg["accel_noise_mps2"],
                                                                     cfg["accel_bias_mps2"]))
            self._imu_msg = im
        else:
            self.dropped["imu"] += 1
        names, q, qd, tau = self.sim.joint_state()
        js = JointState()
        js.header.stamp = stamp
        js.name = names
        js.position = _darray(q)
        js.velocity = _darray(qd)
        js.effort = _darray(tau)
        clock = self._msg["Clock"]()
        clock.clock = stamp
        self.true_log[t_ns] = self._true_pose()
        self._tf = self._true_tf(stamp)
        return fps, js, clock

    def _publish(self, fps, js, clock, with_state=True):
        for side, m in fps:
            self.pub_fp[side].publish(m)
        if self._imu_msg is not None:
            self.pub_imu.publish(self._imu_msg)
        if with_state and self.pub_js.get_subscription_count() > 0:
            self.pub_js.publish(js)
        if with_state:
            self.pub_tf.publish(self._tf)
        self.pub_clock.publish(clock)

    # -- phases ---------------------------------------------------------------------------
    def _check_alive(self, when: str):
        if not self.proc.running:
            raise RunError(f"node exited with code {self.proc.returncode} {when}\n"
                           + self.proc.describe_output(lines=25), EXIT_NODE)

    def _wait_discovery(self):
        t_end = time.monotonic() + self.opts.discovery_timeout_s
        needs = {
            "a subscriber on /clock": lambda: self.pub_clock.get_subscription_count() > 0,
            **{f"a subscriber on foot_pressure/{s}": (lambda p=p: p.get_subscription_count() > 0)
               for s, p in self.pub_fp.items()},
            "a publisher on joint_trajectory": lambda: self.sub_traj.get_publisher_count() > 0,
        }
        while True:
            missing = [k for k, f in needs.items() if not f()]
            if not missing:
                break
            self._check_alive("before it appeared on the ROS graph")
            if time.monotonic() >= t_end:
                raise RunError(f"node did not appear within {self.opts.discovery_timeout_s} s "
                               f"(ROS_DOMAIN_ID {self.domain_id}): missing {', '.join(missing)}\n"
                               + self.proc.describe_output(lines=25), EXIT_NODE)
            self.executor.spin_once(timeout_sec=0.05)
        # The WalkState is optional for the protocol, but once the node has a state publisher
        # every tick waits for its state too (so that the report's node facts are complete and
        # do not depend on timing). It normally shows up together with joint_trajectory.
        t_end = time.monotonic() + self.opts.state_discovery_s
        while self.sub_state.get_publisher_count() == 0 and time.monotonic() < t_end:
            self._check_alive("before it appeared on the ROS graph")
            self.executor.spin_once(timeout_sec=0.05)
        self.want_state = self.sub_state.get_publisher_count() > 0

    def _tick(self, k: int):
        t_ns = k * self.dt_ns
        self._tick_ns = t_ns
        fps, js, clock = self._make_sensor_msgs(t_ns)
        self._publish(fps, js, clock)
        w0 = time.monotonic()
        timeout = self.opts.first_answer_timeout_s if k == self.k0 else self.opts.answer_timeout_s
        deadline = w0 + timeout
        next_republish = w0 + self.opts.republish_s
        want_state = self.want_state
        state_deadline = None
        while True:
            have_traj = t_ns in self.windows
            have_state = (not want_state) or t_ns in self.states
            if have_traj and have_state:
                break
            now = time.monotonic()
            if have_traj and not have_state:
                state_deadline = state_deadline or now + self.opts.state_timeout_s
                if now >= state_deadline:
                    self.states_missing += 1
                    break
            self._check_alive(f"at t={t_ns * 1e-9:.3f} s (waiting for its answer)")
            if now >= deadline:
                raise RunError(f"node did not answer at t={t_ns * 1e-9:.3f} s: no joint_trajectory "
                               f"stamped {t_ns * 1e-9:.3f} within {timeout} s "
                               f"of wall time (/clock re-published {self.republished} times)\n"
                               + self.proc.describe_output(lines=25), EXIT_NODE)
            if now >= next_republish:
                self._publish(fps, js, clock, with_state=False)
                self.republished += 1
                next_republish = now + self.opts.republish_s
            self.executor.spin_once(timeout_sec=max(0.0, min(0.05, next_republish - now,
                                                             deadline - now)))
        self.wall["waiting_for_node_s"] += time.monotonic() - w0
        if k == self.k0:
            self.wall["first_answer_s"] = time.monotonic() - w0
        msg = self.windows.pop(t_ns)
        self.windows.clear()
        st = self.states.pop(t_ns, None)
        self.states.clear()
        if st is not None:
            self._log_state(t_ns, st)
        try:
            self.sim.submit(window_from_msg(msg))
        except TrajectoryError as exc:
            self.windows_rejected += 1
            if len(self.trajectory_errors) < 10:
                self.trajectory_errors.append(f"t={t_ns * 1e-9:.3f}: {exc}")
        self.ticks += 1

    def _log_state(self, t_ns: int, st):
        self.state_log.append({
            "t": t_ns * 1e-9, "phase": int(st.phase), "phase_name": st.phase_name,
            "support": int(st.support), "step_index": int(st.step_index),
            "time_in_phase": float(st.time_in_phase), "phase_duration": float(st.phase_duration),
            "sensors_live": bool(st.sensors_live), "swing_contact": bool(st.swing_contact),
            "zmp_measured": (float(st.zmp_measured.x), float(st.zmp_measured.y)),
            "stability_margin": float(st.stability_margin), "model_margin": float(st.model_margin),
            # the simulator's own sensor CoP of the readings this tick answered (world xy)
            "sim_sensor_cop": self._sim_cop(),
        })

    def _sim_cop(self):
        z = self.sim.measured_zmp()
        return None if z is None else (float(z[0]), float(z[1]))

    def _walk_done(self) -> bool:
        """The node stands after having walked: with step_index >= steps the walk is done, with
        fewer it stopped short (the report's truth.ending tells which from the ground truth)."""
        if not self.state_log:
            return False
        last = self.state_log[-1]
        if last["phase"] != PHASE_STAND:
            return False
        if not getattr(self, "_walked", False):
            self._walked = any(s["phase"] != PHASE_STAND for s in self.state_log)
        return self._walked

    def run(self) -> dict:
        w_setup = time.monotonic()
        sim = self.sim
        sim.step(self.k0 * self.steps_per_tick)          # settle on the grid: d.time = k0 dt
        self.lease = ros_harness.acquire_domain_id()
        self.domain_id = self.lease.domain_id
        self.proc = None
        self._tick_ns = -1
        try:
            self._ros_up(self.domain_id)
            self.cmd = node_command(self.opts.binary, self.params_file, self.sc.steps,
                                    self.opts.node_args)
            env = {"ROS_DOMAIN_ID": str(self.domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
                   "PYTHONUNBUFFERED": "1"}
            self.proc = ros_harness.NodeProcess(self.cmd[1:], executable=self.cmd[0], env=env,
                                                log_dir=self.out_dir, name=f"{self.stem}.node")
            try:
                self.proc.start()
            except (AssertionError, OSError) as exc:
                raise RunError(f"cannot start the node: {exc}", EXIT_NODE) from None
            self.wall["setup_s"] = time.monotonic() - w_setup
            w = time.monotonic()
            self._wait_discovery()
            self.wall["discovery_s"] = time.monotonic() - w
            w_loop = time.monotonic()
            k = self.k0
            try:
                while True:
                    if sim.done():
                        self.stopped_reason = sim.stopped_reason
                        break
                    if self._walk_done():
                        if self.walk_finished_at is None:
                            self.walk_finished_at = sim.t
                            sim.walk_finished = True
                            last = self.state_log[-1]
                            sim.walk_finished_reason = (
                                f"the node stands (step_index {last['step_index']} of "
                                f"{self.sc.steps}) at t={sim.t:.3f} s")
                        if sim.t >= self.walk_finished_at + self.opts.stand_after_s - 1e-9:
                            self.stopped_reason = "walk finished"
                            break
                    elif self.walk_finished_at is not None:       # it walks again
                        self.walk_finished_at = None
                        sim.walk_finished = None
                    if time.monotonic() - w_loop > self.opts.max_wall_s:
                        raise RunError(f"wall-clock limit of {self.opts.max_wall_s} s reached at "
                                       f"t={sim.t:.3f} s", EXIT_NODE)
                    self._tick(k)
                    sim.step(self.steps_per_tick)
                    k += 1
            except RunError as exc:
                self.error = str(exc).splitlines()[0]
                self.stopped_reason = "error"
                self.failure = exc
            self.wall["lockstep_s"] = time.monotonic() - w_loop
        finally:
            if self.proc is not None:
                self.proc.stop()
            self._ros_down()
            self.lease.release()
        rep = self.report()
        return rep

    # -- report ---------------------------------------------------------------------------
    _LEAN_LINE = re.compile(r"^\[\w+\] \[([0-9.]+)\] \[[^\]]*\]: (push|tipping) recognised.*?: "
                            r"pelvis tipping (\w+) at ([0-9.]+) / s")

    def _leans_recognised(self) -> list[dict]:
        """The node's "push recognised" / "tipping recognised" log lines (stderr): time (the
        node's clock: sim time), cause, direction and lean rate."""
        proc = getattr(self, "proc", None)
        if proc is None:
            return []
        out = []
        for line in proc.stderr().splitlines():
            m = self._LEAN_LINE.match(line)
            if m:
                out.append({"t_s": float(m[1]), "cause": m[2], "direction": m[3],
                            "lean_rate": float(m[4])})
        return out

    def _node_facts(self) -> dict:
        log = self.state_log
        if not log:
            return {"states_received": 0, "ticks_answered": self.ticks}
        live = np.array([s["sensors_live"] for s in log])
        touchdowns = []
        seen = set()
        for s in log:
            if s["phase_name"] == "single" and s["swing_contact"] and s["step_index"] not in seen:
                seen.add(s["step_index"])
                touchdowns.append({"step_index": s["step_index"], "t_s": s["t"],
                                   "time_in_phase_s": s["time_in_phase"],
                                   "phase_duration_s": s["phase_duration"]})
        # detection delay: node detection time minus the simulator's contact instant of the
        # nearest earlier touchdown
        events = self.sim.rec.events
        for td in touchdowns:
            prior = [e["t_contact"] for e in events if e["t_contact"] <= td["t_s"] + 1e-9]
            td["after_sim_contact_s"] = (td["t_s"] - max(prior)) if prior else None
        diffs = [math.hypot(s["zmp_measured"][0] - s["sim_sensor_cop"][0],
                            s["zmp_measured"][1] - s["sim_sensor_cop"][1])
                 for s in log if s["sim_sensor_cop"] is not None
                 and all(math.isfinite(v) for v in s["zmp_measured"])]
        margins = [s["stability_margin"] for s in log if math.isfinite(s["stability_margin"])]
        model_margins = [s["model_margin"] for s in log if math.isfinite(s["model_margin"])]
        phases: dict[str, int] = {}
        for s in log:
            phases[s["phase_name"]] = phases.get(s["phase_name"], 0) + 1
        return {
            "ticks_answered": self.ticks,
            "states_received": len(log),
            "states_missing": self.states_missing,
            "steps_begun": max(s["step_index"] for s in log),
            "final_phase": log[-1]["phase_name"],
            # the node halted the walk (a fall predicted): the first such state's time
            "halted_at_s": next((s["t"] for s in log if s["phase_name"] == "halt"), None),
            # the node caught a push with a step: when each catch began
            "catch_at_s": [s["t"] for prev, s in zip(log, log[1:])
                           if s["phase_name"] == "catch" and prev["phase_name"] != "catch"],
            # what the node's log says it recognised from the IMU: a push or tipping
            "leans_recognised": self._leans_recognised(),
            "phase_ticks": phases,
            "touchdowns_detected": len(touchdowns),
            "touchdowns": touchdowns,
            "sensors_live_fraction": float(np.mean(live)),
            "stability_margin_min_m": min(margins) if margins else None,
            "model_margin_min_m": min(model_margins) if model_margins else None,
            # the node's measured ZMP (odom) against the simulator's sensor CoP (world) of the
            # same readings: a check of the node's sensor geometry (odom = world at the start)
            "zmp_measured_vs_sim_sensor_cop_m": {
                "median": float(np.median(diffs)) if diffs else None,
                "max": float(np.max(diffs)) if diffs else None, "samples": len(diffs)},
        }

    def report(self) -> dict:
        sim = self.sim
        lockstep_wall = self.wall["lockstep_s"]
        extra = {
            "driver": "ros_lockstep",
            "completed": self.error is None,
            "error": self.error,
            "stopped_reason": self.stopped_reason or sim.stopped_reason,
            "plan_summary": {k: v for k, v in self.plan_summary.items() if k != "command"},
            "node": self._node_facts(),
            "protocol": {
                "control_rate_hz": self.sc.control_rate_hz,
                "control_period_ns": self.dt_ns,
                "first_tick_s": self.k0 * self.dt,
                "ticks": self.ticks,
                "window_points_expected": self.window_points,
                "windows_accepted": self.ticks - self.windows_rejected,
                "windows_rejected": self.windows_rejected,
                "trajectory_errors": self.trajectory_errors,
                "late_windows": self.late_windows,
                "future_windows": self.future_windows,
                "late_states": self.late_states,
                "sensor_samples_per_tick": 1,
                "settle_s": self.k0 * self.dt,
            },
            "sim_time_s": float(sim.t),
            "wall_time_s": self.wall["setup_s"] + self.wall["discovery_s"] + lockstep_wall,
            "realtime_factor": (float(sim.t) - self.k0 * self.dt) / lockstep_wall
            if lockstep_wall > 0 else None,
            "run_info": {
                "node_command": getattr(self, "cmd", None),
                "ros_domain_id": getattr(self, "domain_id", None),
                "params_file": str(self.params_file),
                "plan_csv": str(self.plan_csv),
                "plan_command": self.plan_summary.get("command"),
                "node_stdout": str(self.proc.stdout_path) if getattr(self, "proc", None) else None,
                "node_stderr": str(self.proc.stderr_path) if getattr(self, "proc", None) else None,
                "node_exit_code": self.proc.returncode if getattr(self, "proc", None) else None,
                "wall_s": dict(self.wall),
                "physics_wall_s": sim.wall_time_s,
                "clock_republished": self.republished,
            },
        }
        extra["sensor_messages_dropped"] = dict(self.dropped)
        extra["imu"] = {"topic": IMU_TOPIC, "frame_id": self.base_frame,
                        "settings": sim.cfg["imu"],
                        "gyro_bias_radps": sim.imu.gyro_bias.tolist(),
                        "accel_bias_mps2": sim.imu.accel_bias.tolist()}
        # up to the end of the walk (the run goes on standing for stand_after_s, so every
        # estimate until then has arrived); without one, a second before the last tick
        end = (self.walk_finished_at if self.walk_finished_at is not None
               else max(self.true_log, default=0) * 1e-9 - 1.0)
        extra["odometry"] = odometry_drift(self.odom_log, self.true_log, round(end * 1e9))
        rep = sim.report(extra)
        # the report's own sim/wall figures are the physics loop's: replace them by the run's
        rep.update({k: extra[k] for k in ("sim_time_s", "wall_time_s", "realtime_factor",
                                          "stopped_reason")})
        # cross-check of the true steps with the node's own step count: the node's step_index
        # and phase at each step's contact instant
        log = self.state_log
        if log:
            import bisect
            ts = [x["t"] for x in log]
            for ev in rep["truth"]["step_events"]:
                i = bisect.bisect_right(ts, ev["t_contact_s"] + 1e-9) - 1
                if i >= 0:
                    ev["node_step_index"] = log[i]["step_index"]
                    ev["node_phase"] = log[i]["phase_name"]
            for pr in rep["pushes"]:
                if pr.get("t_start_s") is not None:
                    i = bisect.bisect_right(ts, pr["t_start_s"] + 1e-9) - 1
                    if i >= 0:
                        pr["node_phase"] = log[i]["phase_name"]
                        pr["node_step_index"] = log[i]["step_index"]
                        pr["node_time_in_phase_s"] = log[i]["time_in_phase"]
        return rep


def _yaw(q) -> float:
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def odometry_drift(odom: dict, truth: dict, end_ns: int) -> dict:
    """The node's odometry against the true pose at the same stamps up to `end_ns` (the
    estimates of the last ticks may still be on their way when a run ends: left out, so that a
    run's figures do not depend on that). Each is taken relative to its pose at the first
    common stamp, the estimate's displacement turned by the yaw between the two starting poses;
    position error in 3-D, yaw error wrapped to (-pi, pi]."""
    stamps = sorted(ns for ns in set(odom) & set(truth) if ns <= end_ns)
    if not stamps:
        return {"samples": 0}
    (p0o, q0o), (p0t, q0t) = odom[stamps[0]], truth[stamps[0]]
    turn = _yaw(q0t) - _yaw(q0o)
    c, s = math.cos(turn), math.sin(turn)
    worst_p = worst_y = 0.0
    for ns in stamps:
        (po, qo), (pt, qt) = odom[ns], truth[ns]
        dx, dy, dz = (po[i] - p0o[i] for i in range(3))
        est = (c * dx - s * dy, s * dx + c * dy, dz)
        tru = tuple(pt[i] - p0t[i] for i in range(3))
        err_p = math.dist(est, tru)
        err_xyz = tuple(e - t for e, t in zip(est, tru))
        d_yaw = (_yaw(qt) - _yaw(q0t)) - (_yaw(qo) - _yaw(q0o))
        err_y = abs(math.atan2(math.sin(d_yaw), math.cos(d_yaw)))
        worst_p, worst_y = max(worst_p, err_p), max(worst_y, err_y)
    return {
        "samples": len(stamps),
        "first_t": stamps[0] * 1e-9, "last_t": stamps[-1] * 1e-9,
        "distance_walked_m": math.dist(truth[stamps[-1]][0][:2], truth[stamps[0]][0][:2]),
        "final_position_error_m": err_p, "final_yaw_error_deg": math.degrees(err_y),
        "final_error_xyz_m": list(err_xyz),
        "max_position_error_m": worst_p, "max_yaw_error_deg": math.degrees(worst_y),
    }


@dataclasses.dataclass
class Result:
    report: dict
    code: int                   # EXIT_OK, or EXIT_NODE when the node failed during the run
    message: str | None         # the failure in full (the report holds its first line)
    run: LockstepRun


def run(scenario_name: str, report_path: Path, opts: Options | None = None) -> Result:
    """Run one scenario in lockstep with the node and write the report (also when the node
    failed during the run: "completed": false). Raises RunError for bad input and for failures
    before the lockstep began (node missing, exited, never appeared); nothing is written then."""
    opts = opts or Options()
    try:
        sc = scenario.load(scenario_name, seed=opts.seed, sets=opts.sets)
    except scenario.ScenarioError as exc:
        raise RunError(str(exc), EXIT_BAD_INPUT) from None
    lr = LockstepRun(sc, report_path, opts)
    rep = lr.run()
    Path(report_path).write_text(json.dumps(rep, indent=2) + "\n")
    if opts.trace:
        from .openloop import save_trace
        save_trace(lr.sim, opts.trace)
    if lr.failure is not None:
        return Result(rep, lr.failure.code, str(lr.failure), lr)
    return Result(rep, EXIT_OK, None, lr)


# ---- command line ------------------------------------------------------------------------

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="run_scenario", description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Exit status: 0 done (see the report for a fall), 1 fell with --fail-on-fall, "
               "2 bad input, 3 the node failed.")
    ap.add_argument("scenario", help="scenario name (tests/sim/scenarios) or .yaml path")
    ap.add_argument("--report", required=True, help="JSON report to write")
    ap.add_argument("--binary", default=None,
                    help="the node executable (default: $PTA_WALKER_BIN or target/release/pta_walker; "
                         "tests/sim/fake_walker.py for the stand-in)")
    ap.add_argument("--plan-binary", default=None,
                    help="pta_walker binary for the reference plan and start pose (default: --binary "
                         "if it is pta_walker, else $PTA_WALKER_BIN or target/release/pta_walker)")
    ap.add_argument("--node-arg", action="append", default=[], metavar="ARG",
                    help="extra argument after the node's --ros-args (repeat), e.g. "
                         "--node-arg=-p --node-arg=feedback.enabled:=false")
    ap.add_argument("--urdf", default=str(model.DEFAULT_URDF))
    ap.add_argument("--seed", type=int, default=None,
                    help="replace the scenario's seed (its random terrain, pushes, model error, noise)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                    help="change the scenario first (repeat): dotted key, [i] for list items, "
                         "YAML value, e.g. --set pushes[0].impulse_ns=0.6")
    ap.add_argument("--render", metavar="DIR", help="also write a trace and render a PNG strip, a "
                                                     "GIF and the plots into DIR (MUJOCO_GL=egl)")
    ap.add_argument("--trace", help="write the recorded run (npz) for render.py")
    ap.add_argument("--discovery-timeout", type=float, default=30.0, metavar="S")
    ap.add_argument("--answer-timeout", type=float, default=10.0, metavar="S",
                    help="wall seconds to wait for the node's answer to one tick (default 10)")
    ap.add_argument("--max-wall", type=float, default=3600.0, metavar="S")
    ap.add_argument("--fail-on-fall", action="store_true")
    args = ap.parse_args(argv)
    for name in ("discovery_timeout", "answer_timeout", "max_wall"):
        if not getattr(args, name) > 0:
            print(f"run_scenario: error: --{name.replace('_', '-')} must be > 0", file=sys.stderr)
            return EXIT_BAD_INPUT
    trace = args.trace
    if args.render and not trace:
        Path(args.render).mkdir(parents=True, exist_ok=True)
        trace = str(Path(args.render) / (Path(args.report).with_suffix("").name + ".npz"))
    opts = Options(binary=resolve_binary(args.binary) if args.binary else plan.default_binary(),
                   plan_binary=resolve_binary(args.plan_binary) if args.plan_binary else None,
                   node_args=args.node_arg, urdf=Path(args.urdf),
                   discovery_timeout_s=args.discovery_timeout, answer_timeout_s=args.answer_timeout,
                   max_wall_s=args.max_wall, trace=Path(trace) if trace else None,
                   seed=args.seed, sets=args.sets)
    if args.seed is not None and args.seed < 0:
        print("run_scenario: error: --seed must be >= 0", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        res = run(args.scenario, Path(args.report), opts)
    except RunError as exc:
        print(f"run_scenario: error: {exc}", file=sys.stderr)
        return exc.code
    if res.code != EXIT_OK:
        print(f"run_scenario: error: {res.message}", file=sys.stderr)
        print(f"run_scenario: partial report: {args.report}", file=sys.stderr)
        return res.code
    rep = res.report
    n = rep["node"]
    print(f"{rep['scenario']}: {rep['sim_time_s']:.2f} s simulated in {rep['wall_time_s']:.2f} s "
          f"wall ({rep['realtime_factor'] or 0:.1f}x real time while walking); "
          f"fell={rep['fell']}"
          + (f" at {rep['fall_time_s']:.3f} s ({rep['fall_reason']})" if rep["fell"] else "")
          + f"; touchdowns={rep['steps_completed']}; true steps={rep['truth']['steps']}; "
            f"ending={rep['truth']['ending']}; node: {n.get('ticks_answered')} ticks, "
            f"{n.get('touchdowns_detected', 0)} touchdowns detected; stopped: {rep['stopped_reason']}")
    print(f"report: {args.report}")
    if args.render:
        r = subprocess.run([sys.executable, str(SIM_DIR / "render.py"), trace,
                            "--strip", str(Path(args.render) / "strip.png"),
                            "--gif", str(Path(args.render) / "run.gif"),
                            "--plots", args.render],
                           env=dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl")))
        if r.returncode != 0:
            print(f"run_scenario: rendering failed (exit {r.returncode})", file=sys.stderr)
            return r.returncode
    return EXIT_FELL if (args.fail_on_fall and rep["fell"]) else EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
