"""``pkm replay``: republish a bag's topics over ROS, paced by bag time.

Every selected topic gets a publisher offering the QoS the bag recorded as offered for it
(metadata.yaml ``offered_qos_profiles``; of several offers the strongest: reliable if any
was, transient_local if any was, the deepest history), the loop QoS when the bag recorded
none. The raw CDR bytes are published unchanged (``publisher.publish(raw)``): no
deserialization, ~20k messages/s from one process. The bag's ``/clock`` is always replayed
with the selected topics, so ``use_sim_time`` nodes follow the recorded time. Message i is
published at wall time ``start + (t_i - t_0) / rate`` (``start``: when the first message is
read); when the bag holds more than the process can publish at that rate, the replay runs
behind and says so.

``--wait-subscribers N`` first waits until N subscriptions matched the replayed topics, then
keeps every message for its readers: each publisher is reliable with KEEP_ALL history (the
recorded durability kept), and no publisher gets more than ``ACK_BATCH`` (5) messages ahead
of the acknowledgements of its matched readers (it waits for them, and spends any time ahead
of the schedule waiting for them too), so a reader with the default QoS (reliable, volatile,
depth 10) that takes its messages as they arrive receives every one, at any rate. Without
it, a reader whose history is shallower than the bursts it is sent may lose messages, as
with a live publisher. Either way the replay ends by waiting until every matched reader has
acknowledged every sample; a reader that does not within ``--ack-timeout`` (or a reader
counted by ``--wait-subscribers`` that left before the end) is a one-line error (exit 2),
never a silent success. An acknowledgement says a reader received a sample, not that its
application took it: a reader that falls more than its depth behind can still lose messages.
Under Fast DDS the replay's writers send a heartbeat (what makes readers acknowledge) every
5 ms instead of every 3 s, unless FASTRTPS_DEFAULT_PROFILES_FILE is set.

It uses the caller's ROS_DOMAIN_ID (the point is to feed other nodes of the graph).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from pkm_interfaces_py import qos as loop_qos
from pkm_interfaces_py import topics as loop_topics
from pkm_ros.bags.contents import BagTopic, iter_raw, select_topics
from pkm_ros.core.errors import PkmError
from pkm_ros.nodes.common import ros_context
from pkm_ros.nodes.recorder_node import message_class

_SLEEP_GRANULARITY_S = 0.002  # sleep when this far ahead of the schedule, else publish
ACK_TIMEOUT_S = 10.0  # default wait for a reader's acknowledgement [s]
# Messages a publisher may be ahead of its readers' acknowledgements with --wait-subscribers:
# half the depth (10) of a reader with the default QoS, so that one still holding a whole
# batch it has not taken yet has room for the next.
ACK_BATCH = 5
# Fast DDS sends the heartbeat that makes readers acknowledge every 3 s by default (and
# 2.14's wait_for_all_acked does not send one): the replay's writers send one every 5 ms.
_FAST_DDS_PROFILES = """<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="pkm_replay_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>5000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
"""
_PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
_NEVER_SEC = 0x7FFFFFFF  # rosbag2's "infinite" duration (2147483647 s 4294967295 ns)


class ReplayError(PkmError):
    """A replay cannot run (bad rate, no subscriber in time)."""


@dataclass
class ReplayResult:
    """What a replay did.

    Attributes:
        messages: Messages published.
        topics: Topics replayed.
        bag_span_s: Bag time from the first to the last replayed message [s].
        wall_s: Wall time of the publishing loop [s].
        max_lag_s: Largest delay behind the schedule [s] (0 when as fast as possible).
    """

    messages: int
    topics: int
    bag_span_s: float
    wall_s: float
    max_lag_s: float


def _value(policy: Any) -> int:
    """The number of a rosbags QoS enum member (rclpy uses the same numbering)."""
    return int(getattr(policy, "value", policy))


def _duration(value: Any) -> Duration | None:
    """A recorded QoS duration (rosbags QosTime) as rclpy's; None when infinite or unset."""
    sec, nsec = int(getattr(value, "sec", 0) or 0), int(getattr(value, "nsec", 0) or 0)
    if sec >= _NEVER_SEC or (sec == 0 and nsec == 0) or sec < 0:
        return None
    return Duration(seconds=sec, nanoseconds=nsec)


def offered_profile(offers: Sequence[Any]) -> QoSProfile:
    """The rclpy profile of a topic's recorded offers (rosbags Qos records, at least one).

    Several offers (several publishers of the topic) give the strongest of them, the one
    every reader of any of them could match: reliable if any was, transient_local if any
    was, KEEP_ALL if any was, else the deepest KEEP_LAST; deadline, lifespan and liveliness
    are those of the first offer.
    """
    reliable = any(_value(o.reliability) == ReliabilityPolicy.RELIABLE for o in offers)
    durable = any(_value(o.durability) == DurabilityPolicy.TRANSIENT_LOCAL for o in offers)
    keep_all = any(_value(o.history) == HistoryPolicy.KEEP_ALL for o in offers)
    depth = max(int(o.depth or 0) for o in offers)
    first = offers[0]
    profile = QoSProfile(
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        depth=max(1, depth),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if durable else DurabilityPolicy.VOLATILE)
    liveliness = _value(first.liveliness)
    if liveliness in (LivelinessPolicy.AUTOMATIC, LivelinessPolicy.MANUAL_BY_TOPIC):
        profile.liveliness = LivelinessPolicy(liveliness)
    for name in ("deadline", "lifespan", "liveliness_lease_duration"):
        duration = _duration(getattr(first, name, None))
        if duration is not None:
            setattr(profile, name, duration)
    return profile


