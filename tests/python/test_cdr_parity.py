"""Byte-for-byte CDR parity between the Rust message structs and rclpy's generated classes.

`examples/cdr_dump.rs` prints the wire bytes a ros2-client publisher sends for a fixed
instance of every message type the node uses. This test builds the same instances with rclpy
and compares them with `rclpy.serialization.serialize_message` (encapsulation header
included). Build the example first: `cargo build --release --example cdr_dump` (the debug
build works too; the newer of the two is used, or set PTA_CDR_DUMP to a binary).
"""

import importlib
import json
import os
import subprocess
from pathlib import Path

import pytest
from rclpy.serialization import deserialize_message, serialize_message

REPO = Path(__file__).resolve().parents[2]


def _dump_binary() -> Path:
    env = os.environ.get("PTA_CDR_DUMP")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    found = [
        p
        for p in (target / "release/examples/cdr_dump", target / "debug/examples/cdr_dump")
        if p.is_file()
    ]
    if not found:
        pytest.fail(
            "examples/cdr_dump is not built: run `cargo build --release --example cdr_dump` "
            f"in {REPO}"
        )
    return max(found, key=lambda p: p.stat().st_mtime)


@pytest.fixture(scope="module")
def rust_dump():
    out = subprocess.run(
        [str(_dump_binary())], check=True, capture_output=True, text=True, timeout=60
    ).stdout
    cases = {}
    for line in out.splitlines():
        rec = json.loads(line)
        cases[(rec["type"], rec["case"])] = bytes.fromhex(rec["hex"])
    return cases


def _cls(ros_type: str):
    pkg, _, name = ros_type.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def _set(obj, /, **fields):
    for k, v in fields.items():
        setattr(obj, k, v)
    return obj


def _time(sec, nanosec):
    return _set(_cls("builtin_interfaces/msg/Time")(), sec=sec, nanosec=nanosec)


def _header(sec, nanosec, frame):
    return _set(_cls("std_msgs/msg/Header")(), stamp=_time(sec, nanosec), frame_id=frame)


def _point(x, y, z):
    return _set(_cls("geometry_msgs/msg/Point")(), x=x, y=y, z=z)


def _vector(x, y, z):
    return _set(_cls("geometry_msgs/msg/Vector3")(), x=x, y=y, z=z)


def _duration_ns(ns):
    sec, nanosec = divmod(ns, 1_000_000_000)
    return _set(_cls("builtin_interfaces/msg/Duration")(), sec=sec, nanosec=nanosec)


def _traj_point(k):
    t = k * 0.005
    return _set(
        _cls("trajectory_msgs/msg/JointTrajectoryPoint")(),
        positions=[0.1 + t, -0.2 - t, 0.3],
        velocities=[1.0, -1.0, 0.0],
        accelerations=[-9.5, 0.25, 4.0],
        effort=[],
        time_from_start=_duration_ns(5_000_000 * k),
    )


def _kv(key, value):
    return _set(_cls("diagnostic_msgs/msg/KeyValue")(), key=key, value=value)


def _status(level, name, message, hw, values):
    DS = _cls("diagnostic_msgs/msg/DiagnosticStatus")
    return _set(DS(), level=getattr(DS, level), name=name, message=message,
                hardware_id=hw, values=values)


def _log():
    Log = _cls("rcl_interfaces/msg/Log")
    return _set(Log(), stamp=_time(1_700_000_001, 42), level=Log.WARN,
                name="robot1.pta_walker", msg="odd msg!", file="src/ros/node.rs",
                function="run", line=123)


