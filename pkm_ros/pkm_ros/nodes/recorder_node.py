"""Recorder node: streams every loop topic into a rosbag2 v9 bag (MCAP by default).

Subscriptions are ``raw=True``: the CDR bytes off the wire go to the bag unchanged (no
deserialize/serialize, and bytes rosbags and ROS both decode). Each topic is subscribed once
it has a publisher, with a QoS compatible with all of them (`pkm_interfaces_py.qos.
reader_compatible_with`; commands and /diagnostics VOLATILE, subscribed at once); a publisher
it still cannot match is an error of the recording (``errors``, exit status 4). In the
composed layout the loop publishers of its process hand it the bytes they publish
(``in_process``, see `pkm_ros.nodes.common.LoopPublisher`), which saves a DDS delivery and a
callback per message; only topics with a publisher outside the process are subscribed. A
message identical to one already written at its stamp is written once (``once_per_stamp``).
Either way the bytes go through
`pkm_ros.bags` (one preallocated chunk buffer, nothing accumulated per message).
Every loop message starts with a stamp (header or Clock), so a message's bag time is its
sim-time stamp and a bag's time axis is identical across layouts.

The bag stores custom data ``pkm/experiment`` (the experiment file), ``pkm/robot`` and
``pkm/experiment_yaml`` (the experiment as run, gains inlined: a bag is self-contained), and
at close ``pkm/command_publishers`` (the nodes that published commands) and, if any,
``pkm/recording_errors`` (what the bag misses: an unmatched publisher, commands for fewer
steps than the run had, the plant gone).

Crash safety: the open MCAP chunk is closed and handed to the OS when it reaches
``chunk_size_bytes`` and at least every ``flush_period_s`` of wall time, so a SIGKILL costs at
most that much; ``python -m pkm_ros.bags.recovery reindex BAG`` recovers the rest. SIGINT closes
the bag cleanly (summary and metadata.yaml). After the plant reports the end of the run the
recorder waits until the topics have been quiet for ``quiet_s`` and closes the bag.
"""

from __future__ import annotations

import importlib
import sys
import time
from collections.abc import Callable
from typing import Any

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy
from rclpy.task import Future

from pkm_interfaces_py import channels, qos, topics
from pkm_interfaces_py.task_pose import pose_holds
from pkm_ros.bags import open_bag
from pkm_ros.bags.contents import experiment_custom_data
from pkm_ros.bags.metadata import DEFAULT_CHUNK_SIZE
from pkm_ros.core.config import BAG_COMPRESSIONS, BAG_STORAGES, check_new_directory, one_of
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.assembly import build_plant, force_sensor_frames
from pkm_ros.core.robots import load_robot
from pkm_ros.nodes.common import (
    ERROR,
    EXIT_RUN_FAILED,
    OK,
    LoopPublisher,
    announce_and_watch,
    declare_experiment,
    finish_with_plant,
    spin_node,
    truth_channels,
)
from pkm_ros.nodes.lifecycle import ManagedNode
from pkm_ros.nodes.markers import MARKERS_RATE_HZ
from pkm_ros.nodes.parameters import at_least, declare
from pkm_ros.nodes.parameters import chunk_size as check_chunk_size

__all__ = ["COMMAND_PUBLISHERS", "RECORDING_ERRORS", "RecorderNode", "main", "message_class"]

COMMAND_PUBLISHERS = "pkm/command_publishers"
RECORDING_ERRORS = "pkm/recording_errors"
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
# [s] how long the declared publishers must have matched before the run may start
GATE_SETTLE_S = 0.2
# [s] how long after the gate's match the plant's start waits for DDS to tell the names of
# the command publishers (a publisher whose node name never comes is recorded nameless)
COMMAND_NAMES_WAIT_S = 3.0
# [s] how often the recorder looks for new publishers: before the run starts, then during it
# (a graph query per topic costs about 0.1 ms: every 10 ms it took 10 % of a 10 kHz run)
DISCOVERY_PERIOD_S = (0.01, 0.5)
# Exit status of a recorder whose bag misses messages (an incompatible publisher).
EXIT_RECORDING_FAILED = 4


def message_class(msgtype: str) -> type:
    """The rclpy message class of a rosbag2 type string (``sensor_msgs/msg/JointState``)."""
    package, _, name = msgtype.partition("/msg/")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise ConfigError(f"message type {msgtype} is not installed") from None


