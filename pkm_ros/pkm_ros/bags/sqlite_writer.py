"""rosbag2 sqlite3 writer (schema 4): rows in batches, committed on flush."""

from __future__ import annotations

import sqlite3
import sys
from pathlib import Path

import yaml

from pkm_ros.bags.metadata import Topic, qos_yaml, write_metadata_file
from pkm_ros.bags.writer import BagWriter

if sys.version_info >= (3, 14):  # pragma: no cover
    from compression import zstd
else:
    from backports import zstd

class Sqlite3BagWriter(BagWriter):
    """rosbag2 sqlite3 storage (schema 4): batched inserts, committed on every flush."""

    storage = "sqlite3"
    _SCHEMA = """
    CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
    CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL,
                          metadata TEXT NOT NULL);
    CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                        serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL,
                        type_description_hash TEXT NOT NULL);
    CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL,
                                     encoding TEXT NOT NULL,
                                     encoded_message_definition TEXT NOT NULL,
                                     type_description_hash TEXT NOT NULL);
    CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                          timestamp INTEGER NOT NULL, data BLOB NOT NULL);
    CREATE INDEX timestamp_idx ON messages (timestamp ASC);
    INSERT INTO schema(schema_version, ros_distro) VALUES (4, 'jazzy');
    """
    BATCH = 2000

    def __init__(self, path: Path, compression: str = "none",
                 custom_data: dict[str, str] | None = None, chunk_size: int = 0) -> None:
        super().__init__(path, compression, custom_data or {})
        self.file_name = f"{self.path.name}.db3"
        self._db = sqlite3.connect(self.path / self.file_name, isolation_level=None)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=OFF")
        self._db.executescript(self._SCHEMA)
        self._types: set[str] = set()
        self._rows: list[tuple[int, int, bytes]] = []
        self._compress = None
        if compression == "zstd":  # one reused context: 2 us a message instead of 20
            compressor = zstd.ZstdCompressor()
            flush_frame = zstd.ZstdCompressor.FLUSH_FRAME
            self._compress = lambda data: compressor.compress(data, mode=flush_frame)
        self._db.execute("INSERT INTO metadata(metadata_version, metadata) VALUES(9, ?)",
                         (yaml.safe_dump(self._info([self.file_name])),))

    def _register(self, topic: Topic) -> None:
        if topic.msgtype not in self._types:
            self._types.add(topic.msgtype)
            self._db.execute(
                "INSERT INTO message_definitions (topic_type, encoding, "
                "encoded_message_definition, type_description_hash) VALUES(?, ?, ?, ?)",
                (topic.msgtype, "ros2msg", topic.msgdef, topic.rihs01))
        self._db.execute("INSERT INTO topics VALUES(?, ?, ?, ?, ?, ?)",
                         (topic.id, topic.name, topic.msgtype, "cdr", qos_yaml(topic.qos),
                          topic.rihs01))

    def write(self, topic_id: int, t_ns: int, data: bytes) -> None:
        """Queue one row; a full batch is inserted and committed."""
        if self.closed:
            return
        if self._compress is not None:
            data = self._compress(data)
        self._rows.append((topic_id, t_ns, data))
        self._counts[topic_id] += 1
        if t_ns < self.start_ns:
            self.start_ns = t_ns
        if t_ns > self.end_ns:
            self.end_ns = t_ns
        if len(self._rows) >= self.BATCH:
            self.flush()

    def flush(self) -> None:
        """Insert and commit the queued rows."""
        if self.closed or not self._rows:
            return
        self._db.execute("BEGIN")
        self._db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES(?, ?, ?)",
                             self._rows)
        self._db.execute("COMMIT")
        self._rows.clear()

    def close(self) -> None:
        """Commit, store the final metadata in the database too, leave a plain journal."""
        if self.closed:
            return
        self.flush()
        self.closed = True
        info = self._info([self.file_name])
        self._db.execute("UPDATE metadata SET metadata = ? WHERE id = 1",
                         (yaml.safe_dump(info, default_flow_style=False),))
        self._db.execute("PRAGMA journal_mode=DELETE")
        self._db.close()
        write_metadata_file(self.path, info)
