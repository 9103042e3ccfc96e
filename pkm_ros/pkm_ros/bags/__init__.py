"""Streaming, crash-safe rosbag2 v9 writer (MCAP or sqlite3) and recovery of killed bags.

Pure Python, no rclpy. The recorder hands it the raw CDR bytes of every loop message.

MCAP layout (profile ``ros2``, schema encoding ``ros2msg``, message encoding ``cdr``, as
rosbag2's MCAP plugin writes it): magic, header, a ``pkm`` metadata record holding the bag's
custom data, every schema and channel (outside chunks, so they precede any chunk), then
chunks, each followed by its message-index records. A chunk is built in one preallocated
buffer (no per-message allocation beyond the index entries), closed when it reaches
``chunk_size`` bytes or when :meth:`BagWriter.flush` is called (the recorder does every
``flush_period_s``), optionally zstd-compressed, written and flushed to the OS at once. A
process killed at any instant therefore leaves a file that holds every message of every
closed chunk; :func:`reindex` turns such a file back into a complete bag. ``close`` appends
the rosbag2 metadata record, the summary (schemas, channels, statistics, chunk and metadata
indexes, summary offsets) and the footer, then writes ``metadata.yaml``.

sqlite3 layout: rosbag2 schema version 4 (as rosbags and Jazzy write it), WAL journal,
rows inserted in batches and committed every ``flush`` (a killed recorder loses at most the
batch in flight); zstd compression is rosbag2's per-message mode.
"""

from __future__ import annotations

from pathlib import Path

from pkm_ros.bags.mcap_writer import McapBagWriter
from pkm_ros.bags.metadata import DEFAULT_CHUNK_SIZE, STORAGES, BagWriteError
from pkm_ros.bags.sqlite_writer import Sqlite3BagWriter
from pkm_ros.bags.writer import BagWriter


def open_bag(path: Path, storage: str = "mcap", compression: str = "none",
             custom_data: dict[str, str] | None = None,
             chunk_size: int = DEFAULT_CHUNK_SIZE) -> BagWriter:
    """Create a bag directory and its storage file.

    Args:
        path: Bag directory (must not exist).
        storage: ``mcap`` or ``sqlite3``.
        compression: ``none`` or ``zstd`` (MCAP: zstd chunks; sqlite3: zstd messages).
        custom_data: rosbag2 custom data (metadata.yaml ``custom_data``), also written at open
            so a killed recorder's bag keeps it.
        chunk_size: MCAP chunk size [bytes] (a chunk is what a SIGKILL can cost at most).
    """
    if storage == "mcap":
        return McapBagWriter(path, compression, custom_data, chunk_size)
    if storage == "sqlite3":
        return Sqlite3BagWriter(path, compression, custom_data)
    raise BagWriteError(f"storage: expected one of {STORAGES}, got {storage!r}")
