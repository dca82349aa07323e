"""Bags written by the Rust writer (examples/bag_demo.rs), read by third-party readers.

- rosbags (`rosbags.highlevel.AnyReader`), with no type registration: every type, the
  project's pta_walker_msgs included, is built from the schemas stored in the bag.
- mcap + mcap-ros2-support (`mcap_ros2.decoder.DecoderFactory`), indexed and streaming.
- A `kill -9` during recording: what each reader makes of the file, and after
  `bag_demo recover`.
"""

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest

import mcap.reader as mcap_reader
import mcap_ros2.decoder as mcap_ros2_decoder
from rosbags import highlevel

from bag_helpers import cargo_example, example_binary


def to_plain(obj):
    """Decoded message (rosbags dataclass, mcap_ros2 namespace, numpy array) -> plain data."""
    if hasattr(obj, "__dataclass_fields__"):
        return {k: to_plain(getattr(obj, k)) for k in obj.__dataclass_fields__}
    slots = getattr(type(obj), "__slots__", None)
    if slots and not isinstance(obj, (str, bytes, int, float)):
        return {k: to_plain(getattr(obj, k)) for k in slots}
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if isinstance(obj, (list, tuple)):
        return [to_plain(x) for x in obj]
    if isinstance(obj, bytes) and len(obj) == 1:
        return obj[0]
    return obj


def assert_same(got, expected, where=""):
    if isinstance(expected, dict):
        assert isinstance(got, dict), f"{where}: {got!r}"
        for k, v in expected.items():
            assert k in got, f"{where}.{k} missing in {sorted(got)}"
            assert_same(got[k], v, f"{where}.{k}")
    elif isinstance(expected, list):
        assert len(got) == len(expected), f"{where}: {got!r} != {expected!r}"
        for i, (g, e) in enumerate(zip(got, expected)):
            assert_same(g, e, f"{where}[{i}]")
    elif isinstance(expected, float):
        assert float(got) == expected, f"{where}: {got} != {expected}"
    else:
        assert got == expected, f"{where}: {got!r} != {expected!r}"


@pytest.fixture(scope="module")
def demo_bag(tmp_path_factory):
    bag = tmp_path_factory.mktemp("bags") / "demo"
    out = cargo_example("bag_demo", "write", str(bag))
    expected = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert len(expected) == 21
    return bag, expected


def test_rosbags_reads_bag_directory_without_registered_types(demo_bag):
    bag, expected = demo_bag
    with highlevel.AnyReader([bag]) as reader:
        assert reader.message_count == len(expected)
        conns = {c.topic: c for c in reader.connections}
        assert set(conns) == {e["topic"] for e in expected}
        for c in conns.values():
            assert c.msgtype == next(e["type"] for e in expected if e["topic"] == c.topic)
            assert c.digest.startswith("RIHS01_")  # type_description_hash of metadata.yaml
            assert c.ext.serialization_format == "cdr"
            assert len(c.ext.offered_qos_profiles) == 1
        assert conns["/foot_pressure/left"].ext.offered_qos_profiles[0].depth == 5
        got = []
        for conn, timestamp, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            got.append((conn.topic, timestamp, to_plain(msg)))
    assert [(t, ts) for t, ts, _ in got] == [(e["topic"], e["log_time"]) for e in expected]
    for (topic, _, fields), e in zip(got, expected):
        assert_same(fields, e["fields"], topic)


def test_rosbags_reads_the_bare_mcap_file(demo_bag):
    bag, expected = demo_bag
    with highlevel.AnyReader([bag / "demo_0.mcap"]) as reader:
        n = 0
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            n += 1
    assert n == len(expected)


def test_mcap_ros2_decodes_every_message(demo_bag):
    bag, expected = demo_bag
    with open(bag / "demo_0.mcap", "rb") as f:
        reader = mcap_reader.make_reader(
            f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()]
        )
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary.statistics.message_count == len(expected)
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        md = list(reader.iter_metadata())
        assert [m.name for m in md] == ["rosbag2"]
        assert "serialized_metadata" in md[0].metadata
        got = [
            (channel.topic, message.log_time, to_plain(decoded))
            for _, channel, message, decoded in reader.iter_decoded_messages()
        ]
    assert [(t, ts) for t, ts, _ in got] == [(e["topic"], e["log_time"]) for e in expected]
    for (topic, _, fields), e in zip(got, expected):
        assert_same(fields, e["fields"], topic)


def streaming_messages(path: Path):
    """Messages the non-seeking mcap reader yields before the file ends (or breaks)."""
    out, stopped = [], None
    with open(path, "rb") as f:
        reader = mcap_reader.NonSeekingReader(
            f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()]
        )
        try:
            # log_time_order=False: yield as read; True would buffer everything first and
            # lose it all at the truncated end.
            for _, channel, message, decoded in reader.iter_decoded_messages(
                log_time_order=False
            ):
                out.append((channel.topic, message.log_time, to_plain(decoded)))
        except Exception as e:  # the truncated end
            stopped = e
    return out, stopped


@pytest.fixture(scope="module")
def demo_binary():
    return example_binary("bag_demo")


def test_kill_9_leaves_a_readable_file_and_recover_completes_it(demo_binary, tmp_path):
    bag = tmp_path / "killed"
    proc = subprocess.Popen([str(demo_binary), "hang", str(bag)], stdout=subprocess.PIPE, text=True)
    try:
        expected = []
        for line in proc.stdout:
            if line.startswith("{"):
                expected.append(json.loads(line))
            elif line.startswith("recorded"):
                break
        mcap_file = bag / "killed_0.mcap"
        # Wait (bounded) until the flush has put the first batch on disk; no fixed sleep.
        deadline = time.monotonic() + 10
        got = []
        while time.monotonic() < deadline:
            got, _ = streaming_messages(mcap_file)
            if len(got) >= len(expected):
                break
            time.sleep(0.05)
        time.sleep(0.3)  # let the process sit between flushes with an open chunk
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    assert not (bag / "metadata.yaml").exists()

    # 1. Streaming mcap reader: every flushed message, decoded; stops at the end.
    got, stopped = streaming_messages(mcap_file)
    assert len(got) >= len(expected), stopped
    for (topic, ts, fields), e in zip(got, expected):
        assert (topic, ts) == (e["topic"], e["log_time"])
        assert_same(fields, e["fields"], topic)

    # 2. Indexed mcap reader and rosbags need the footer / metadata.yaml: they refuse.
    with open(mcap_file, "rb") as f, pytest.raises(Exception):
        list(mcap_reader.make_reader(f).iter_messages())
    with pytest.raises(Exception):
        with highlevel.AnyReader([bag]):
            pass
    with pytest.raises(Exception, match="magic"):
        with highlevel.AnyReader([mcap_file]):
            pass

    # 3. After recovery, both read everything that was flushed.
    res = subprocess.run(
        [str(demo_binary), "recover", str(bag)], capture_output=True, text=True, check=True
    )
    report = json.loads(res.stdout)
    assert report["was_complete"] is False
    assert report["message_count"] == len(got)
    with highlevel.AnyReader([bag]) as reader:
        rb = [(c.topic, ts, to_plain(reader.deserialize(raw, c.msgtype)))
              for c, ts, raw in reader.messages()]
    assert len(rb) == len(got)
    for (topic, ts, fields), e in zip(rb, expected):
        assert (topic, ts) == (e["topic"], e["log_time"])
        assert_same(fields, e["fields"], topic)
    with open(mcap_file, "rb") as f:
        reader = mcap_reader.make_reader(f)
        assert reader.get_summary().statistics.message_count == len(got)
