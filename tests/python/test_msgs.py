"""pta_walker_msgs: the generated Python package matches msg/, serializes, and travels over DDS."""
import json
import math
import re
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message

from pta_walker_msgs.msg import FootPressure, WalkState

REPO_ROOT = Path(__file__).resolve().parents[2]
MSG_DIR = REPO_ROOT / "msg" / "msg"

# design.md section 5: foot_pressure/* is best effort, volatile, keep last 5
FOOT_PRESSURE_QOS = QoSProfile(
    reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE,
    history=HistoryPolicy.KEEP_LAST, depth=5)

# .msg primitive -> the name rosidl's Python classes use in get_fields_and_field_types()
_IDL_NAMES = {"float64": "double", "float32": "float", "bool": "boolean", "byte": "octet"}


def parse_msg(path):
    """(fields {name: type}, constants {name: (type, value)}) of a .msg file, comments dropped."""
    fields, constants = {}, {}
    for raw in path.read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"(\S+)\s+([A-Za-z_]\w*)\s*=\s*(\S+)", line)
        if m:
            constants[m.group(2)] = (m.group(1), m.group(3))
            continue
        m = re.fullmatch(r"(\S+)\s+([a-z_]\w*)(?:\s+\S+)?", line)
        assert m, f"unparsed line in {path.name}: {raw!r}"
        fields[m.group(2)] = m.group(1)
    return fields, constants


def idl_type(msg_type):
    array = msg_type.endswith("[]")
    base = msg_type[:-2] if array else msg_type
    base = _IDL_NAMES.get(base, base)
    return f"sequence<{base}>" if array else base


@pytest.mark.parametrize("cls", [FootPressure, WalkState], ids=lambda c: c.__name__)
def test_generated_class_matches_msg_file(cls):
    """The installed package is built from the current msg/ (catches a stale build)."""
    fields, constants = parse_msg(MSG_DIR / f"{cls.__name__}.msg")
    generated = cls.get_fields_and_field_types()
    assert list(generated) == list(fields)
    for name, msg_type in fields.items():
        assert generated[name] == idl_type(msg_type), name
    for name, (_type, value) in constants.items():
        assert hasattr(cls, name), f"{cls.__name__}.{name} missing"
        assert getattr(cls, name) == int(value), name


def test_walk_state_constants():
    phases = {name: getattr(WalkState, name) for name in (
        "PHASE_STAND", "PHASE_START", "PHASE_SINGLE_SUPPORT", "PHASE_DOUBLE_SUPPORT", "PHASE_STOP",
        "PHASE_HALT", "PHASE_CATCH")}
    supports = {name: getattr(WalkState, name) for name in (
        "SUPPORT_BOTH", "SUPPORT_LEFT", "SUPPORT_RIGHT")}
    # distinct values that fit the uint8 fields they are stored in
    assert len(set(phases.values())) == len(phases)
    assert len(set(supports.values())) == len(supports)
    for value in [*phases.values(), *supports.values()]:
        assert isinstance(value, int) and 0 <= value <= 255
    assert WalkState.PHASE_STAND == 0 and WalkState.SUPPORT_BOTH == 0  # the default-constructed state
    state = WalkState()
    state.phase = WalkState.PHASE_STOP
    state.support = WalkState.SUPPORT_RIGHT
    assert (state.phase, state.support) == (4, 2)


def make_foot_pressure():
    msg = FootPressure()
    msg.header.stamp.sec = 1_700_000_123
    msg.header.stamp.nanosec = 456_789_012
    msg.header.frame_id = "l_sole"
    msg.forces = [0.0, 3.25, 12.5]
    return msg


def make_walk_state():
    msg = WalkState()
    msg.header.stamp.sec = 42
    msg.header.stamp.nanosec = 5_000_000
    msg.header.frame_id = "odom"
    msg.phase = WalkState.PHASE_SINGLE_SUPPORT
    msg.phase_name = "single"
    msg.support = WalkState.SUPPORT_LEFT
    msg.step_index = 7
    msg.time_in_phase = 0.75
    msg.phase_duration = 2.0
    msg.sensors_live = True
    msg.swing_contact = False
    msg.zmp_measured.x, msg.zmp_measured.y, msg.zmp_measured.z = 0.31, 0.056, 0.0
    msg.zmp_model.x, msg.zmp_model.y = 0.305, 0.05
    msg.stability_margin = 0.012
    msg.model_margin = -0.003
    msg.hip_target.x, msg.hip_target.y, msg.hip_target.z = 0.3, 0.05, 0.27
    msg.left_foot_target.x, msg.left_foot_target.y = 0.3, 0.056
    msg.right_foot_target.x, msg.right_foot_target.y, msg.right_foot_target.z = 0.35, -0.056, 0.02
    msg.hip_feedback_offset.x, msg.hip_feedback_offset.y = 0.004, -0.002
    return msg


def test_foot_pressure_round_trip():
    msg = make_foot_pressure()
    data = serialize_message(msg)
    assert isinstance(data, bytes) and len(data) > 0
    back = deserialize_message(data, FootPressure)
    assert back == msg
    assert list(back.forces) == [0.0, 3.25, 12.5]
    assert back.header.frame_id == "l_sole"
    assert (back.header.stamp.sec, back.header.stamp.nanosec) == (1_700_000_123, 456_789_012)
    other = make_foot_pressure()
    other.forces = [0.0, 3.25, 12.0]
    assert deserialize_message(data, FootPressure) != other  # equality is not trivially true


