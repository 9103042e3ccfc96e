"""Recorder node: writes every loop topic to a rosbag2 v9 bag (MCAP by default) with rosbags.

Subscriptions are ``raw=True``: the CDR bytes off the wire go to the bag unchanged (no
deserialize/serialize, and bytes rosbags and ROS both decode). Every loop message starts
with a stamp (header or Clock), so a message's bag time is its sim-time stamp and a bag's
time axis is identical across layouts. After the plant reports the end of the run the
recorder waits until the topics have been quiet for ``quiet_s`` and closes the bag.
"""

from __future__ import annotations

import struct
import time
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.task import Future
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from pkm_interfaces_py import qos, topics
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots import load_robot
from pkm_ros.nodes.common import declare_experiment, finish_with_plant, spin_node

_STAMP = struct.Struct("<iI")  # CDR little-endian after the 4-byte encapsulation header
_MESSAGE_CLASSES = {
    "rosgraph_msgs/msg/Clock": ("rosgraph_msgs.msg", "Clock"),
    "sensor_msgs/msg/JointState": ("sensor_msgs.msg", "JointState"),
    "trajectory_msgs/msg/JointTrajectory": ("trajectory_msgs.msg", "JointTrajectory"),
    "geometry_msgs/msg/PoseStamped": ("geometry_msgs.msg", "PoseStamped"),
    "geometry_msgs/msg/TwistStamped": ("geometry_msgs.msg", "TwistStamped"),
    "diagnostic_msgs/msg/DiagnosticArray": ("diagnostic_msgs.msg", "DiagnosticArray"),
}


def stamp_of(raw: bytes) -> int:
    """Sim-time stamp [ns] of a serialized loop message (its first field is a Time)."""
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    return sec * 1_000_000_000 + nanosec


class RecorderNode(Node):
    """Streams raw loop messages into a rosbag2 bag; nothing is kept in memory."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        experiment = declare_experiment(self)
        bag = self.declare_parameter("bag_path", "").value
        storage = self.declare_parameter("storage", "mcap").value
        compression = self.declare_parameter("compression", "none").value
        self.quiet_s = self.declare_parameter("quiet_s", 0.3).value
        if not bag:
            raise ConfigError("recorder: parameter 'bag_path' is required")
        plugins = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
        if storage not in plugins:
            raise ConfigError(f"recorder.storage: expected 'mcap' or 'sqlite3', got {storage!r}")
        if compression not in ("none", "zstd"):
            raise ConfigError(
                f"recorder.compression: expected 'none' or 'zstd', got {compression!r}")
        self.path = Path(bag)
        if self.path.exists():
            raise ConfigError(f"recorder: bag path {self.path} already exists")
        robot = load_robot(experiment.robot)
        self.writer = Writer(self.path, version=9, storage_plugin=plugins[storage])
        if compression == "zstd":
            mode = CompressionMode.STORAGE if storage == "mcap" else CompressionMode.MESSAGE
            self.writer.set_compression(mode, CompressionFormat.ZSTD)
        if experiment.source is not None:
            self.writer.set_custom_data("pkm/experiment", str(experiment.source.resolve()))
        self.writer.set_custom_data("pkm/robot", robot.name)
        self.writer.open()
        self.closed = False
        self.messages = 0
        self._last_message = time.monotonic()
        typestore = get_typestore(Stores.ROS2_JAZZY)
        for topic, msgtype in topics.loop_topics(robot.command_kind).items():
            profile = qos.DIAGNOSTICS if topic == topics.DIAGNOSTICS else qos.LOOP
            connection = self.writer.add_connection(
                topic, msgtype, typestore=typestore,
                offered_qos_profiles=[qos.offered_qos_for_bag(profile)])
            module, name = _MESSAGE_CLASSES[msgtype]
            cls = getattr(__import__(module, fromlist=[name]), name)
            self.create_subscription(cls, topic, self._writer_for(connection), profile, raw=True)
        self.run_ended = Future()
        finish_with_plant(self, self.run_ended)
        self.done = Future()
        self.create_timer(0.05, self.on_timer)

    def _writer_for(self, connection: Any):
        write = self.writer.write

        def on_message(raw: bytes) -> None:
            if self.closed:
                return
            write(connection, stamp_of(raw), raw)
            self.messages += 1
            self._last_message = time.monotonic()

        return on_message

    def on_timer(self) -> None:
        """Close the bag once the run has ended and the topics are quiet."""
        if self.run_ended.done() and not self.closed and \
                time.monotonic() - self._last_message > self.quiet_s:
            self.close()

    def close(self) -> None:
        """Close the bag (idempotent); metadata.yaml is written here."""
        if not self.closed:
            self.closed = True
            self.writer.close()
        if not self.done.done():
            self.done.set_result(True)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run pkm_ros recorder``."""
    return spin_node(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
