"""Recorder node: streams every loop topic into a rosbag2 v9 bag (MCAP by default).

Subscriptions are ``raw=True``: the CDR bytes off the wire go to the bag unchanged (no
deserialize/serialize, and bytes rosbags and ROS both decode). In the composed layout the
recorder subscribes to nothing but /diagnostics: the loop publishers of its process hand it
the bytes they publish (``in_process``, see `pkm_ros.nodes.common.LoopPublisher`), which saves
a DDS delivery and a callback per message. Either way the bytes go through
`pkm_ros.bags` (one preallocated chunk buffer, nothing accumulated per message).
Every loop message starts with a stamp (header or Clock), so a message's bag time is its
sim-time stamp and a bag's time axis is identical across layouts.

The bag stores custom data ``pkm/experiment`` (the experiment file), ``pkm/robot`` and
``pkm/experiment_yaml`` (the experiment as run, gains inlined: a bag is self-contained).

Crash safety: the open MCAP chunk is closed and handed to the OS when it reaches
``chunk_size_bytes`` and at least every ``flush_period_s`` of wall time, so a SIGKILL costs at
most that much; ``python -m pkm_ros.bags.recovery reindex BAG`` recovers the rest. SIGINT closes
the bag cleanly (summary and metadata.yaml). After the plant reports the end of the run the
recorder waits until the topics have been quiet for ``quiet_s`` and closes the bag.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.task import Future

from pkm_interfaces_py import channels, qos, topics
from pkm_interfaces_py.task_pose import pose_holds
from pkm_ros.bags import open_bag
from pkm_ros.bags.contents import experiment_custom_data
from pkm_ros.bags.metadata import DEFAULT_CHUNK_SIZE
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.assembly import build_plant, force_sensor_frames
from pkm_ros.core.robots import load_robot
from pkm_ros.nodes.common import declare_experiment, finish_with_plant, spin_node, truth_channels

__all__ = ["RecorderNode", "main", "message_class"]


def message_class(msgtype: str) -> type:
    """The rclpy message class of a rosbag2 type string (``sensor_msgs/msg/JointState``)."""
    package, _, name = msgtype.partition("/msg/")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise ConfigError(f"message type {msgtype} is not installed") from None


class RecorderNode(Node):
    """Streams raw loop messages into a rosbag2 bag; nothing is kept in memory.

    Args:
        in_process: Record what this process's loop publishers hand to ``sink`` (the composed
            layout: the nodes are created with this recorder as their ``recording``) instead of
            subscribing to the loop topics over DDS. Messages other processes publish on the
            loop topics are then not recorded.
        **kwargs: Passed to rclpy's Node (context, parameter_overrides, ...).
    """

    def __init__(self, in_process: bool = False, **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        experiment = declare_experiment(self)
        bag = self.declare_parameter("bag_path", "").value
        storage = self.declare_parameter("storage", "mcap").value
        compression = self.declare_parameter("compression", "none").value
        self.quiet_s = self.declare_parameter("quiet_s", 0.3).value
        self.flush_period_s = self.declare_parameter("flush_period_s", 1.0).value
        chunk_size = self.declare_parameter("chunk_size_bytes", DEFAULT_CHUNK_SIZE).value
        wait_for_peers = self.declare_parameter("wait_for_loop_publishers", True).value
        if not bag:
            raise ConfigError("recorder: parameter 'bag_path' is required")
        if storage not in ("mcap", "sqlite3"):
            raise ConfigError(f"recorder.storage: expected 'mcap' or 'sqlite3', got {storage!r}")
        if compression not in ("none", "zstd"):
            raise ConfigError(
                f"recorder.compression: expected 'none' or 'zstd', got {compression!r}")
        self.path = Path(bag)
        if self.path.exists():
            raise ConfigError(f"recorder: bag path {self.path} already exists")
        robot = load_robot(experiment.robot)
        self.writer = open_bag(self.path, storage, compression,
                               experiment_custom_data(experiment, robot.name), int(chunk_size))
        self.closed = False
        self._sinks: dict[str, Callable[[bytes], None]] = {}
        present = tuple(c.topic for c, _ in truth_channels(build_plant(robot))) + (
            () if pose_holds(robot.task_names) else (topics.TRUTH_TASK,))
        self._types: dict[str, str] = {}
        sensors = tuple(name for name, _ in force_sensor_frames(robot))
        for topic, msgtype in channels.recorded_topics(robot.command_kind, present,
                                                       sensors).items():
            profile = qos.DIAGNOSTICS if topic == topics.DIAGNOSTICS else qos.LOOP
            topic_id = self.writer.add_topic(topic, msgtype, [qos.offered_qos_for_bag(profile)])
            self._sinks[topic] = self.writer.stamped_writer(topic_id)
            self._types[topic] = msgtype
            if not in_process and topic != topics.ENCODER_STATE:
                self._subscribe(topic)
        # The plant starts once the encoder state has its readers. Subscribing to it only
        # after the controller's and the trajectory's publishers have matched keeps the run
        # from starting (and ending) before this recorder can receive their messages.
        self._gate = (topics.command_topic(robot.command_kind), topics.REFERENCE_JOINT) \
            if wait_for_peers else ()
        self._gate_timer = None if in_process else self.create_timer(0.01, self.on_gate)
        self.run_ended = Future()
        finish_with_plant(self, self.run_ended)
        self.done = Future()
        now = time.monotonic()
        self._seen = 0
        self._last_change = now
        self._flushed_count = 0
        self._last_flush = now
        self.create_timer(0.05, self.on_timer)

    def _subscribe(self, topic: str) -> None:
        profile = qos.DIAGNOSTICS if topic == topics.DIAGNOSTICS else qos.LOOP
        self.create_subscription(message_class(self._types[topic]), topic, self._sinks[topic],
                                 profile, raw=True)

    def on_gate(self) -> None:
        """Subscribe to the encoder state once every gate topic has a matched publisher."""
        if all(self.count_publishers(t) >= 1 for t in self._gate):
            self._subscribe(topics.ENCODER_STATE)
            if self._gate_timer is not None:
                self._gate_timer.cancel()
                self.destroy_timer(self._gate_timer)
                self._gate_timer = None

    def sink(self, topic: str) -> Callable[[bytes], None]:
        """The bag writer of one loop topic (see `pkm_ros.nodes.common.Recording`)."""
        try:
            return self._sinks[topic]
        except KeyError:
            raise ConfigError(f"recorder: {topic} is not a loop topic of this robot") from None

    @property
    def messages(self) -> int:
        """Messages written so far."""
        return self.writer.message_count

    def on_timer(self) -> None:
        """Flush the open chunk every ``flush_period_s``; close once the run is over and quiet."""
        if self.closed:
            return
        now = time.monotonic()
        count = self.writer.message_count
        if count != self._seen:
            self._seen = count
            self._last_change = now
        if self.flush_period_s > 0.0 and count != self._flushed_count and \
                now - self._last_flush >= self.flush_period_s:
            self.writer.flush()
            self._flushed_count = count
            self._last_flush = now
        if self.run_ended.done() and now - self._last_change > self.quiet_s:
            self.close()

    def close(self) -> None:
        """Close the bag (idempotent); the summary and metadata.yaml are written here."""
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
