"""The recorder process: SIGKILL leaves a bag readable to its last complete chunk, SIGINT
closes it cleanly; the streaming writer itself round-trips through two independent readers."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from support import bag_info

RECORDER = [sys.executable, "-m", "pkm_ros.nodes.recorder_node", "--ros-args"]


@contextlib.contextmanager
def publisher_node(domain: int):
    """An rclpy node publishing on /pkm/encoder_state with the loop QoS."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    from pkm_interfaces_py import convert, qos, topics

    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = Node("test_publisher", context=context)
    publisher = node.create_publisher(convert.JointState, topics.ENCODER_STATE, qos.LOOP)
    try:
        yield publisher
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def start_recorder(bag: Path, storage: str = "mcap", chunk_size: int = 16384,
                   flush_period_s: float = 0.2) -> subprocess.Popen[bytes]:
    return subprocess.Popen([*RECORDER, "-p", "experiment:=planar_p2p_computed_torque",
                             "-p", f"bag_path:={bag}", "-p", f"storage:={storage}",
                             "-p", f"chunk_size_bytes:={chunk_size}",
                             "-p", f"flush_period_s:={flush_period_s}",
                             "-p", "wait_for_loop_publishers:=false"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)


def publish_states(publisher, first: int, count: int) -> None:
    """States stamped first..first+count-1 [ms], position[0] = stamp index."""
    from pkm_interfaces_py import convert

    msg = convert.joint_state(["d1", "d3"])
    position = np.zeros(2)
    for k in range(first, first + count):
        position[0] = k
        convert.fill_joint_state(msg, k * 1_000_000, position=position)
        publisher.publish(msg)


def wait_for_subscriber(publisher, timeout_s: float = 20.0) -> None:
    deadline = time.monotonic() + timeout_s
    while publisher.get_subscription_count() < 1:
        assert time.monotonic() < deadline, "the recorder did not subscribe"
        time.sleep(0.02)


def wait_for_on_disk(count_on_disk: Callable[[], int], count: int,
                     timeout_s: float = 30.0) -> None:
    """Wait until the recorder's file holds ``count`` messages (its flush timer, 0.2 s, runs
    behind the publisher by however long a loaded machine makes it)."""
    deadline = time.monotonic() + timeout_s
    while count_on_disk() < count:
        assert time.monotonic() < deadline, f"only {count_on_disk()} of {count} flushed"
        time.sleep(0.05)


def mcap_on_disk(bag: Path) -> int:
    """Messages in the complete chunks of the bag's MCAP file so far (0 before it exists)."""
    from pkm_ros.bags.recovery import scan_mcap

    files = list(bag.glob("*.mcap"))
    return scan_mcap(files[0]).message_count if files else 0


def sqlite_on_disk(bag: Path) -> int:
    """Rows committed to the bag's sqlite3 file so far (0 before it exists)."""
    import sqlite3

    files = list(bag.glob("*.db3"))
    if not files:
        return 0
    try:
        with contextlib.closing(sqlite3.connect(f"file:{files[0]}?mode=ro", uri=True)) as db:
            return int(db.execute("SELECT COUNT(*) FROM messages").fetchone()[0])
    except sqlite3.OperationalError:  # (the table not yet created, or the file locked)
        return 0


def independent_count(mcap: Path) -> int:
    """Messages the mcap package's streaming reader yields before the file's damaged end."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader

    count = 0
    with open(mcap, "rb") as stream, contextlib.suppress(McapError, EOFError):
        for _ in NonSeekingReader(stream).iter_messages(log_time_order=False):
            count += 1
    return count


def test_sigkill_leaves_the_bag_readable_up_to_its_last_complete_chunk(tmp_path: Path,
                                                                        ros_domain: int) -> None:
    """After SIGKILL every flushed message is read back by two readers; reindex repairs it."""
    from rosbags.rosbag2 import Reader

    from pkm_ros.bags.reader import BagError, open_reader
    from pkm_ros.bags.recovery import scan_mcap

    bag = tmp_path / "bag"
    recorder = start_recorder(bag)
    try:
        with publisher_node(ros_domain) as publisher:
            wait_for_subscriber(publisher)
            publish_states(publisher, 0, 3000)
            wait_for_on_disk(lambda: mcap_on_disk(bag), 3000)  # its flush timer: 0.2 s
            publish_states(publisher, 3000, 3000)  # then killed while these arrive
            os.kill(recorder.pid, signal.SIGKILL)
            recorder.wait(timeout=10)
    finally:
        if recorder.poll() is None:
            recorder.kill()
    assert recorder.returncode == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match=r"was not closed .* reindex"):
        open_reader(bag)
    (mcap,) = bag.glob("*.mcap")
    scan = scan_mcap(mcap)
    assert not scan.complete and scan.chunks >= 2
    assert 3000 <= scan.message_count <= 6000
    assert independent_count(mcap) == scan.message_count
    out = subprocess.run([sys.executable, "-m", "pkm_ros.bags.recovery", "reindex", str(bag)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert f"recovered {scan.message_count} messages" in out.stdout
    with Reader(bag) as reader:
        (connection,) = [c for c in reader.connections if c.topic == "/pkm/encoder_state"]
        stamps = [t for _, t, _ in reader.messages(connections=[connection])]
        assert reader.storage.metadata.custom["pkm/robot"] == "planar2dof"
    assert stamps == [k * 1_000_000 for k in range(scan.message_count)]
    assert independent_count(mcap) == scan.message_count  # now complete: the same messages


def test_sigkill_of_a_sqlite3_recorder_keeps_its_committed_rows(tmp_path: Path,
                                                               ros_domain: int) -> None:
    """sqlite3: rows committed by the flush timer survive SIGKILL; reindex writes metadata."""
    from rosbags.rosbag2 import Reader

    from pkm_ros.bags.recovery import reindex

    bag = tmp_path / "bag"
    recorder = start_recorder(bag, "sqlite3")
    try:
        with publisher_node(ros_domain) as publisher:
            wait_for_subscriber(publisher)
            publish_states(publisher, 0, 1500)
            wait_for_on_disk(lambda: sqlite_on_disk(bag), 1500)
            os.kill(recorder.pid, signal.SIGKILL)
            recorder.wait(timeout=10)
    finally:
        if recorder.poll() is None:
            recorder.kill()
    assert not (bag / "metadata.yaml").exists()
    assert reindex(bag) == 1500
    with Reader(bag) as reader:
        assert [t for _, t, _ in reader.messages()] == [k * 1_000_000 for k in range(1500)]
        assert reader.storage.metadata.custom["pkm/robot"] == "planar2dof"


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_sigint_closes_the_bag_cleanly_with_metadata(tmp_path: Path, ros_domain: int,
                                                     storage: str) -> None:
    """SIGINT: exit 0, metadata.yaml v9 with counts and offered QoS, every message readable."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    bag = tmp_path / "bag"
    recorder = start_recorder(bag, storage, chunk_size=1 << 20, flush_period_s=1.0)
    try:
        with publisher_node(ros_domain) as publisher:
            wait_for_subscriber(publisher)
            publish_states(publisher, 0, 2500)
            from rclpy.duration import Duration

            publisher.wait_for_all_acked(Duration(seconds=10.0))
            time.sleep(0.5)
            recorder.send_signal(signal.SIGINT)
            out = recorder.communicate(timeout=20)[0].decode(errors="replace")
    finally:
        if recorder.poll() is None:
            recorder.kill()
    assert recorder.returncode == 0, out
    info = bag_info(bag)
    assert info["version"] == 9 and info["storage_identifier"] == storage
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert topics["/pkm/encoder_state"]["message_count"] == 2500
    (offered,) = topics["/pkm/encoder_state"]["topic_metadata"]["offered_qos_profiles"]
    assert (offered["reliability"], offered["durability"], offered["depth"]) == \
        ("reliable", "transient_local", 10000)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag) as reader:
        positions = [typestore.deserialize_cdr(raw, c.msgtype).position[0]
                     for c, _, raw in reader.messages()]
    assert positions == [float(k) for k in range(2500)]