def _walk_state():
    WS = _cls("pta_walker_msgs/msg/WalkState")
    return _set(
        WS(),
        header=_header(1_700_000_002, 5_000_000, "odom"),
        phase=WS.PHASE_SINGLE_SUPPORT,
        phase_name="single",
        support=WS.SUPPORT_LEFT,
        step_index=7,
        time_in_phase=0.42,
        phase_duration=2.0,
        sensors_live=True,
        swing_contact=False,
        zmp_measured=_point(0.01, -0.02, 0.0),
        zmp_model=_point(0.015, -0.025, 0.0),
        stability_margin=0.031,
        model_margin=-0.004,
        hip_target=_point(0.05, 0.056, 0.28),
        left_foot_target=_point(0.0, 0.056, 0.0),
        right_foot_target=_point(0.1, -0.056, 0.012),
        hip_feedback_offset=_vector(-0.001, 0.002, 0.0),
    )


# (type, case) -> builder. Mirrors examples/cdr_dump.rs.
BUILDERS = {
    ("builtin_interfaces/msg/Time", "negative_sec"): lambda: _time(-5, 123_456_789),
    ("builtin_interfaces/msg/Duration", "negative"): lambda: _duration_ns(-250_000_000),
    ("std_msgs/msg/Header", "odd_frame"): lambda: _header(1_700_000_000, 5, "l_sole"),
    ("std_msgs/msg/Header", "empty_frame"): lambda: _header(0, 0, ""),
    ("geometry_msgs/msg/Point", "basic"): lambda: _point(1.5, -2.25, 1e-3),
    ("geometry_msgs/msg/Vector3", "basic"): lambda: _vector(0.1, -0.2, 3e8),
    ("geometry_msgs/msg/Twist", "basic"): lambda: _set(
        _cls("geometry_msgs/msg/Twist")(),
        linear=_vector(0.05, 0.0, 0.0), angular=_vector(0.0, 0.0, -0.3)),
    ("geometry_msgs/msg/PointStamped", "odd_frame"): lambda: _set(
        _cls("geometry_msgs/msg/PointStamped")(),
        header=_header(3, 999_999_999, "odom"), point=_point(0.01, -0.02, 0.0)),
    ("trajectory_msgs/msg/JointTrajectoryPoint", "mixed"): lambda: _set(
        _cls("trajectory_msgs/msg/JointTrajectoryPoint")(),
        positions=[0.1, -0.2, 0.3], velocities=[1.0, -1.0], accelerations=[],
        effort=[2.5], time_from_start=_duration_ns(5_000_000)),
    ("trajectory_msgs/msg/JointTrajectory", "window"): lambda: _set(
        _cls("trajectory_msgs/msg/JointTrajectory")(),
        header=_header(1_700_000_000, 250_000_000, "base_link"),
        joint_names=["r_hip_roll", "r_knee", "l_ankle_pitch"],
        points=[_traj_point(k) for k in (1, 2, 3)]),
    ("trajectory_msgs/msg/JointTrajectory", "empty"): lambda: _cls(
        "trajectory_msgs/msg/JointTrajectory")(),
    ("sensor_msgs/msg/JointState", "partial"): lambda: _set(
        _cls("sensor_msgs/msg/JointState")(), header=_header(7, 8, ""),
        name=["a", "bc"], position=[1.0, 2.0], velocity=[-0.5], effort=[]),
    ("rosgraph_msgs/msg/Clock", "basic"): lambda: _set(
        _cls("rosgraph_msgs/msg/Clock")(), clock=_time(12, 345)),
    ("diagnostic_msgs/msg/KeyValue", "basic"): lambda: _kv("rate_hz", "199.8"),
    ("diagnostic_msgs/msg/DiagnosticStatus", "warn"): lambda: _status(
        "WARN", "pta_walker: timing", "late ticks", "dany",
        [_kv("overruns", "3"), _kv("max_late_ms", "1.25")]),
    ("diagnostic_msgs/msg/DiagnosticArray", "two"): lambda: _set(
        _cls("diagnostic_msgs/msg/DiagnosticArray")(), header=_header(100, 1, ""),
        status=[_status("OK", "a", "", "", []),
                _status("ERROR", "bcd", "x", "hw1", [_kv("k", "")])]),
    ("rcl_interfaces/msg/Log", "basic"): _log,
    ("rcl_interfaces/msg/Log", "basic_ros2_client"): _log,
    ("pta_walker_msgs/msg/FootPressure", "three"): lambda: _set(
        _cls("pta_walker_msgs/msg/FootPressure")(),
        header=_header(1_700_000_000, 1_000, "l_sole"), forces=[1.25, 0.0, 9.5]),
    ("pta_walker_msgs/msg/FootPressure", "empty"): lambda: _set(
        _cls("pta_walker_msgs/msg/FootPressure")(), header=_header(0, 0, "r_sole"), forces=[]),
    ("pta_walker_msgs/msg/WalkState", "single_support"): _walk_state,
}


