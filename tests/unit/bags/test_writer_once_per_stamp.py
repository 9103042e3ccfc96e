"""`stamped_writer(topic, once_per_stamp=True)`, in both storages: a message identical to one
already written at its stamp is skipped, and the topic's distinct stamps are counted."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest

from pkm_ros.bags import open_bag


def stamped(sec: int, nanosec: int, payload: bytes) -> bytes:
    """CDR-like bytes: encapsulation, then the header stamp the writer reads at offset 4."""
    return b"\x00\x01\x00\x00" + struct.pack("<iI", sec, nanosec) + payload


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_repeated_message_at_its_stamp_is_written_once(tmp_path: Path, storage: str) -> None:
    """Same bytes at the same stamp: written once; other bytes at that stamp, or the same
    bytes at a later stamp: written; three stamps counted."""
    bag = open_bag(tmp_path / "bag", storage, "none", {})
    once = bag.add_topic("/a", "std_msgs/msg/Header")
    every = bag.add_topic("/b", "std_msgs/msg/Header")
    write_once = bag.stamped_writer(once, once_per_stamp=True)
    write_every = bag.stamped_writer(every)
    first, answer = stamped(0, 500, b"x"), stamped(0, 500, b"y")
    for data in (first, first, answer, first, stamped(0, 600, b"x"), stamped(1, 0, b"x"),
                 stamped(1, 0, b"x")):
        write_once(data)
        write_every(data)
    assert bag.message_count == 4 + 7
    assert bag.distinct_stamps(once) == 3
    bag.close()
    counts = {t.name: t.count for t in bag.topics}
    assert counts == {"/a": 4, "/b": 7}