@pytest.mark.parametrize("storage, compression", [("mcap", "none"), ("mcap", "zstd"),
                                                  ("sqlite3", "none"), ("sqlite3", "zstd")])
def test_writer_round_trips_through_rosbags_and_mcap(tmp_path: Path, storage: str,
                                                     compression: str) -> None:
    """Bytes, stamps, custom data and QoS written by BagWriter come back unchanged."""
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader

    from pkm_interfaces_py import qos
    from pkm_ros.bags import open_bag

    messages = [(k * 1000, bytes([0, 1, 0, 0]) + k.to_bytes(4, "little") + bytes(4) + bytes(
        [k % 256]) * (k % 300)) for k in range(5000)]  # a stamp-like prefix, varied sizes
    bag = tmp_path / "bag"
    with open_bag(bag, storage, compression, {"pkm/robot": "r", "pkm/text": "a\nb"},
                  chunk_size=8192) as writer:
        first = writer.add_topic("/a", "sensor_msgs/msg/JointState",
                                 [qos.offered_qos_for_bag(qos.LOOP)])
        second = writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for t, data in messages:
            writer.write(first if t % 3000 else second, t, data)
    with Reader(bag) as reader:
        assert reader.storage.metadata.custom == {"pkm/robot": "r", "pkm/text": "a\nb"}
        read = [(t, bytes(raw)) for _, t, raw in reader.messages()]
        (a,) = [c for c in reader.connections if c.topic == "/a"]
        assert a.ext.offered_qos_profiles[0].depth == 10000
    assert read == messages
    info = bag_info(bag)
    assert info["compression_mode"] == ("message" if (storage, compression) ==
                                        ("sqlite3", "zstd") else "")
    if storage == "mcap":
        with open(bag / "bag.mcap", "rb") as stream:
            reader = make_reader(stream)
            summary = reader.get_summary()
            assert {c.compression for c in summary.chunk_indexes} == \
                {"zstd" if compression == "zstd" else ""}
            assert len(summary.chunk_indexes) > 10
            assert [(m.log_time, m.data) for _, _, m in reader.iter_messages()] == messages