def test_walk_state_round_trip():
    msg = make_walk_state()
    back = deserialize_message(serialize_message(msg), WalkState)
    assert back == msg
    assert back.phase == WalkState.PHASE_SINGLE_SUPPORT and back.phase_name == "single"
    assert back.step_index == 7 and back.sensors_live is True and back.swing_contact is False
    assert back.right_foot_target.z == pytest.approx(0.02)
    assert back.model_margin == pytest.approx(-0.003)


def test_walk_state_nan_zmp_round_trip():
    """zmp_measured is NaN while sensors are not live: NaN must survive serialization."""
    msg = make_walk_state()
    msg.sensors_live = False
    msg.zmp_measured.x = msg.zmp_measured.y = msg.zmp_measured.z = math.nan
    back = deserialize_message(serialize_message(msg), WalkState)
    assert all(math.isnan(v) for v in (back.zmp_measured.x, back.zmp_measured.y, back.zmp_measured.z))
    assert back.zmp_model.x == pytest.approx(0.305)


def _rosbags_store():
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_KILTED)
    for name in ("FootPressure", "WalkState"):
        store.register(get_types_from_msg((MSG_DIR / f"{name}.msg").read_text(),
                                          f"pta_walker_msgs/msg/{name}"))
    return store


def _to_rosbags(store, msg):
    """The same values as a rosbags message object (built from the .msg text alone)."""
    import numpy as np

    cls = store.types[_typename(msg)]
    kwargs = {}
    for field, ftype in type(msg).get_fields_and_field_types().items():
        value = getattr(msg, field)
        if ftype.startswith("sequence<double>"):
            kwargs[field] = np.array(value, dtype=np.float64)
        elif "/" in ftype:
            kwargs[field] = _to_rosbags(store, value)
        else:
            kwargs[field] = value
    return cls(**kwargs)


def _typename(msg):
    module = type(msg).__module__.split(".")[0]
    return f"{module}/msg/{type(msg).__name__}"


def _assert_same(ours, theirs, path="msg"):
    """Field-by-field equality of an rclpy message and a rosbags one."""
    for field, ftype in type(ours).get_fields_and_field_types().items():
        a, b = getattr(ours, field), getattr(theirs, field)
        if "/" in ftype:
            _assert_same(a, b, f"{path}.{field}")
        elif ftype.startswith("sequence"):
            assert list(a) == list(b), f"{path}.{field}"
        else:
            assert a == b, f"{path}.{field}: {a!r} != {b!r}"


@pytest.mark.parametrize("make", [make_foot_pressure, make_walk_state], ids=["FootPressure", "WalkState"])
def test_cdr_agrees_with_independent_codec(make):
    """rclpy's CDR and rosbags' pure-Python codec (built from the .msg text alone) read each
    other's bytes: a reference for any other implementation (the Rust node, bag tools).
    Bytes are not compared directly: Fast CDR leaves alignment padding uninitialised."""
    store = _rosbags_store()
    msg = make()
    name = _typename(msg)
    ours = serialize_message(msg)
    theirs = bytes(store.serialize_cdr(_to_rosbags(store, msg), name))
    assert len(ours) == len(theirs)
    _assert_same(msg, store.deserialize_cdr(ours, name))
    assert deserialize_message(theirs, type(msg)) == msg


def _generated_type_hash(name):
    """RIHS01 hash that rosidl generated for msg/<name>.msg (installed next to the package)."""
    from ament_index_python.packages import get_package_share_directory

    share = Path(get_package_share_directory("pta_walker_msgs"))
    desc = json.loads((share / "msg" / f"{name}.json").read_text())
    hashes = {h["type_name"]: h["hash_string"] for h in desc["type_hashes"]}
    return hashes[f"pta_walker_msgs/msg/{name}"]


@pytest.mark.parametrize("name", ["FootPressure", "WalkState"])
def test_type_hash_matches_rosbags(name):
    """The RIHS01 type hash (carried in discovery and in bag metadata) that rosbags computes from
    the .msg text equals the generated one."""
    store = _rosbags_store()
    assert store.hash_rihs01(f"pta_walker_msgs/msg/{name}") == _generated_type_hash(name)


def test_foot_pressure_pubsub_best_effort(ros):
    """FootPressure between two participants (two rclpy contexts) with the design's best-effort
    QoS: wait for DDS matching, then for a sample equal to the one sent."""
    talker = ros.add_peer("fp_talker")
    topic = "foot_pressure/left"
    pub = talker.node.create_publisher(FootPressure, topic, FOOT_PRESSURE_QOS)
    received = ros.collect(FootPressure, topic, FOOT_PRESSURE_QOS)
    ros.wait_for_matched(pub, timeout=15.0)
    ros.wait_for_matched(received.subscription, timeout=15.0)

    sent = make_foot_pressure()
    count = {"n": 0}

    def publish_and_check():
        # best effort may drop a sample: keep publishing until one arrives
        if not received:
            count["n"] += 1
            sent.header.stamp.nanosec = count["n"]
            pub.publish(sent)
        return received

    ros.wait_for(publish_and_check, timeout=10.0, what="a FootPressure sample on " + topic)
    got = received[0]
    assert list(got.forces) == [0.0, 3.25, 12.5]
    assert got.header.frame_id == "l_sole"
    assert 1 <= got.header.stamp.nanosec <= count["n"]

    # graph metadata: the advertised type and its hash (what bag writers record)
    infos = ros.wait_for_publishers(topic, node_name="fp_talker")
    assert infos[0].topic_type == "pta_walker_msgs/msg/FootPressure"
    assert str(infos[0].topic_type_hash) == _generated_type_hash("FootPressure")
    assert infos[0].qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
