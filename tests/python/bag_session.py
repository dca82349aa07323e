"""A recording session of the pta_walker node driven from rclpy, for the bag tests
(test_bags.py) and for regenerating the committed regression bag (make_walk_bag.py).

  FakeGround     publishes foot pressure on both soles at a fixed rate: the soles the node's
                 ~/state has in support carry the robot's weight on their three sensors, the
                 swing sole is unloaded until near the end of its planned swing (so touchdown
                 detection, the measured ZMP and the feedback all run)
  LiveLog        an rclpy subscriber (its own DDS participant, spinning in its own thread)
                 keeping every message it sees on every recorded topic, in arrival order
  to_plain()     decoded message (rclpy, rosbags, mcap_ros2) -> plain Python data
  same()         equality of plain data, floats by value with NaN == NaN
  read_rosbags() / read_mcap_ros2() / read_streaming()   a bag read by the third-party readers
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

WEIGHT_N = 2.055 * 9.81
SENSORS = 3

# What the node offers (design.md section 5); the live subscriber keeps deep histories so that
# a slow Python executor never loses a sample it was sent.
RELIABLE_DEEP = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                           reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT_DEEP = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                              reliability=ReliabilityPolicy.BEST_EFFORT)
SENSOR_QOS = QoSProfile(depth=5, history=HistoryPolicy.KEEP_LAST,
                        reliability=ReliabilityPolicy.BEST_EFFORT)
CMD_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE)


def topics(node_fqn: str = "/pta_walker") -> dict:
    """Recorded topic -> (role, message type, QoS of a subscriber that sees everything)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Twist
    from pta_walker_msgs.msg import FootPressure, WalkState
    from trajectory_msgs.msg import JointTrajectory

    return {
        "/foot_pressure/left": ("foot_left", FootPressure, BEST_EFFORT_DEEP),
        "/foot_pressure/right": ("foot_right", FootPressure, BEST_EFFORT_DEEP),
        "/cmd_vel": ("cmd_vel", Twist, RELIABLE_DEEP),
        "/joint_trajectory": ("joint_trajectory", JointTrajectory, RELIABLE_DEEP),
        f"{node_fqn}/state": ("state", WalkState, RELIABLE_DEEP),
        f"{node_fqn}/zmp": ("zmp", PointStamped, RELIABLE_DEEP),
        "/diagnostics": ("diagnostics", DiagnosticArray, RELIABLE_DEEP),
    }


class LiveLog:
    """An rclpy participant of its own that subscribes to every recorded topic and keeps what
    it receives, in arrival order. Raw (serialized) subscriptions and an executor spinning in a
    thread of its own, so that ~1000 messages/s never outrun it; decoded afterwards."""

    def __init__(self, domain_id: int, node_fqn: str = "/pta_walker"):
        import threading
        import uuid

        from ros_harness import RosPeer

        self.peer = RosPeer(domain_id, f"pytest_livelog_{uuid.uuid4().hex[:8]}")
        self.types = {}
        self.raw: dict = {}
        self.subscriptions = {}
        for topic, (_, msg_type, qos) in topics(node_fqn).items():
            self.types[topic] = msg_type
            self.raw[topic] = []
            self.subscriptions[topic] = self.peer.node.create_subscription(
                msg_type, topic, self.raw[topic].append, qos, raw=True)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, name="livelog", daemon=True)
        self._thread.start()

    def _spin(self):
        while not self._stop.is_set():
            self.peer.executor.spin_once(timeout_sec=0.05)

    def close(self):
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join(timeout=10)
        self.peer.close()

    def received(self) -> dict:
        """topic -> [plain message] received so far."""
        from rclpy.serialization import deserialize_message

        return {t: [to_plain(deserialize_message(bytes(b), self.types[t])) for b in list(msgs)]
                for t, msgs in self.raw.items()}


