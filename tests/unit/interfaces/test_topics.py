"""The loop's topic names and the run-end rule both the nodes and the bag readers apply."""

from __future__ import annotations

import pytest

from pkm_interfaces_py import topics


@pytest.mark.parametrize("name, message, level, expected", [
    ("plant", "done", b"\x00", True),
    ("plant", "t = 0.1 s: q1 hit its end stop", 2, True),
    ("plant", "started", b"\x00", False),
    ("plant", "command rejected", b"\x01", False),
    ("pd_controller", "done", 0, False),
])
def test_only_the_plants_done_or_error_ends_the_run(name, message, level, expected) -> None:
    """The plant's OK "done" and its ERROR end a run, with rclpy (bytes) or rosbags (int)
    levels; its "started", warnings and other nodes' statuses do not."""
    assert topics.is_run_end(name, message, level) is expected


def test_unknown_command_kind_is_refused() -> None:
    """A command interface other than effort and voltage names the accepted ones (the old
    force and torque topics are for reading old bags only)."""
    with pytest.raises(ValueError, match="effort, voltage"):
        topics.command_topic("force")
    assert topics.command_topic("effort") == "/pkm/command/effort"
    assert topics.LEGACY_COMMAND_TOPICS["effort"] == ("/pkm/command/force",
                                                      "/pkm/command/torque")


def test_forward_commands_have_one_topic_per_command_kind() -> None:
    """Float64MultiArray commands go to ``/pkm/<kind>_controller/commands`` for the same two
    kinds, refused alike otherwise."""
    assert topics.forward_command_topic("effort") == "/pkm/effort_controller/commands"
    assert topics.forward_command_topic("voltage") == "/pkm/voltage_controller/commands"
    with pytest.raises(ValueError, match="effort, voltage"):
        topics.forward_command_topic("position")
