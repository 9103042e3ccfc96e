"""The QoS `pkm replay` offers: the bag's recorded offers, and what --wait-subscribers keeps."""

from __future__ import annotations

from typing import Any

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, ReliabilityPolicy


def offer(history: int = 1, depth: int = 10, reliability: int = 1, durability: int = 2,
          deadline: tuple[int, int] = (0x7FFFFFFF, 0xFFFFFFFF), liveliness: int = 0) -> Any:
    """A rosbags Qos record as metadata.yaml offered_qos_profiles parse to (rosbag2's numbers:
    history 1 keep_last / 2 keep_all, reliability 1 reliable / 2 best_effort, durability
    1 transient_local / 2 volatile)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    never = QosTime(0x7FFFFFFF, 0xFFFFFFFF)
    return Qos(history=QosHistory(history), depth=depth, reliability=QosReliability(reliability),
               durability=QosDurability(durability), deadline=QosTime(*deadline),
               lifespan=never, liveliness=QosLiveliness(liveliness),
               liveliness_lease_duration=never, avoid_ros_namespace_conventions=False)


def topic(name: str, *offers: Any) -> Any:
    """A bag topic with these recorded offers."""
    from pkm_ros.bags.contents import BagTopic

    return BagTopic(name, "sensor_msgs/msg/JointState", 1, tuple(offers))


def test_one_recorded_offer_is_offered_as_recorded() -> None:
    """A best-effort, volatile, keep-last 7 offer is replayed as exactly that; rosbag2's
    infinite durations stay rclpy's defaults."""
    from pkm_ros.tools.replay import qos_profile

    profile = qos_profile(topic("/a", offer(depth=7, reliability=2, durability=2)))
    assert (profile.history, profile.depth, profile.reliability, profile.durability) == (
        HistoryPolicy.KEEP_LAST, 7, ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE)
    assert profile.deadline == Duration()


def test_several_offers_give_the_strongest_every_reader_could_match() -> None:
    """Best effort + reliable, volatile + transient_local, depths 5 and 50: reliable,
    transient_local, keep-last 50 (not just the first offer)."""
    from pkm_ros.tools.replay import qos_profile

    profile = qos_profile(topic("/a", offer(depth=5, reliability=2, durability=2),
                                offer(depth=50, reliability=1, durability=1)))
    assert (profile.history, profile.depth, profile.reliability, profile.durability) == (
        HistoryPolicy.KEEP_LAST, 50, ReliabilityPolicy.RELIABLE,
        DurabilityPolicy.TRANSIENT_LOCAL)


def test_finite_deadline_and_liveliness_are_kept() -> None:
    """A recorded 0.5 s deadline and automatic liveliness are offered again."""
    from pkm_ros.tools.replay import qos_profile

    profile = qos_profile(topic("/a", offer(deadline=(0, 500_000_000), liveliness=1)))
    assert profile.deadline == Duration(nanoseconds=500_000_000)
    assert profile.liveliness == LivelinessPolicy.AUTOMATIC


def test_keep_all_makes_a_best_effort_offer_reliable_and_keeps_its_durability() -> None:
    """--wait-subscribers: reliable KEEP_ALL whatever was recorded, the durability recorded."""
    from pkm_ros.tools.replay import qos_profile

    profile = qos_profile(topic("/a", offer(depth=3, reliability=2, durability=2)),
                          keep_all=True)
    assert (profile.history, profile.reliability, profile.durability) == (
        HistoryPolicy.KEEP_ALL, ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)


def test_a_topic_recorded_without_offers_gets_the_loop_qos() -> None:
    """No recorded offer: the loop profile (diagnostics: its own depth), not a shared one."""
    from pkm_interfaces_py import qos
    from pkm_ros.tools.replay import qos_profile

    loop = qos_profile(topic("/pkm/encoder_state"))
    diagnostics = qos_profile(topic("/diagnostics"))
    assert (loop.depth, loop.durability) == (qos.LOOP.depth, qos.LOOP.durability)
    assert diagnostics.depth == qos.DIAGNOSTICS.depth
    assert qos_profile(topic("/pkm/encoder_state")) is not qos.LOOP