# Sizes of CDR primitives, by the names rosidl's get_fields_and_field_types() uses.
_PRIM = {
    "boolean": 1, "octet": 1, "char": 1, "uint8": 1, "int8": 1, "uint16": 2, "int16": 2,
    "uint32": 4, "int32": 4, "float": 4, "uint64": 8, "int64": 8, "double": 8,
}


def padding_offsets(msg):
    """Byte offsets (in the wire form, header included) that CDR alignment fills.

    rclpy (Fast CDR) leaves alignment padding uninitialised, so those bytes carry whatever
    was in memory; RustDDS writes zeros. Only the other bytes are compared.
    """
    pad = set()
    pos = 0  # offset in the body; alignment is relative to the body start

    def align(n):
        nonlocal pos
        n = min(n, 8)
        while pos % n:
            pad.add(4 + pos)
            pos += 1

    def value(typ, v):
        nonlocal pos
        if typ in _PRIM:
            align(_PRIM[typ])
            pos += _PRIM[typ]
        elif typ == "string":
            align(4)
            pos += 4 + len(v.encode()) + 1
        elif typ.startswith("sequence<"):
            inner = typ[len("sequence<"):-1]
            align(4)
            pos += 4
            for item in v:
                value(inner, item)
        else:
            for name, sub in v.get_fields_and_field_types().items():
                value(sub, getattr(v, name))

    value("msg", msg)
    return pad, 4 + pos


def test_every_rust_case_has_a_python_builder(rust_dump):
    assert set(rust_dump) == set(BUILDERS)


@pytest.mark.parametrize("key", sorted(BUILDERS), ids=lambda k: f"{k[0]}:{k[1]}")
def test_bytes_match_rclpy(rust_dump, key):
    ros_type, _ = key
    if ros_type.startswith("pta_walker_msgs/"):
        try:
            importlib.import_module("pta_walker_msgs.msg")
        except ImportError as e:  # never skip: say what is missing
            pytest.fail(f"pta_walker_msgs is not built into this venv ({e}); see tests/run_all.sh")
    msg = BUILDERS[key]()
    expected = serialize_message(msg)
    got = rust_dump[key]
    pad, size = padding_offsets(msg)
    assert len(got) == size, f"rust {len(got)} bytes, CDR layout says {size}"
    # rmw_fastrtps sizes the buffer with get_serialized_size(), which counts 8-byte alignment
    # after an empty float64[] even though nothing follows it there; the extra tail bytes are
    # uninitialised and no reader looks at them. So rclpy's buffer may be longer.
    assert len(expected) >= size, f"rclpy {len(expected)} bytes, CDR layout says {size}"
    diff = [i for i in range(size) if i not in pad and got[i] != expected[i]]
    assert not diff, (
        f"{ros_type} ({key[1]}): data bytes differ at {diff[:8]}\n"
        f"rust  {got.hex()}\nrclpy {expected[:size].hex()}"
    )
    assert all(got[i] == 0 for i in pad), "RustDDS should write zero padding"
    # And rclpy reads the Rust bytes back into an equal message.
    assert deserialize_message(got, type(msg)) == msg