class RecorderNode(ManagedNode):
    """Streams raw loop messages into a rosbag2 bag; nothing is kept in memory.

    Args:
        in_process: Record what this process's loop publishers hand over (``attach``; the
            composed layout: the nodes are created with this recorder as their ``recording``)
            instead of subscribing to the loop topics over DDS. A topic that also has a publisher
            outside the process (a user's controller) is recorded over DDS instead.
        **kwargs: Passed to rclpy's Node (context, parameter_overrides, ...).

    A managed node (`pkm_ros.nodes.lifecycle`): configure opens the bag, cleanup closes it,
    and the run cannot start (`ready`) before the recorder is active.
    """

    def __init__(self, in_process: bool = False, **kwargs: Any) -> None:
        self.in_process = in_process
        self.closed = True  # no bag until configure opens one
        super().__init__("recorder", **kwargs)

    def watch(self) -> None:
        """Announce liveliness; the bag ends when the plant is gone."""
        announce_and_watch(self, ("plant",), self.on_gone, announce_once_watched_alive=True)

    def configure(self) -> None:
        """Check every parameter, then open the bag and create the subscriptions' timers."""
        # every parameter is checked here, before open_bag creates anything on disk
        experiment = declare_experiment(self)
        self.path = declare(self, "bag_path", "", check_new_directory)
        storage = declare(self, "storage", "mcap", lambda v: one_of(v, BAG_STORAGES))
        compression = declare(self, "compression", "none", lambda v: one_of(v, BAG_COMPRESSIONS))
        self.quiet_s = declare(self, "quiet_s", 0.3, at_least(0.0))
        self.flush_period_s = declare(self, "flush_period_s", 1.0, at_least(0.0))
        chunk_size = declare(self, "chunk_size_bytes", DEFAULT_CHUNK_SIZE, check_chunk_size)
        wait_for_peers = declare(self, "wait_for_loop_publishers", True)
        # Declared participants: the recorder starts recording the encoder state (and so lets
        # the plant start) only once this many command publishers have matched it.
        self.command_publishers = declare(self, "command_publishers", 1, at_least(0))
        # the plant's markers, unless it publishes none (their schema alone is 8 KiB a bag)
        with_markers = declare(self, "markers_rate_hz", MARKERS_RATE_HZ, at_least(0.0)) > 0.0
        robot = load_robot(experiment.robot)
        self.writer = open_bag(self.path, storage, compression,
                               experiment_custom_data(experiment, robot.name), int(chunk_size))
        self.closed = False
        self.errors: list[str] = []
        self._writers: dict[str, Callable[[bytes], None]] = {}
        self._topic_ids: dict[str, int] = {}
        self._attached: dict[str, list[LoopPublisher]] = {}  # this process's, by topic
        self._over_dds: set[str] = set()
        self._bag_subscriptions: dict[str, Any] = {}
        present = tuple(c.topic for c, _ in truth_channels(build_plant(robot))) + (
            () if pose_holds(robot.task_names) else (topics.TRUTH_TASK,))
        self._types: dict[str, str] = {}
        sensors = tuple(name for name, _ in force_sensor_frames(robot))
        switching = tuple(spec.name for spec in experiment.controller_specs() if spec.switches)
        for topic, msgtype in channels.recorded_topics(robot.command_kind, present, sensors,
                                                       switching,
                                                       bool(experiment.faults)).items():
            if topic == topics.MARKERS and not with_markers:
                continue
            profile = qos.DIAGNOSTICS if topic == topics.DIAGNOSTICS else qos.LOOP
            topic_id = self.writer.add_topic(topic, msgtype, [qos.offered_qos_for_bag(profile)])
            self._topic_ids[topic] = topic_id
            self._types[topic] = msgtype
            if channels.stamp_offset(topic) >= 0:
                self._writers[topic] = self.writer.stamped_writer(
                    topic_id, once_per_stamp=topic != topics.DIAGNOSTICS,
                    stamp_offset=channels.stamp_offset(topic))
        self.command_topic = topics.command_topic(robot.command_kind)
        self.forward_topic = topics.forward_command_topic(robot.command_kind)
        self._writers[self.forward_topic] = self.writer.step_writer(
            self._topic_ids[self.forward_topic], self._topic_ids[topics.ENCODER_STATE],
            experiment.period_ns)
        self._gate = (((self.command_topic, self.forward_topic), self.command_publishers),
                      ((topics.REFERENCE_JOINT,), 1), ((topics.DIAGNOSTICS,), 1)) \
            if wait_for_peers else ()
        self.run_ended = Future()
        finish_with_plant(self, self.run_ended)
        now = time.monotonic()
        self._seen = 0
        self._last_change = now
        self._flushed_count = 0
        self._last_flush = now
        self._command_nodes: set[str] = set()
        self._matched_since: float | None = None
        self._discovery_timer = self.create_timer(DISCOVERY_PERIOD_S[0], self.on_discovery)
        self.create_timer(0.05, self.on_timer)

    # -- subscriptions --------------------------------------------------------------------------
    def on_discovery(self) -> None:
        """Subscribe over DDS to each recorded topic that has a publisher outside this process,
        with a QoS compatible with every publisher present; subscribe to the encoder state
        (what lets the plant start) once the declared publishers have matched."""
        if self.closed:
            return
        for topic in self._types:
            if topic in self._bag_subscriptions or (topic == topics.ENCODER_STATE and
                                                not self.in_process and not self.ready()):
                continue
            local = len(self._attached.get(topic, ()))
            if topic in (self.command_topic, self.forward_topic, topics.DIAGNOSTICS) and \
                    local == 0:
                # VOLATILE whatever the publishers: subscribe before they exist, so that a
                # late publisher discovers this reader as early as the plant's (a reader
                # created on discovering the writer is matched by the writer only later,
                # and a volatile writer sends nothing to a reader it has not matched)
                self._subscribe(topic, [])
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if len(infos) > local:
                self._subscribe(topic, [info.qos_profile for info in infos])
        self._note_command_nodes()
        started = topics.ENCODER_STATE in self._bag_subscriptions or \
            (self.in_process and self.ready())
        if started and self._discovery_timer.timer_period_ns < DISCOVERY_PERIOD_S[1] * 1e9:
            self.destroy_timer(self._discovery_timer)
            self._discovery_timer = self.create_timer(DISCOVERY_PERIOD_S[1], self.on_discovery)

    def _note_command_nodes(self) -> bool:
        """Note the names of the command publishers present; whether DDS knew them all."""
        all_named = True
        for topic in (self.command_topic, self.forward_topic):
            for info in self.get_publishers_info_by_topic(topic):
                if info.node_name == UNKNOWN_NODE:  # DDS knows the endpoint before its name
                    all_named = False
                else:
                    self._command_nodes.add(info.node_name)
        return all_named

    def _subscribe(self, topic: str, offered: list[Any]) -> None:
        # the DDS subscription also receives this process's publishers: stop their hand-over
        self._over_dds.add(topic)
        for publisher in self._attached.get(topic, ()):
            publisher.record = None
        profile = qos.reader_compatible_with(
            offered, depth=qos.DIAGNOSTICS.depth if topic == topics.DIAGNOSTICS else
            qos.LOOP_DEPTH)
        if topic in (self.command_topic, self.forward_topic, topics.DIAGNOSTICS):
            # Users' nodes publish these with default QoS (volatile); ours publish commands
            # only after the gate, and the gate waits for this subscription to match the plant.
            profile.durability = DurabilityPolicy.VOLATILE
        callbacks = SubscriptionEventCallbacks(
            incompatible_qos=lambda info, t=topic: self._fail(
                f"{t}: a publisher offers a QoS the recorder's subscription cannot match "
                f"(policy {info.last_policy_kind.name}); its messages are not recorded"))
        self._bag_subscriptions[topic] = self.create_subscription(
            message_class(self._types[topic]), topic, self._writers[topic], profile, raw=True,
            event_callbacks=callbacks)

    @property
    def command_stamps(self) -> int:
        """Distinct stamps among the recorded commands (by name, or stampless: the more)."""
        return max(self.writer.distinct_stamps(self._topic_ids[topic])
                   for topic in (self.command_topic, self.forward_topic))

    def _check_commands_complete(self) -> None:
        """A run that ended OK has a command for each of its steps (real time: for each step
        a command answered): fewer in the bag means the recorder missed some (a publisher it
        matched too late); more stampless commands than states means a controller sent one
        that answered none."""
        values = getattr(self, "run_end_values", {})
        if not self._gate or not self.run_ended.done() or self.run_ended.result() != OK or \
                "steps" not in values:
            return
        steps = int(values["steps"])
        # a real-time plant says how many steps a command answered: the others held one
        answered = int(values.get("answered_steps", steps))
        if self.command_stamps < answered:
            which = "answered steps" if "answered_steps" in values else "steps"
            self._fail(f"{self.command_topic}: the bag holds commands for {self.command_stamps}"
                       f" of the run's {answered} {which}")
        stampless = self.writer.distinct_stamps(self._topic_ids[self.forward_topic])
        if stampless > steps + 1:
            self._fail(f"{self.forward_topic}: {stampless} stampless commands for the run's "
                       f"{steps + 1} states: one answered no state, and the plant applied "
                       "(and the bag holds) every later one a step late")

    def on_gone(self, name: str, why: str) -> None:
        """The plant's process is gone: the bag ends here, incomplete (before configure
        there is no bag: the node is done)."""
        if not self.configured:
            if not self.done.done():
                self.done.set_result(ERROR)
            return
        if not self.run_ended.done():
            self._fail(f"{name} {why} before the end of the run; the bag ends here")
            self.run_ended.set_result(ERROR)

    def _fail(self, error: str) -> None:
        if error not in self.errors:
            self.errors.append(error)

    def ready(self) -> bool:
        """Every declared loop publisher (the gate: commands, references) is recorded: matched
        for ``GATE_SETTLE_S`` (the publisher's side of the match lags this reader's, and a
        VOLATILE publisher sends nothing to a reader it has not matched yet); never before
        the recorder is active."""
        if not self.active:
            return False
        for gate_topics, needed in self._gate:
            matched = 0
            for topic in gate_topics:
                subscription = self._bag_subscriptions.get(topic)
                matched += subscription.get_publisher_count() if subscription is not None \
                    else len(self._attached.get(topic, ()))
            if matched < needed:
                self._matched_since = None
                return False
        if not self._gate or not self._bag_subscriptions:
            return True  # nothing to settle: everything is handed over in this process
        now = time.monotonic()
        if self._matched_since is None:
            self._matched_since = now
        waited = now - self._matched_since
        # the bag names who drove the run (pkm/command_publishers), and DDS tells a node's name
        # after its endpoints: mostly within 0.1 s, on a loaded machine once after more than
        # the gate's settling and the whole of a short run
        return waited >= GATE_SETTLE_S and (self._note_command_nodes() or
                                            waited >= COMMAND_NAMES_WAIT_S)

    def attach(self, topic: str, publisher: LoopPublisher) -> None:
        """Record what a loop publisher of this process publishes (see
        `pkm_ros.nodes.common.Recording`): its ``record`` is the topic's bag writer until the
        topic is recorded over DDS (a publisher outside the process appeared). The markers of
        a recorder told to leave them out (``markers_rate_hz`` 0) stay unrecorded."""
        try:
            write = self._writers[topic]
        except KeyError:
            if topic == topics.MARKERS:  # left out by its markers_rate_hz: 0
                return
            raise ConfigError(f"recorder: {topic} is not a loop topic of this robot") from None
        self._attached.setdefault(topic, []).append(publisher)
        publisher.record = None if topic in self._over_dds else write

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

    def cleanup(self) -> None:
        """Close the bag (what it holds so far); the node stays, to be configured again."""
        self._close_bag()

    def close(self) -> None:
        """Close the bag (`_close_bag`) and complete ``done``: the recorder's part is over."""
        self._close_bag()
        if not self.done.done():
            self.done.set_result(self.run_ended.result() if self.run_ended.done() else OK)

    def _close_bag(self) -> None:
        """Close the bag (idempotent); the summary and metadata.yaml are written here, with
        the nodes that published commands (``pkm/command_publishers``) and the recording's
        errors (``pkm/recording_errors``), if any."""
        if not self.closed:
            self.closed = True
            self._check_commands_complete()
            # a node name DDS learnt after the last look (a short run on a loaded machine);
            # after SIGINT the context is already shut down and the graph cannot be asked
            if self.context.ok():
                self._note_command_nodes()
            self.writer.custom_data[COMMAND_PUBLISHERS] = ",".join(sorted(self._command_nodes))
            if self.errors:
                self.writer.custom_data[RECORDING_ERRORS] = "; ".join(self.errors)
            self.writer.close()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run pkm_ros recorder``; exits with EXIT_RECORDING_FAILED (and
    the reasons on stderr) when the bag misses messages."""
    recorders: list[RecorderNode] = []

    def create() -> RecorderNode:
        recorders.append(RecorderNode())
        return recorders[0]

    status = spin_node(create, args)
    if status in (0, EXIT_RUN_FAILED) and recorders and recorders[0].errors:
        print("recorder: error: " + "; ".join(recorders[0].errors), file=sys.stderr)
        return EXIT_RECORDING_FAILED
    return status


if __name__ == "__main__":
    raise SystemExit(main())
