"""Streaming MCAP writer: chunks built in one preallocated buffer, written as they fill
or on flush (a killed recorder loses at most one chunk), summary and footer on close."""

from __future__ import annotations

import array
import sys
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import yaml

from pkm_interfaces_py.cdr import STAMP
from pkm_ros.bags.mcap_format import (
    LIBRARY,
    MAGIC,
    MESSAGE,
    METADATA_NAME,
    NEVER,
    OP_CHANNEL,
    OP_CHUNK,
    OP_CHUNK_INDEX,
    OP_DATA_END,
    OP_FOOTER,
    OP_HEADER,
    OP_MESSAGE,
    OP_MESSAGE_INDEX,
    OP_METADATA,
    OP_METADATA_INDEX,
    OP_SCHEMA,
    OP_STATISTICS,
    OP_SUMMARY_OFFSET,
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
from pkm_ros.bags.metadata import (
    DEFAULT_CHUNK_SIZE,
    BagWriteError,
    Topic,
    qos_yaml,
    write_metadata_file,
)
from pkm_ros.bags.writer import BagWriter


class McapBagWriter(BagWriter):
    """Chunked MCAP storage written incrementally; see the module docstring for the layout."""

    storage = "mcap"

    def __init__(self, path: Path, compression: str = "none",
                 custom_data: dict[str, str] | None = None,
                 chunk_size: int = DEFAULT_CHUNK_SIZE) -> None:
        super().__init__(path, compression, custom_data or {})
        if chunk_size < 1024:
            raise BagWriteError(f"chunk_size: expected >= 1024 bytes, got {chunk_size}")
        self.file_name = f"{self.path.name}.mcap"
        self._file: BinaryIO = open(self.path / self.file_name, "xb")  # noqa: SIM115
        self.chunk_size = chunk_size
        self._buffer = bytearray(chunk_size + (64 << 10))
        self._view = memoryview(self._buffer)
        self._pos = 0
        self._chunk_start = NEVER
        self._chunk_end = 0
        self._indexes: list[array.array] = [array.array("Q")]
        self._writers: dict[int, Callable[..., None]] = {}  # `write`'s, made on first use
        self._chunk_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._schemas: dict[str, int] = {}
        self._schema_records: list[bytes] = []
        self._channel_records: list[bytes] = []
        self.chunks = 0
        # One compression context for the whole run (a fresh one per chunk made RSS creep).
        self._compressor = zstd.ZstdCompressor() if compression == "zstd" else None
        self._file.write(MAGIC)
        self._file.write(mcap_record(OP_HEADER, string_field("ros2") + string_field(LIBRARY)))
        self._write_metadata(METADATA_NAME, self.custom_data)
        self._file.flush()

    # -- registration ---------------------------------------------------------------------------
    def _register(self, topic: Topic) -> None:
        schema_id = self._schemas.get(topic.msgtype)
        if schema_id is None:
            schema_id = len(self._schemas) + 1
            self._schemas[topic.msgtype] = schema_id
            data = topic.msgdef.encode()
            record = mcap_record(OP_SCHEMA, U16.pack(schema_id) + string_field(topic.msgtype)
                             + string_field("ros2msg") + U32.pack(len(data)) + data)
            self._schema_records.append(record)
            self._file.write(record)
        metadata = {"offered_qos_profiles": qos_yaml(topic.qos), "topic_type_hash": topic.rihs01}
        record = mcap_record(OP_CHANNEL, U16.pack(topic.id) + U16.pack(schema_id)
                         + string_field(topic.name) + string_field("cdr") + map_field(metadata))
        self._channel_records.append(record)
        self._file.write(record)
        self._file.flush()
        self._indexes.append(array.array("Q"))

    def _write_metadata(self, name: str, values: dict[str, str]) -> None:
        offset = self._file.tell()
        record = mcap_record(OP_METADATA, string_field(name) + map_field(values))
        self._file.write(record)
        self._metadata_indexes.append(mcap_record(
            OP_METADATA_INDEX, U64.pack(offset) + U64.pack(len(record)) + string_field(name)))

    # -- hot path -------------------------------------------------------------------------------
    def stamped_writer(self, topic_id: int, once_per_stamp: bool = False,
                       stamp_offset: int = 4) -> Callable[[bytes], None]:
        """`BagWriter.stamped_writer` as one closure (this runs for every loop message: one
        Python call, everything it needs bound once)."""
        return self._message_writer(topic_id, once_per_stamp, stamp_offset)

    def write(self, topic_id: int, t_ns: int, data: bytes) -> None:
        """Append one message to the open chunk (closing it when it is full)."""
        if self.closed:
            return
        writer = self._writers.get(topic_id)
        if writer is None:
            writer = self._writers[topic_id] = self._message_writer(topic_id)
        writer(data, t_ns)

    def _message_writer(self, topic_id: int, once_per_stamp: bool = False,
                        stamp_offset: int = 4) -> Callable[..., None]:
        """``write(data, t_ns=None)`` for one topic: append to the open chunk (closing it when
        it is full) at bag time ``t_ns``, or at the message's stamp (at ``stamp_offset``)
        when it is None; ``once_per_stamp`` as in `BagWriter.stamped_writer`."""
        append = self._indexes[topic_id].append
        counts = self._counts
        stamps, latest = self._stamps, self._last_ns
        pack = MESSAGE.pack_into
        unpack = STAMP.unpack_from
        seen: list[bytes] = []
        last_ns = -1

        def write(data: bytes, t_ns: int | None = None) -> None:
            nonlocal last_ns
            if self.closed:
                return
            if t_ns is None:
                sec, nanosec = unpack(data, stamp_offset)
                t_ns = sec * 1_000_000_000 + nanosec
            if once_per_stamp:
                if t_ns != last_ns:
                    last_ns = latest[topic_id] = t_ns
                    seen.clear()
                    stamps[topic_id] += 1
                elif data in seen:
                    return
                seen.append(data)
            pos = self._pos
            size = len(data)
            end = pos + 31 + size
            if end > len(self._buffer):
                self._grow(end)
            buffer = self._buffer
            pack(buffer, pos, OP_MESSAGE, 22 + size, topic_id, 0, t_ns, t_ns)
            buffer[pos + 31:end] = data
            append(t_ns)
            append(pos)
            counts[topic_id] += 1
            self._pos = end
            if t_ns < self._chunk_start:
                self._chunk_start = t_ns
            if t_ns > self._chunk_end:
                self._chunk_end = t_ns
            if end >= self.chunk_size:
                self._close_chunk()

        return write

    def _grow(self, needed: int) -> None:
        """A message larger than the buffer's spare room: enlarge it (rare, kept afterwards)."""
        self._view.release()
        self._buffer.extend(bytes(needed - len(self._buffer) + (64 << 10)))
        self._view = memoryview(self._buffer)

    # -- chunks ---------------------------------------------------------------------------------
    def _close_chunk(self) -> None:
        size = self._pos
        if size == 0:
            return
        records = self._view[:size]
        crc = zlib.crc32(records)
        if self.compression == "zstd":
            payload: bytes | memoryview = self._compressor.compress(
                records, mode=zstd.ZstdCompressor.FLUSH_FRAME)
            compression = "zstd"
        else:
            payload, compression = records, ""
        head = (U64.pack(self._chunk_start) + U64.pack(self._chunk_end) + U64.pack(size)
                + U32.pack(crc) + string_field(compression) + U64.pack(len(payload)))
        chunk_offset = self._file.tell()
        write = self._file.write
        write(RECORD_PREFIX.pack(OP_CHUNK, len(head) + len(payload)))
        write(head)
        write(payload)
        chunk_length = 9 + len(head) + len(payload)
        index_offsets = b""
        index_start = chunk_offset + chunk_length
        offset = index_start
        for topic_id in range(1, len(self._indexes)):
            entries = self._indexes[topic_id]
            if not entries:
                continue
            body = entries.tobytes() if sys.byteorder == "little" else swapped(entries)
            write(RECORD_PREFIX.pack(OP_MESSAGE_INDEX, 6 + len(body)))
            write(U16.pack(topic_id) + U32.pack(len(body)))
            write(body)
            index_offsets += U16.pack(topic_id) + U64.pack(offset)
            offset += 15 + len(body)
            del entries[:]
        self._file.flush()
        self._chunk_indexes.append(mcap_record(
            OP_CHUNK_INDEX,
            U64.pack(self._chunk_start) + U64.pack(self._chunk_end) + U64.pack(chunk_offset)
            + U64.pack(chunk_length) + U32.pack(len(index_offsets)) + index_offsets
            + U64.pack(offset - index_start) + string_field(compression) + U64.pack(len(payload))
            + U64.pack(size)))
        self.start_ns = min(self.start_ns, self._chunk_start)
        self.end_ns = max(self.end_ns, self._chunk_end)
        self.chunks += 1
        self._pos = 0
        self._chunk_start, self._chunk_end = NEVER, 0

    def flush(self) -> None:
        """Close the open chunk and hand it to the OS (survives SIGKILL, not power loss)."""
        if not self.closed:
            self._close_chunk()

    def close(self) -> None:
        """Last chunk, rosbag2 metadata record, summary, footer and metadata.yaml."""
        if self.closed:
            return
        self._close_chunk()
        self.closed = True
        info = self._info([self.file_name])
        self._write_metadata(ROSBAG2_METADATA, {"serialized_metadata": yaml.safe_dump(
            info, default_flow_style=False).strip()})
        self._file.write(mcap_record(OP_DATA_END, U32.pack(0)))
        summary_start = self._file.tell()
        statistics = (U64.pack(sum(self._counts)) + U16.pack(len(self._schemas))
                      + U32.pack(len(self.topics)) + U32.pack(0)
                      + U32.pack(len(self._metadata_indexes)) + U32.pack(self.chunks)
                      + U64.pack(self.start_ns if self.message_count else 0)
                      + U64.pack(self.end_ns))
        counts = b"".join(U16.pack(t.id) + U64.pack(self._counts[t.id]) for t in self.topics)
        statistics += U32.pack(len(counts)) + counts
        groups = [(OP_SCHEMA, self._schema_records), (OP_CHANNEL, self._channel_records),
                  (OP_STATISTICS, [mcap_record(OP_STATISTICS, statistics)]),
                  (OP_CHUNK_INDEX, self._chunk_indexes),
                  (OP_METADATA_INDEX, self._metadata_indexes)]
        summary = bytearray()
        offsets = bytearray()
        for opcode, records in groups:
            if not records:
                continue
            start = summary_start + len(summary)
            for record in records:
                summary += record
            offsets += mcap_record(OP_SUMMARY_OFFSET, bytes([opcode]) + U64.pack(start)
                               + U64.pack(summary_start + len(summary) - start))
        summary_offset_start = summary_start + len(summary)
        summary += offsets
        footer_fields = U64.pack(summary_start) + U64.pack(summary_offset_start)
        crc = zlib.crc32(RECORD_PREFIX.pack(OP_FOOTER, 20) + footer_fields,
                         zlib.crc32(summary))
        self._file.write(summary)
        self._file.write(mcap_record(OP_FOOTER, footer_fields + U32.pack(crc)))
        self._file.write(MAGIC)
        self._file.close()
        self._view.release()
        write_metadata_file(self.path, info)


def swapped(entries: array.array) -> bytes:  # pragma: no cover - big-endian hosts only
    copy = array.array("Q", entries)
    copy.byteswap()
    return copy.tobytes()
