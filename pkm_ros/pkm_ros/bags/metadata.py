"""rosbag2 v9 ``metadata.yaml``: topics with their offered QoS, and the bag's summary."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pkm_ros.core.errors import PkmError

if sys.version_info >= (3, 14):  # pragma: no cover
    pass
else:
    pass

STORAGES = ("mcap", "sqlite3")
COMPRESSIONS = ("none", "zstd")
DEFAULT_CHUNK_SIZE = 1 << 20


class BagWriteError(PkmError):
    """A bag cannot be created or written."""


@dataclass
class Topic:
    """One recorded topic (an MCAP channel / a rosbag2 topic).

    Attributes:
        id: Channel / topic id (1-based).
        name: Topic name.
        msgtype: rosbag2 type string (``sensor_msgs/msg/JointState``).
        msgdef: ros2msg definition text (the type and its dependencies).
        rihs01: ROS 2 type hash (``RIHS01_...``).
        qos: Offered QoS profiles as rosbags Qos records.
        count: Messages written so far.
    """

    id: int
    name: str
    msgtype: str
    msgdef: str
    rihs01: str
    qos: list[Any] = field(default_factory=list)
    count: int = 0



def qos_yaml(qos: Sequence[Any]) -> str:
    from rosbags.rosbag2.metadata import dump_qos_v9

    return yaml.safe_dump(dump_qos_v9(list(qos)), default_flow_style=False).strip()


class _LiteralDumper(yaml.SafeDumper):
    """Dumps multi-line strings (the embedded experiment YAML) as readable block literals."""


def _str_representer(dumper: yaml.SafeDumper, value: str) -> yaml.ScalarNode:
    style = "|" if "\n" in value else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)


_LiteralDumper.add_representer(str, _str_representer)


def bag_metadata(storage: str, files: list[str], topics: Iterable[Topic],
                 start_ns: int, end_ns: int, compression: str,
                 custom_data: dict[str, str]) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of metadata.yaml (version 9)."""
    from rosbags.rosbag2.metadata import dump_qos_v9

    topics = list(topics)
    count = sum(t.count for t in topics)
    start = start_ns if count else 0
    duration = max(0, end_ns - start_ns) if count else 0
    message_mode = storage == "sqlite3" and compression == "zstd"
    return {
        "version": 9,
        "storage_identifier": storage,
        "relative_file_paths": files,
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.msgtype, "serialization_format": "cdr",
                                "offered_qos_profiles": dump_qos_v9(list(t.qos)),
                                "type_description_hash": t.rihs01},
             "message_count": t.count}
            for t in topics],
        "compression_format": "zstd" if message_mode else "",
        "compression_mode": "message" if message_mode else "",
        "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": duration}, "message_count": count}
                  for name in files],
        "custom_data": dict(custom_data) or None,
        "ros_distro": "jazzy",
    }


def dump_metadata(info: dict[str, Any]) -> str:
    """metadata.yaml text of a ``rosbag2_bagfile_information`` mapping."""
    return yaml.dump({"rosbag2_bagfile_information": info}, Dumper=_LiteralDumper,
                     default_flow_style=False, sort_keys=True)


def write_metadata_file(path: Path, info: dict[str, Any]) -> None:
    """Write ``path/metadata.yaml`` atomically (a temporary file renamed into place)."""
    tmp = path / "metadata.yaml.tmp"
    tmp.write_text(dump_metadata(info), encoding="utf-8")
    tmp.replace(path / "metadata.yaml")
