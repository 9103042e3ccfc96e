"""Recovery of bags left by a killed recorder: keep the complete MCAP chunks and append
the summary, footer and metadata.yaml (``reindex``); sqlite3 bags get their metadata.yaml
from the committed rows.

    python -m pkm_ros.bags.recovery reindex BAG"""

from __future__ import annotations

import array
import sqlite3
import struct
import sys
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import yaml

from pkm_ros.bags.mcap_format import (
    MAGIC,
    METADATA_NAME,
    NEVER,
    OP_CHANNEL,
    OP_CHUNK,
    OP_CHUNK_INDEX,
    OP_DATA_END,
    OP_FOOTER,
    OP_MESSAGE,
    OP_MESSAGE_INDEX,
    OP_METADATA,
    OP_METADATA_INDEX,
    OP_SCHEMA,
    RECORD_PREFIX,
    ROSBAG2_METADATA,
    U16,
    U32,
    U64,
    map_field,
    mcap_record,
    string_field,
    zstd,
)
from pkm_ros.bags.mcap_writer import McapBagWriter, swapped
from pkm_ros.bags.metadata import BagWriteError, Topic, bag_metadata, write_metadata_file
from pkm_ros.core.errors import PkmError


@dataclass
class McapScan:
    """What a sequential read of an MCAP file found up to its first damaged record.

    Attributes:
        schemas: Schema records by id: (name, encoding, data).
        channels: Channel records by id: (topic, schema id, metadata).
        metadata: Metadata records: name -> values.
        counts: Messages per channel id in complete chunks.
        start_ns: Earliest message log time.
        end_ns: Latest message log time.
        chunks: Complete chunks.
        end_offset: File offset after the last complete record kept.
        complete: The file ends with its summary and footer (it was closed).
    """

    schemas: dict[int, tuple[str, str, bytes]] = field(default_factory=dict)
    channels: dict[int, tuple[str, int, dict[str, str]]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start_ns: int = NEVER
    end_ns: int = 0
    chunks: int = 0
    end_offset: int = 0
    complete: bool = False

    @property
    def message_count(self) -> int:
        """Messages in complete chunks."""
        return sum(self.counts.values())


class _Cursor:
    def __init__(self, data: bytes | memoryview, pos: int = 0) -> None:
        self.data, self.pos = data, pos

    def take(self, size: int) -> bytes:
        if self.pos + size > len(self.data):
            raise EOFError
        out = bytes(self.data[self.pos:self.pos + size])
        self.pos += size
        return out

    def u16(self) -> int:
        return U16.unpack(self.take(2))[0]

    def u32(self) -> int:
        return U32.unpack(self.take(4))[0]

    def u64(self) -> int:
        return U64.unpack(self.take(8))[0]

    def string(self) -> str:
        return self.take(self.u32()).decode()

    def mapping(self) -> dict[str, str]:
        end = self.u32() + self.pos
        out = {}
        while self.pos < end:
            key = self.string()
            out[key] = self.string()
        return out


def _records(stream: BinaryIO, start: int) -> Iterator[tuple[int, int, bytes]]:
    """(offset, opcode, body) of each complete top-level record from ``start``."""
    stream.seek(start)
    while True:
        offset = stream.tell()
        prefix = stream.read(9)
        if len(prefix) < 9:
            return
        opcode, length = RECORD_PREFIX.unpack(prefix)
        body = stream.read(length)
        if len(body) < length:
            return
        yield offset, opcode, body


def _chunk_messages(body: bytes) -> list[tuple[int, int, int]] | None:
    """(channel, log time, offset) of every message of a chunk; None if it is damaged."""
    cursor = _Cursor(body)
    try:
        cursor.u64()
        cursor.u64()
        size, crc = cursor.u64(), cursor.u32()
        compression = cursor.string()
        payload = cursor.take(cursor.u64())
        if compression == "zstd":
            records = zstd.decompress(payload)
        elif compression == "":
            records = payload
        else:
            return None
    except (EOFError, zstd.ZstdError, UnicodeDecodeError):
        return None
    if len(records) != size or (crc and zlib.crc32(records) != crc):
        return None
    out = []
    pos = 0
    while pos + 9 <= size:
        opcode, length = RECORD_PREFIX.unpack_from(records, pos)
        if opcode == OP_MESSAGE:
            channel, _, log_time = struct.unpack_from("<HIQ", records, pos + 9)
            out.append((channel, log_time, pos))
        pos += 9 + length
    return out if pos == size else None


def scan_mcap(path: Path) -> McapScan:
    """Read an MCAP file record by record, as a killed writer left it.

    Stops at the first truncated or damaged record; every message of every complete chunk
    before it is counted.
    """
    scan = McapScan()
    with open(path, "rb") as stream:
        if stream.read(8) != MAGIC:
            raise BagWriteError(f"{path} is not an MCAP file (bad magic)")
        scan.end_offset = 8
        for offset, opcode, body in _records(stream, 8):
            cursor = _Cursor(body)
            try:
                if opcode == OP_SCHEMA:
                    sid = cursor.u16()
                    name, encoding = cursor.string(), cursor.string()
                    scan.schemas[sid] = (name, encoding, cursor.take(cursor.u32()))
                elif opcode == OP_CHANNEL:
                    cid, sid = cursor.u16(), cursor.u16()
                    topic, _ = cursor.string(), cursor.string()
                    scan.channels[cid] = (topic, sid, cursor.mapping())
                elif opcode == OP_METADATA:
                    name = cursor.string()
                    if name == ROSBAG2_METADATA:  # written at close: the data ends here
                        scan.end_offset = offset
                        break
                    scan.metadata[name] = cursor.mapping()
                elif opcode == OP_CHUNK:
                    messages = _chunk_messages(body)
                    if messages is None:
                        break
                    for channel, log_time, _ in messages:
                        scan.counts[channel] = scan.counts.get(channel, 0) + 1
                        scan.start_ns = min(scan.start_ns, log_time)
                        scan.end_ns = max(scan.end_ns, log_time)
                    scan.chunks += 1
                elif opcode == OP_DATA_END:
                    scan.end_offset = offset
                    break
            except (EOFError, UnicodeDecodeError):
                break
            scan.end_offset = offset + 9 + len(body)
        stream.seek(0, 2)
        if stream.tell() >= 8 + 37:
            stream.seek(-37, 2)
            tail = stream.read(37)
            scan.complete = tail[-8:] == MAGIC and tail[0] == OP_FOOTER
    return scan


def reindex(path: Path) -> int:
    """Repair a bag whose recorder was killed, as ``ros2 bag reindex`` would.

    MCAP: every complete chunk is kept; what follows the last one is cut; the message
    indexes of the last chunk are rebuilt if they were cut; the summary, footer and
    metadata.yaml (custom data from the ``pkm`` metadata record written at open) are added.
    sqlite3: the committed rows are kept (the WAL is replayed) and metadata.yaml is written
    from them and the metadata row written at open.

    Returns:
        The number of messages recovered.

    Raises:
        BagWriteError: No single storage file in ``path``, or the bag is already complete.
    """
    path = Path(path)
    if path.is_dir() and (path / "metadata.yaml").is_file():
        raise BagWriteError(f"{path} is complete (it has its metadata.yaml); nothing to reindex")
    mcaps = sorted(path.glob("*.mcap")) if path.is_dir() else []
    databases = sorted(path.glob("*.db3")) if path.is_dir() else []
    if len(databases) == 1 and not mcaps:
        return _reindex_sqlite3(databases[0])
    if len(mcaps) != 1:
        raise BagWriteError(f"{path}: expected one .mcap or .db3 file to reindex, found "
                            f"{len(mcaps) + len(databases)}")
    mcap = mcaps[0]
    scan = scan_mcap(mcap)
    with open(mcap, "rb") as stream:
        records = [r for r in _records(stream, 8) if r[0] < scan.end_offset]
    tail = _Tail(mcap, scan)
    end = 8
    rebuild: tuple[int, bytes, list[tuple[int, int, int]]] | None = None
    for i, (offset, opcode, body) in enumerate(records):
        if opcode == OP_METADATA:
            tail.index_metadata(offset, body)
        if opcode != OP_CHUNK:
            end = offset + 9 + len(body)
            continue
        messages = _chunk_messages(body)
        if messages is None:
            break
        channels = sorted({channel for channel, _, _ in messages})
        indexes = []
        for following in records[i + 1:i + 1 + len(channels)]:
            if following[1] != OP_MESSAGE_INDEX:
                break
            indexes.append(following)
        if [U16.unpack_from(b)[0] for _, _, b in indexes] != channels:
            rebuild = (offset, body, messages)  # only the last chunk can have lost them
            end = offset + 9 + len(body)
            break
        tail.add_chunk(offset, body, [(U16.unpack_from(b)[0], o, 9 + len(b))
                                      for o, _, b in indexes])
        end = indexes[-1][0] + 9 + len(indexes[-1][2]) if indexes else offset + 9 + len(body)
    tail.truncate(end)
    if rebuild is not None:
        tail.rebuild_indexes(*rebuild)
    tail.close()
    return scan.message_count


def _reindex_sqlite3(database: Path) -> int:
    """metadata.yaml of a killed recorder's sqlite3 bag, from its committed rows."""
    from rosbags.rosbag2.metadata import parse_qos

    try:
        db = sqlite3.connect(database, isolation_level=None)
        written = yaml.safe_load(db.execute("SELECT metadata FROM metadata WHERE id = 1")
                                 .fetchone()[0])
        topics = [Topic(tid, name, msgtype, "", rihs01, parse_qos(qos))
                  for tid, name, msgtype, qos, rihs01 in db.execute(
                      "SELECT id, name, type, offered_qos_profiles, type_description_hash "
                      "FROM topics ORDER BY id")]
        for topic in topics:
            topic.count = db.execute("SELECT COUNT(*) FROM messages WHERE topic_id = ?",
                                     (topic.id,)).fetchone()[0]
        start, end = db.execute("SELECT MIN(timestamp), MAX(timestamp) FROM messages").fetchone()
        db.execute("PRAGMA journal_mode=DELETE")
        db.close()
    except (sqlite3.Error, TypeError, yaml.YAMLError) as error:
        raise BagWriteError(f"cannot reindex {database}: {error}") from None
    compression = "zstd" if (written or {}).get("compression_mode") == "message" else "none"
    info = bag_metadata("sqlite3", [database.name], topics, start or 0, end or 0, compression,
                        dict((written or {}).get("custom_data") or {}))
    write_metadata_file(database.parent, info)
    return sum(t.count for t in topics)


class _Tail(McapBagWriter):
    """Adopts the data section of a truncated file and appends what ``close`` writes."""

    def __init__(self, file: Path, scan: McapScan) -> None:  # no super().__init__: adopts
        from rosbags.rosbag2.metadata import parse_qos

        self.path, self.file_name = file.parent, file.name
        self.compression = "none"  # of the metadata.yaml: MCAP compression is per chunk
        self.custom_data = dict(scan.metadata.get(METADATA_NAME, {}))
        self.closed = False
        self.chunks = 0
        self._file = open(file, "r+b")  # noqa: SIM115
        self._buffer = bytearray(0)
        self._view = memoryview(self._buffer)
        self._pos = 0
        self._metadata_indexes: list[bytes] = []
        self._chunk_indexes: list[bytes] = []
        self._schemas = {name: sid for sid, (name, _, _) in scan.schemas.items()}
        self._schema_records = [mcap_record(OP_SCHEMA, U16.pack(sid) + string_field(name)
                                        + string_field(encoding) + U32.pack(len(data)) + data)
                                for sid, (name, encoding, data) in scan.schemas.items()]
        self._channel_records = [
            mcap_record(OP_CHANNEL, U16.pack(cid) + U16.pack(sid) + string_field(topic)
                    + string_field("cdr") + map_field(meta))
            for cid, (topic, sid, meta) in scan.channels.items()]
        self.topics = []
        self._counts = [0] * (max(scan.channels, default=0) + 1)
        for cid, (topic, sid, meta) in sorted(scan.channels.items()):
            name, _, data = scan.schemas[sid]
            self.topics.append(Topic(cid, topic, name, data.decode(),
                                     meta.get("topic_type_hash", ""),
                                     parse_qos(meta.get("offered_qos_profiles", ""))))
            self._counts[cid] = scan.counts.get(cid, 0)
        self.start_ns, self.end_ns = scan.start_ns, scan.end_ns

    def index_metadata(self, offset: int, body: bytes) -> None:
        """Index a metadata record of the kept data section."""
        name = _Cursor(body).string()
        self._metadata_indexes.append(mcap_record(
            OP_METADATA_INDEX, U64.pack(offset) + U64.pack(9 + len(body)) + string_field(name)))

    def add_chunk(self, offset: int, body: bytes, indexes: list[tuple[int, int, int]]) -> None:
        """Chunk index of a kept chunk and its (channel, offset, length) message indexes."""
        cursor = _Cursor(body)
        start, end, size, _ = cursor.u64(), cursor.u64(), cursor.u64(), cursor.u32()
        compression = cursor.string()
        compressed = cursor.u64()
        offsets = b"".join(U16.pack(c) + U64.pack(o) for c, o, _ in indexes)
        self._chunk_indexes.append(mcap_record(
            OP_CHUNK_INDEX,
            U64.pack(start) + U64.pack(end) + U64.pack(offset) + U64.pack(9 + len(body))
            + U32.pack(len(offsets)) + offsets + U64.pack(sum(n for _, _, n in indexes))
            + string_field(compression) + U64.pack(compressed) + U64.pack(size)))
        self.chunks += 1

    def truncate(self, end: int) -> None:
        """Cut the file after the last complete chunk group."""
        self._file.truncate(end)
        self._file.seek(end)

    def rebuild_indexes(self, offset: int, body: bytes,
                        messages: list[tuple[int, int, int]]) -> None:
        """Write the message indexes of the last chunk again (the kill cut them)."""
        indexes = []
        for channel in sorted({c for c, _, _ in messages}):
            entries = array.array("Q")
            for c, log_time, rel in messages:
                if c == channel:
                    entries.extend((log_time, rel))
            data = entries.tobytes() if sys.byteorder == "little" else swapped(entries)
            position = self._file.tell()
            self._file.write(mcap_record(OP_MESSAGE_INDEX,
                                     U16.pack(channel) + U32.pack(len(data)) + data))
            indexes.append((channel, position, 15 + len(data)))
        self.add_chunk(offset, body, indexes)


def main(argv: list[str] | None = None) -> int:
    """``python -m pkm_ros.bags.recovery reindex BAG``: recover a killed recorder's bag."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m pkm_ros.bags.recovery",
                                     description=main.__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("reindex", help="make a killed recorder's bag readable again").add_argument(
        "bag", type=Path, help="bag directory")
    args = parser.parse_args(argv)
    try:
        count = reindex(args.bag)
    except PkmError as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return 2
    print(f"{args.bag}: recovered {count} messages; metadata.yaml written")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
