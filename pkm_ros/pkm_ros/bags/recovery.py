"""Recovery of bags left by a killed recorder or cut short by a copy: keep the complete
MCAP chunks and append the summary, footer and metadata.yaml (``reindex``); sqlite3 bags get
their metadata.yaml from the committed rows.

A bag is complete (nothing to reindex) when its storage file says so, not when it has a
metadata.yaml: an MCAP file must end with its summary, footer and closing magic, and the
message count of its summary statistics and of its chunks must be the one metadata.yaml
lists; a sqlite3 file must hold the rows metadata.yaml lists. A truncated file beside the
metadata.yaml written at close is recovered (its metadata.yaml rewritten, its custom data
kept) or refused with one line when no complete chunk is left.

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
    OP_STATISTICS,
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


FOOTER_SIZE = 9 + 20  # footer record: prefix, summary start, summary offset start, CRC


def summary_message_count(mcap: Path) -> int | None:
    """The message count of an MCAP file's summary statistics.

    Returns:
        The count, or None when the file does not end with a footer and the closing magic
        pointing at an intact summary that holds a statistics record (it was never closed, or
        it was cut after closing).
    """
    with open(mcap, "rb") as stream:
        size = stream.seek(0, 2)
        footer = size - 8 - FOOTER_SIZE
        if footer < 8:
            return None
        stream.seek(footer)
        tail = stream.read(FOOTER_SIZE + 8)
        if tail[-8:] != MAGIC or RECORD_PREFIX.unpack_from(tail) != (OP_FOOTER, 20):
            return None
        summary_start, _, crc = struct.unpack_from("<QQI", tail, 9)
        if not 8 <= summary_start <= footer:
            return None
        stream.seek(summary_start)
        summary = stream.read(footer - summary_start)
    if crc and zlib.crc32(tail[:FOOTER_SIZE - 4], zlib.crc32(summary)) != crc:
        return None
    pos = 0
    while pos + 9 <= len(summary):
        opcode, length = RECORD_PREFIX.unpack_from(summary, pos)
        if opcode == OP_STATISTICS and length >= 8 and pos + 9 + 8 <= len(summary):
            return U64.unpack_from(summary, pos + 9)[0]
        pos += 9 + length
    return None


@dataclass(frozen=True)
class ListedBag:
    """What a bag's existing metadata.yaml says about it.

    Attributes:
        message_count: Messages it lists.
        custom_data: Its custom data (written at close: what the recorder learned during the
            run, beside what it knew at open).
    """

    message_count: int
    custom_data: dict[str, str]


def listed_bag(path: Path) -> ListedBag | None:
    """The message count and custom data of ``path/metadata.yaml`` (None if it has none, or
    one that is not a rosbag2 metadata file)."""
    try:
        info = yaml.safe_load((Path(path) / "metadata.yaml").read_text(encoding="utf-8"))
        info = info["rosbag2_bagfile_information"]
        custom = info.get("custom_data") or {}
        return ListedBag(int(info["message_count"]), {str(k): str(v) for k, v in custom.items()})
    except (OSError, UnicodeDecodeError, yaml.YAMLError, TypeError, KeyError, ValueError,
            AttributeError):
        return None


def reindex(path: Path) -> int:
    """Repair a bag whose recorder was killed or whose storage file was cut, as
    ``ros2 bag reindex`` would.

    Whether there is something to repair is decided by the storage file, not by the presence
    of metadata.yaml: an MCAP file is complete when it ends with its summary, footer and
    closing magic and the messages of its summary statistics and of its chunks are the ones
    metadata.yaml lists; a sqlite3 file when it holds the rows metadata.yaml lists.

    MCAP: every complete chunk is kept; what follows the last one is cut; the message
    indexes of the last chunk are rebuilt if they were cut; the summary, footer and
    metadata.yaml are added (custom data from the ``pkm`` metadata record written at open,
    updated with the custom data of an existing metadata.yaml, written at close).
    sqlite3: the committed rows are kept (the WAL is replayed) and metadata.yaml is written
    from them and the metadata row written at open.

    Returns:
        The number of messages recovered.

    Raises:
        BagWriteError: No single storage file in ``path``; the bag is complete; its
            metadata.yaml lists messages of which the cut file keeps no complete chunk
            (nothing is changed then).
    """
    path = Path(path)
    listed = listed_bag(path) if path.is_dir() else None
    mcaps = sorted(path.glob("*.mcap")) if path.is_dir() else []
    databases = sorted(path.glob("*.db3")) if path.is_dir() else []
    if len(databases) == 1 and not mcaps:
        return _reindex_sqlite3(databases[0], listed)
    if len(mcaps) != 1:
        raise BagWriteError(f"{path}: expected one .mcap or .db3 file to reindex, found "
                            f"{len(mcaps) + len(databases)}")
    mcap = mcaps[0]
    scan = scan_mcap(mcap)
    if listed is not None:
        in_summary = summary_message_count(mcap)
        if in_summary is not None and in_summary == scan.message_count == listed.message_count:
            raise BagWriteError(
                f"{path} is complete ({mcap.name} ends with its summary and footer and holds "
                f"the {listed.message_count} messages metadata.yaml lists); nothing to reindex")
        if scan.chunks == 0 and listed.message_count > 0:
            raise BagWriteError(
                f"cannot reindex {path}: {mcap.name} ({mcap.stat().st_size} bytes) keeps no "
                f"complete chunk of the {listed.message_count} messages metadata.yaml lists; "
                "nothing changed")
    with open(mcap, "rb") as stream:
        records = [r for r in _records(stream, 8) if r[0] < scan.end_offset]
    tail = _Tail(mcap, scan)
    if listed is not None:
        tail.custom_data.update(listed.custom_data)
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


def _reindex_sqlite3(database: Path, listed: ListedBag | None = None) -> int:
    """metadata.yaml of a killed recorder's sqlite3 bag, from its committed rows (refused
    when the rows are the ones an existing metadata.yaml lists)."""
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
        if listed is not None and listed.message_count == sum(t.count for t in topics):
            db.close()
            raise BagWriteError(
                f"{database.parent} is complete ({database.name} holds the "
                f"{listed.message_count} messages metadata.yaml lists); nothing to reindex")
        start, end = db.execute("SELECT MIN(timestamp), MAX(timestamp) FROM messages").fetchone()
        db.execute("PRAGMA journal_mode=DELETE")
        db.close()
    except (sqlite3.Error, TypeError, yaml.YAMLError) as error:
        message = " ".join(str(error).split())
        raise BagWriteError(f"cannot reindex {database}: {message}") from None
    compression = "zstd" if (written or {}).get("compression_mode") == "message" else "none"
    custom = {**dict((written or {}).get("custom_data") or {}),
              **(listed.custom_data if listed is not None else {})}
    info = bag_metadata("sqlite3", [database.name], topics, start or 0, end or 0, compression,
                        custom)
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
    listed = listed_bag(args.bag) if Path(args.bag).is_dir() else None
    try:
        count = reindex(args.bag)
    except (PkmError, OSError) as error:
        message = " ".join(str(error).split())
        print(f"{parser.prog}: error: {message}", file=sys.stderr)
        return 2
    replaced = f" (the one it had listed {listed.message_count})" \
        if listed is not None and listed.message_count != count else ""
    print(f"{args.bag}: recovered {count} messages; metadata.yaml written{replaced}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