def qos_profile(topic: BagTopic, keep_all: bool = False) -> QoSProfile:
    """The profile a replayed topic offers: the recorded one (`offered_profile`; the loop
    QoS when the bag recorded none).

    Args:
        topic: The bag's topic.
        keep_all: Keep every message for the readers (``--wait-subscribers``): reliable with
            KEEP_ALL history, the recorded durability kept.
    """
    if topic.qos:
        profile = offered_profile(topic.qos)
    else:
        base = loop_qos.DIAGNOSTICS if topic.name == loop_topics.DIAGNOSTICS else loop_qos.LOOP
        profile = QoSProfile(history=base.history, depth=base.depth,
                             reliability=base.reliability, durability=base.durability)
    if keep_all:
        profile.history = HistoryPolicy.KEEP_ALL
        profile.reliability = ReliabilityPolicy.RELIABLE
    return profile


class ReplayNode(Node):
    """One raw publisher per replayed topic."""

    def __init__(self, selected: list[BagTopic], keep_all: bool = False,
                 **kwargs: Any) -> None:
        super().__init__("pkm_replay", **kwargs)
        self.publishers_by_topic = {
            topic.name: self.create_publisher(message_class(topic.msgtype), topic.name,
                                              qos_profile(topic, keep_all))
            for topic in selected}

    def subscriptions_matched(self) -> int:
        """Subscriptions matched on all replayed topics together."""
        return sum(p.get_subscription_count() for p in self.publishers_by_topic.values())

    def wait_for_acks(self, timeout_s: float) -> list[str]:
        """Wait until every matched reader has acknowledged every sample (or the timeout).

        Returns:
            The topics on which some reader had not acknowledged everything in time.
        """
        deadline = time.monotonic() + timeout_s
        late = []
        for name, publisher in self.publishers_by_topic.items():
            left = max(0.0, deadline - time.monotonic())
            if not publisher.wait_for_all_acked(Duration(seconds=left)):
                late.append(name)
        return late


@contextlib.contextmanager
def _fast_heartbeats() -> Iterator[None]:
    """Fast DDS profiles giving the replay's writers a 5 ms heartbeat, for the participant
    created inside (none when the user set profiles of their own; other RMWs ignore them)."""
    if any(os.environ.get(name) for name in _PROFILE_VARIABLES):
        yield
        return
    with tempfile.TemporaryDirectory(prefix="pkm-replay-") as directory:
        path = Path(directory) / "fastdds_profiles.xml"
        path.write_text(_FAST_DDS_PROFILES, encoding="utf-8")
        os.environ[_PROFILE_VARIABLES[0]] = str(path)
        try:
            yield
        finally:
            os.environ.pop(_PROFILE_VARIABLES[0], None)


class _Acknowledgements:
    """Flow control of ``--wait-subscribers``: no publisher gets more than ``ACK_BATCH``
    messages ahead of the acknowledgements of its matched readers."""

    def __init__(self, publishers: dict[str, Any], timeout_s: float) -> None:
        self.publishers = publishers
        self.timeout_s = timeout_s
        self.pending: dict[str, int] = {}

    def published(self, topic: str, count: int, t_ns: int) -> None:
        """Count a publish on ``topic``; at ``ACK_BATCH`` unacknowledged, wait for them.

        Raises:
            ReplayError: A reader did not acknowledge within the timeout.
        """
        pending = self.pending.get(topic, 0) + 1
        if pending < ACK_BATCH:
            self.pending[topic] = pending
            return
        if not self.publishers[topic].wait_for_all_acked(Duration(seconds=self.timeout_s)):
            raise ReplayError(
                f"replay stopped: a reader of {topic} did not acknowledge message {count} "
                f"(t = {t_ns * 1e-9:.6f} s) within --ack-timeout {self.timeout_s:g} s "
                "(stalled, or slower than the replay): not every message was delivered")
        self.pending.pop(topic, None)

    def settle(self, budget_s: float) -> None:
        """Wait for the pending acknowledgements, for at most ``budget_s`` in all."""
        deadline = time.monotonic() + budget_s
        for topic in list(self.pending):
            left = deadline - time.monotonic()
            if left <= 0.0:
                return
            if self.publishers[topic].wait_for_all_acked(Duration(seconds=left)):
                del self.pending[topic]


