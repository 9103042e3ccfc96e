"""The channel registry is consistent with the record, the truth and the topic names."""

from __future__ import annotations

import dataclasses

from pkm_interfaces_py import channels, topics
from pkm_ros.core.record import RunRecord
from pkm_ros.core.types import Truth


def test_every_channel_names_a_unique_topic_and_existing_fields() -> None:
    """Topics are unique; record targets are RunRecord fields; plant values are Truth
    fields; plant names attributes are those the record keeps names in."""
    record_fields = {f.name for f in dataclasses.fields(RunRecord)}
    truth_fields = {f.name for f in dataclasses.fields(Truth)}
    assert len(channels.BY_TOPIC) == len(channels.CHANNELS)
    for channel in channels.CHANNELS:
        assert set(channel.record) <= record_fields, channel.topic
        if channel.value:
            assert channel.value.removeprefix("truth.") in truth_fields, channel.topic


def test_recorded_topics_follow_the_command_interface_and_the_plant() -> None:
    """A voltage robot records the voltage topics (by name and forward), not the effort ones,
    and the optional truth channels only when its plant has them."""
    voltage = channels.recorded_topics("voltage", (topics.TRUTH_MOTOR_CURRENT,))
    assert topics.command_topic("voltage") in voltage
    assert voltage[topics.forward_command_topic("voltage")] == "std_msgs/msg/Float64MultiArray"
    assert topics.command_topic("effort") not in voltage
    assert topics.forward_command_topic("effort") not in voltage
    assert topics.TRUTH_MOTOR_CURRENT in voltage and topics.TRUTH_INTERNAL_FORCES in voltage
    effort = channels.recorded_topics("effort")
    assert topics.TRUTH_MOTOR_CURRENT not in effort and topics.TRUTH_SENSOR_WRENCH not in effort
    assert topics.CONTROLLER_STATE in effort and topics.DIAGNOSTICS in effort
