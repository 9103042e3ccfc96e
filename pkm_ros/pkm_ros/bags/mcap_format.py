"""MCAP record encoding: magic, opcodes, record framing and the string/map fields
(the MCAP specification), shared by the writer and the recovery scanner."""

from __future__ import annotations

import struct
import sys

# the chunk codec, re-exported for the writer and the recovery
if sys.version_info >= (3, 14):  # pragma: no cover
    from compression import zstd as zstd
else:
    from backports import zstd as zstd

MAGIC = b"\x89MCAP0\r\n"
LIBRARY = "pkm_ros bags"
METADATA_NAME = "pkm"  # MCAP metadata record holding the custom data, written at open
ROSBAG2_METADATA = "rosbag2"  # rosbag2's own record, written at close
NEVER = 2**63 - 1

OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE = 0x01, 0x02, 0x03, 0x04, 0x05
OP_CHUNK, OP_MESSAGE_INDEX, OP_CHUNK_INDEX, OP_STATISTICS = 0x06, 0x07, 0x08, 0x0B
OP_METADATA, OP_METADATA_INDEX, OP_SUMMARY_OFFSET, OP_DATA_END = 0x0C, 0x0D, 0x0E, 0x0F

MESSAGE = struct.Struct("<BQHIQQ")  # opcode, length, channel, sequence, log time, publish time
RECORD_PREFIX = struct.Struct("<BQ")
U16, U32, U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
INDEX_ENTRY = 16  # (timestamp u64, offset u64) per message in a message-index record


def string_field(text: str) -> bytes:
    data = text.encode()
    return U32.pack(len(data)) + data


def map_field(values: dict[str, str]) -> bytes:
    body = b"".join(string_field(k) + string_field(v) for k, v in values.items())
    return U32.pack(len(body)) + body


def mcap_record(opcode: int, body: bytes) -> bytes:
    return RECORD_PREFIX.pack(opcode, len(body)) + body