def replay(bag: Path, rate: float | None = 1.0, wanted: list[str] | None = None,
           wait_subscribers: int = 0, wait_timeout_s: float = 30.0,
           ack_timeout_s: float = ACK_TIMEOUT_S) -> ReplayResult:
    """Publish a bag's topics; ``rate`` None means as fast as possible.

    Args:
        bag: Bag directory.
        rate: Bag seconds per wall second; None: as fast as possible.
        wanted: Topics to replay (all if None; /clock is always replayed).
        wait_subscribers: Wait until this many subscriptions matched, then keep every
            message for the readers (reliable, KEEP_ALL, at most ``ACK_BATCH`` messages per
            topic ahead of the readers' acknowledgements).
        wait_timeout_s: How long to wait for the subscriptions [s].
        ack_timeout_s: How long to wait for a reader's acknowledgement [s].

    Raises:
        BagError: Bad bag path or unknown topic (before any node starts).
        ReplayError: Bad rate or timeout; ``wait_subscribers`` not matched within the
            timeout; a reader did not acknowledge a message within ``ack_timeout_s``; a
            counted reader left before the end.
    """
    if rate is not None and not rate > 0.0:
        raise ReplayError(f"--rate: must be > 0, got {rate}")
    if not ack_timeout_s > 0.0:
        raise ReplayError(f"--ack-timeout: must be > 0, got {ack_timeout_s}")
    selected = select_topics(bag, wanted)
    if wanted:
        names = {t.name for t in selected}
        selected += [t for t in select_topics(bag, None)
                     if t.name == loop_topics.CLOCK and t.name not in names]
    flow = wait_subscribers > 0
    node = None
    with _fast_heartbeats(), ros_context() as context:
        try:
            node = ReplayNode(selected, keep_all=flow, context=context)
            if flow:
                deadline = time.monotonic() + wait_timeout_s
                while node.subscriptions_matched() < wait_subscribers:
                    if time.monotonic() > deadline:
                        raise ReplayError(
                            f"--wait-subscribers: {node.subscriptions_matched()} of "
                            f"{wait_subscribers} subscriptions matched within "
                            f"{wait_timeout_s:g} s")
                    time.sleep(0.01)
            publishers = node.publishers_by_topic
            acks = _Acknowledgements(publishers, ack_timeout_s) if flow else None
            count, first_ns, last_ns, max_lag = 0, 0, 0, 0.0
            scale = None if rate is None else 1e-9 / rate
            start: float | None = None
            for topic, t_ns, raw in iter_raw(bag, set(publishers)):
                if start is None:  # the clock starts once the bag is open and read
                    first_ns, start = t_ns, time.perf_counter()
                if scale is not None:
                    due = start + (t_ns - first_ns) * scale
                    ahead = due - time.perf_counter()
                    if ahead > _SLEEP_GRANULARITY_S:
                        if acks is not None:  # spend the slack on acknowledgements
                            acks.settle(ahead)
                            ahead = due - time.perf_counter()
                        if ahead > 0.0:
                            time.sleep(ahead)
                    elif -ahead > max_lag:
                        max_lag = -ahead
                publishers[topic].publish(raw)
                count += 1
                last_ns = t_ns
                if acks is not None:
                    acks.published(topic, count, t_ns)
            wall = time.perf_counter() - start if start is not None else 0.0
            late = node.wait_for_acks(ack_timeout_s)
            if late:
                raise ReplayError(
                    f"replay: readers of {', '.join(late)} had not acknowledged every message "
                    f"{ack_timeout_s:g} s after the last of {count} was published: not every "
                    "message was delivered")
            if flow and node.subscriptions_matched() < wait_subscribers:
                raise ReplayError(
                    f"replay: only {node.subscriptions_matched()} of the {wait_subscribers} "
                    "subscriptions --wait-subscribers counted were still matched at the end (a "
                    "reader left during the replay): not every message was delivered")
            span = (last_ns - first_ns) * 1e-9 if count else 0.0
            return ReplayResult(count, len(publishers), span, wall, max_lag)
        finally:
            if node is not None:
                node.destroy_node()


def main(args: argparse.Namespace) -> int:
    """``pkm replay`` handler: replay and print one summary line."""
    rate = None if args.as_fast_as_possible else args.rate
    result = replay(Path(args.bag), rate, args.topics, args.wait_subscribers,
                    ack_timeout_s=getattr(args, "ack_timeout", ACK_TIMEOUT_S))
    achieved = result.bag_span_s / result.wall_s if result.wall_s > 0 else float("inf")
    pace = "as fast as possible" if rate is None else f"rate {rate:g}"
    behind = f", up to {result.max_lag_s:.3f} s behind schedule" \
        if rate is not None and result.max_lag_s > 0.01 else ""
    acked = ", every message acknowledged by its readers" if args.wait_subscribers > 0 else ""
    print(f"replayed {result.messages} messages on {result.topics} topics: {result.bag_span_s:.3f}"
          f" s of bag time in {result.wall_s:.3f} s wall ({pace}, achieved {achieved:.2f}x"
          f"{behind}){acked}", file=sys.stdout)
    return 0
