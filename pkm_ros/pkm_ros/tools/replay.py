"""``pkm replay``: republish a bag's topics over ROS, paced by bag time.

Every selected topic gets a publisher with the QoS the bag recorded as offered (loop topics:
reliable, transient_local, depth 10000), and the raw CDR bytes are published unchanged
(``publisher.publish(raw)``): no deserialization, ~20k messages/s from one process. The bag's
``/clock`` is always replayed with the selected topics, so ``use_sim_time`` nodes follow the
recorded time. Message i is published at wall time ``start + (t_i - t_0) / rate``; when the
bag holds more than the process can publish at that rate, the replay runs behind and says
so. Before exiting it waits until every matched reader has acknowledged every sample.

It uses the caller's ROS_DOMAIN_ID (the point is to feed other nodes of the graph).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from pkm_interfaces_py import qos as loop_qos
from pkm_interfaces_py import topics as loop_topics
from pkm_ros.bags.contents import BagTopic, iter_raw, select_topics
from pkm_ros.core.errors import PkmError
from pkm_ros.nodes.common import ros_context
from pkm_ros.nodes.recorder_node import message_class

_SLEEP_GRANULARITY_S = 0.002  # sleep when this far ahead of the schedule, else publish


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


def qos_profile(topic: BagTopic) -> QoSProfile:
    """The rclpy profile of a topic's first recorded offered QoS (loop QoS if none)."""
    if not topic.qos:
        return loop_qos.DIAGNOSTICS if topic.name == loop_topics.DIAGNOSTICS else loop_qos.LOOP
    offered = topic.qos[0]
    history = HistoryPolicy(_value(offered.history))
    if history not in (HistoryPolicy.KEEP_LAST, HistoryPolicy.KEEP_ALL):
        history = HistoryPolicy.KEEP_LAST
    reliability = ReliabilityPolicy(_value(offered.reliability))
    if reliability not in (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT):
        reliability = ReliabilityPolicy.RELIABLE
    durability = DurabilityPolicy(_value(offered.durability))
    if durability not in (DurabilityPolicy.TRANSIENT_LOCAL, DurabilityPolicy.VOLATILE):
        durability = DurabilityPolicy.VOLATILE
    return QoSProfile(history=history, depth=max(1, int(offered.depth or 1)),
                      reliability=reliability, durability=durability)


class ReplayNode(Node):
    """One raw publisher per replayed topic."""

    def __init__(self, selected: list[BagTopic], **kwargs: Any) -> None:
        super().__init__("pkm_replay", **kwargs)
        self.publishers_by_topic = {
            topic.name: self.create_publisher(message_class(topic.msgtype), topic.name,
                                              qos_profile(topic))
            for topic in selected}

    def subscriptions_matched(self) -> int:
        """Subscriptions matched on all replayed topics together."""
        return sum(p.get_subscription_count() for p in self.publishers_by_topic.values())

    def wait_for_acks(self, timeout_s: float) -> None:
        """Until every matched reader has acknowledged every sample (or the timeout)."""
        for publisher in self.publishers_by_topic.values():
            publisher.wait_for_all_acked(Duration(seconds=timeout_s))


def replay(bag: Path, rate: float | None = 1.0, wanted: list[str] | None = None,
           wait_subscribers: int = 0, wait_timeout_s: float = 30.0) -> ReplayResult:
    """Publish a bag's topics; ``rate`` None means as fast as possible.

    Raises:
        BagError: Bad bag path or unknown topic (before any node starts).
        ReplayError: Bad rate, or ``wait_subscribers`` not matched within the timeout.
    """
    if rate is not None and not rate > 0.0:
        raise ReplayError(f"--rate: must be > 0, got {rate}")
    selected = select_topics(bag, wanted)
    if wanted:
        names = {t.name for t in selected}
        selected += [t for t in select_topics(bag, None)
                     if t.name == loop_topics.CLOCK and t.name not in names]
    node = None
    with ros_context() as context:
        try:
            node = ReplayNode(selected, context=context)
            if wait_subscribers > 0:
                deadline = time.monotonic() + wait_timeout_s
                while node.subscriptions_matched() < wait_subscribers:
                    if time.monotonic() > deadline:
                        raise ReplayError(
                            f"--wait-subscribers: {node.subscriptions_matched()} of "
                            f"{wait_subscribers} subscriptions matched within "
                            f"{wait_timeout_s:g} s")
                    time.sleep(0.01)
            publishers = {name: pub.publish for name, pub in node.publishers_by_topic.items()}
            count, first_ns, last_ns, max_lag = 0, None, 0, 0.0
            scale = None if rate is None else 1e-9 / rate
            start = time.perf_counter()
            for topic, t_ns, raw in iter_raw(bag, set(publishers)):
                if first_ns is None:
                    first_ns = t_ns
                if scale is not None:
                    due = start + (t_ns - first_ns) * scale
                    ahead = due - time.perf_counter()
                    if ahead > _SLEEP_GRANULARITY_S:
                        time.sleep(ahead)
                    elif -ahead > max_lag:
                        max_lag = -ahead
                publishers[topic](raw)
                count += 1
                last_ns = t_ns
            wall = time.perf_counter() - start
            node.wait_for_acks(5.0)
            span = (last_ns - first_ns) * 1e-9 if first_ns is not None else 0.0
            return ReplayResult(count, len(publishers), span, wall, max_lag)
        finally:
            if node is not None:
                node.destroy_node()


def main(args: argparse.Namespace) -> int:
    """``pkm replay`` handler: replay and print one summary line."""
    rate = None if args.as_fast_as_possible else args.rate
    result = replay(Path(args.bag), rate, args.topics, args.wait_subscribers)
    achieved = result.bag_span_s / result.wall_s if result.wall_s > 0 else float("inf")
    pace = "as fast as possible" if rate is None else f"rate {rate:g}"
    behind = f", up to {result.max_lag_s:.3f} s behind schedule" \
        if rate is not None and result.max_lag_s > 0.01 else ""
    print(f"replayed {result.messages} messages on {result.topics} topics: {result.bag_span_s:.3f}"
          f" s of bag time in {result.wall_s:.3f} s wall ({pace}, achieved {achieved:.2f}x"
          f"{behind})", file=sys.stdout)
    return 0