class FakeGround:
    """Foot pressure for a robot standing on flat ground, following the node's ~/state; with
    `imu`, also an upright base-link IMU (sensor_msgs/Imu on /imu) at the same rate."""

    def __init__(self, node, rate_hz: float = 200.0, node_fqn: str = "/pta_walker",
                 touch_before_end_s: float = 0.08, imu: bool = False):
        from pta_walker_msgs.msg import FootPressure, WalkState
        from sensor_msgs.msg import Imu

        self._FootPressure = FootPressure
        self.node = node
        self.state = None
        self.touch_before_end_s = touch_before_end_s
        self.published = {"/foot_pressure/left": [], "/foot_pressure/right": []}
        self.pub = {side: node.create_publisher(FootPressure, f"/foot_pressure/{side}", SENSOR_QOS)
                    for side in ("left", "right")}
        self._Imu = Imu
        self.imu_pub = node.create_publisher(Imu, "/imu", SENSOR_QOS) if imu else None
        if imu:
            self.published["/imu"] = []
        self.state_sub = node.create_subscription(WalkState, f"{node_fqn}/state",
                                                  self._on_state, RELIABLE_DEEP)
        self.period = 1.0 / rate_hz
        self.timer = None

    def _on_state(self, msg):
        self.state = msg

    def start(self):
        self.timer = self.node.create_timer(self.period, self._tick)

    def stop(self):
        if self.timer is not None:
            self.node.destroy_timer(self.timer)
            self.timer = None

    def loads(self):
        """(left, right) total force on each sole."""
        s = self.state
        if s is None or s.support == 0:
            return 0.5 * WEIGHT_N, 0.5 * WEIGHT_N
        stance_left = s.support == 1
        swing = 0.0
        if s.phase == 2 and s.time_in_phase >= s.phase_duration - self.touch_before_end_s:
            swing = 0.3 * WEIGHT_N  # the swing sole meets the ground
        stance = WEIGHT_N - swing
        return (stance, swing) if stance_left else (swing, stance)

    def _tick(self):
        now = self.node.get_clock().now().to_msg()
        for side, load in zip(("left", "right"), self.loads()):
            msg = self._FootPressure()
            msg.header.stamp = now
            msg.header.frame_id = f"{side[0]}_sole"
            # toes carry a little more than the heel: the CoP is not the sensor centroid
            msg.forces = [load * 0.36, load * 0.34, load * 0.30]
            self.pub[side].publish(msg)
            self.published[f"/foot_pressure/{side}"].append(msg)
        if self.imu_pub is not None:
            m = self._Imu()
            m.header.stamp = now
            m.header.frame_id = "base_link"
            m.orientation.w = 1.0
            self.imu_pub.publish(m)
            self.published["/imu"].append(m)


# --- plain data -------------------------------------------------------------------------------
def to_plain(obj):
    """A decoded message of rclpy, rosbags (dataclass) or mcap_ros2 (slots) as plain data."""
    if hasattr(obj, "get_fields_and_field_types"):          # rclpy
        return {k: to_plain(getattr(obj, k)) for k in obj.get_fields_and_field_types()}
    if dataclasses.is_dataclass(obj):
        # rosbags: its dataclasses also carry __msgtype__ and the constants (ROS 2 requires
        # field names in lower case and constant names in upper case)
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if not f.name.startswith("__") and not f.name.isupper()}
    slots = getattr(type(obj), "__slots__", None)
    if slots and not isinstance(obj, (str, bytes, int, float)):  # mcap_ros2
        return {k: to_plain(getattr(obj, k)) for k in slots}
    if hasattr(obj, "tolist"):
        return to_plain(obj.tolist())
    if isinstance(obj, (list, tuple)) or type(obj).__name__ == "array":
        return [to_plain(x) for x in obj]
    if isinstance(obj, bytes) and len(obj) == 1:
        return obj[0]
    if isinstance(obj, (bytes, bytearray)):     # mcap_ros2's uint8[] (rosbags: an array)
        return list(obj)
    return obj


def same(a, b, where="") -> str | None:
    """None if equal (floats by value, NaN == NaN), else where they first differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return f"{where}: fields {sorted(a)} != {sorted(b)}"
        for k in a:
            d = same(a[k], b[k], f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = same(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    if isinstance(a, float) or isinstance(b, float):
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            if (math.isnan(a) and math.isnan(b)) or a == b:
                return None
        return f"{where}: {a!r} != {b!r}"
    return None if a == b else f"{where}: {a!r} != {b!r}"


def stamp_ns(plain: dict) -> int:
    s = plain["header"]["stamp"]
    return int(s["sec"]) * 1_000_000_000 + int(s["nanosec"])


# --- readers ----------------------------------------------------------------------------------
def read_rosbags(bag: Path) -> dict:
    """topic -> [(log_time, plain)] with rosbags' AnyReader, types from the bag's schemas only."""
    from rosbags import highlevel

    out: dict = {}
    with highlevel.AnyReader([bag]) as reader:
        for conn, timestamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append(
                (timestamp, to_plain(reader.deserialize(raw, conn.msgtype))))
    return out


def read_mcap_ros2(mcap_file: Path) -> tuple[dict, object]:
    """topic -> [(log_time, plain)] with mcap + mcap_ros2 (indexed reader); and the summary."""
    import mcap.reader as mcap_reader
    import mcap_ros2.decoder as mcap_ros2_decoder

    out: dict = {}
    with open(mcap_file, "rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        summary = reader.get_summary()
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, to_plain(decoded)))
    return out, summary


def read_streaming(mcap_file: Path) -> tuple[dict, Exception | None]:
    """topic -> [(log_time, plain)] with mcap's non-seeking reader, as far as the file reads;
    and the error it stopped on (None if it read to the end)."""
    import mcap.reader as mcap_reader
    import mcap_ros2.decoder as mcap_ros2_decoder

    out: dict = {}
    stopped = None
    with open(mcap_file, "rb") as f:
        reader = mcap_reader.NonSeekingReader(
            f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        try:
            for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
                out.setdefault(channel.topic, []).append((message.log_time, to_plain(decoded)))
        except Exception as e:  # the truncated end of a killed recording
            stopped = e
    return out, stopped
