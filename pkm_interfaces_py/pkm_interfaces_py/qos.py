"""QoS profiles of the loop.

Loop topics are RELIABLE + TRANSIENT_LOCAL with a deep history: a node or recorder that
matches late still receives every sample its peers published, so start order does not
matter and nothing is lost. Readers of our writers may be VOLATILE (a user's own node with
default QoS): that combination is compatible. The plant's command reader is VOLATILE so a
user's controller with default QoS can drive it.
"""

from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

LOOP_DEPTH = 10000

LOOP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOOP_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

COMMAND_READER = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOOP_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

# A real-time run's readers of the state, the command and /clock keep only the newest sample:
# a reader that fell behind then answers the latest state, not a backlog of stale ones (as a
# real control loop reads its sensors once per cycle). Compatible with the LOOP writers.
LATEST = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

DIAGNOSTICS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


# [s] a node whose process stops is declared gone this long after: short enough to end a
# run within 2 s, long against the DDS threads' scheduling delays on a loaded 2-core machine.
ALIVE_LEASE_S = 1.5

ALIVE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
    liveliness=LivelinessPolicy.AUTOMATIC,
    liveliness_lease_duration=Duration(seconds=ALIVE_LEASE_S),
)


def offered_qos_for_bag(profile: QoSProfile):
    """The rosbags Qos record of ``profile`` (what rosbag2 v9 stores as offered QoS)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    never = QosTime(0x7FFFFFFF, 0xFFFFFFFF)  # rosbag2's "infinite" duration
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=profile.depth,
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=never,
        lifespan=never,
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=never,
        avoid_ros_namespace_conventions=False,
    )


def reader_compatible_with(offered: list[QoSProfile], depth: int = LOOP_DEPTH) -> QoSProfile:
    """A reader QoS that matches every one of ``offered`` (publishers' profiles), as rosbag2
    adapts its subscriptions: RELIABLE only when every publisher is, TRANSIENT_LOCAL only
    when every publisher is (then a late reader still gets their history)."""
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    transient = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE,
    )

# /joint_states as robot_state_publisher, RViz and Foxglove subscribe to it (rclpy's default
# profile: reliable, volatile, depth 10); display only, so a late viewer simply joins.
JOINT_STATES = QoSProfile(depth=10)
