"""The recorder's adaptive reader QoS (pkm_interfaces_py.qos.reader_compatible_with)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_check_compatible

from pkm_interfaces_py import qos

DEFAULT = QoSProfile(depth=10)  # rclpy's default: reliable, volatile
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


def test_our_publishers_alone_give_a_transient_local_reliable_reader() -> None:
    """With only our loop publishers the reader keeps their history (late join loses nothing)."""
    reader = qos.reader_compatible_with([qos.LOOP, qos.LOOP])
    assert reader.reliability == ReliabilityPolicy.RELIABLE
    assert reader.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_every_mix_of_publishers_is_matched() -> None:
    """The reader is compatible with each publisher, whatever mix of reliability and
    durability is present."""
    for offered in ([qos.LOOP, DEFAULT], [DEFAULT], [BEST_EFFORT, qos.LOOP], [BEST_EFFORT]):
        reader = qos.reader_compatible_with(offered)
        for publisher in offered:
            compatibility, reason = qos_check_compatible(publisher, reader)
            assert compatibility.name != "ERROR", (offered, reason)
