"""Validation and delay of commands between controller and plant."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from pkm_ros.core.command_pipeline import CommandPipeline


def test_without_delay_the_command_is_applied_at_once() -> None:
    """With 0 samples of delay the pushed command is the applied one."""
    pipeline = CommandPipeline(2)
    assert_array_equal(pipeline.push([1.0, 2.0]), [1.0, 2.0])


def test_delay_of_two_samples_applies_zero_then_the_old_commands() -> None:
    """With 2 samples of delay the applied sequence is 0, 0, u0, u1."""
    pipeline = CommandPipeline(1, delay_steps=2)
    applied = [pipeline.push([float(k + 1)])[0] for k in range(4)]
    assert applied == [0.0, 0.0, 1.0, 2.0]


def test_nan_command_is_replaced_by_the_last_safe_one() -> None:
    """A command with NaN is rejected and the previous valid command is held."""
    pipeline = CommandPipeline(2)
    pipeline.push([1.0, -1.0])
    assert_array_equal(pipeline.push([np.nan, 0.0]), [1.0, -1.0])
    assert pipeline.rejected == 1 and "NaN" in pipeline.last_rejection


def test_command_of_wrong_length_is_rejected() -> None:
    """A command with 3 values for 2 actuators is rejected, naming the lengths."""
    pipeline = CommandPipeline(2)
    assert_array_equal(pipeline.push([1.0, 2.0, 3.0]), [0.0, 0.0])
    assert "3 values, expected 2" in pipeline.last_rejection


def test_negative_delay_is_refused() -> None:
    """A negative delay is a configuration error."""
    with pytest.raises(ValueError, match="delay"):
        CommandPipeline(2, delay_steps=-1)


def test_assembler_places_values_by_name_in_any_order() -> None:
    """(d3, d1) values land on d1 and d3; the command is complete once both are set."""
    from pkm_ros.core.command_pipeline import CommandAssembler

    assembler = CommandAssembler(("d1", "d3"))
    assert assembler.add(("d3",), np.array([-1.0]), np.zeros(2)) == ""
    assert not assembler.complete and assembler.missing() == ["d1"]
    assert assembler.add(("d1",), np.array([2.0]), np.zeros(2)) == ""
    assert assembler.complete
    np.testing.assert_array_equal(assembler.values, [2.0, -1.0])
    assembler.start()
    assert assembler.missing() == ["d1", "d3"]


def test_assembler_rejects_unknown_names_and_wrong_lengths_holding_the_fallback() -> None:
    """A message with an unknown name or a length mismatch sets its known actuators to the
    fallback and says why; a message naming nothing known sets nothing."""
    from pkm_ros.core.command_pipeline import CommandAssembler

    assembler = CommandAssembler(("d1", "d3"))
    fallback = np.array([0.5, -0.5])
    assert "unknown actuator 'wrist'" in assembler.add(("d1", "wrist"), np.ones(2), fallback)
    assert "2 names but 3 values" in assembler.add(("d3", "d1"), np.ones(3), fallback)
    np.testing.assert_array_equal(assembler.values, [0.5, -0.5])
    assert assembler.complete and assembler.rejected == 2
    assembler.start()
    assembler.add(("gripper",), np.ones(1), fallback)
    assert assembler.missing() == ["d1", "d3"]


def test_assembler_finds_two_controllers_claiming_one_actuator() -> None:
    """Claims (d1,) and (d3, d1) conflict on d1, in either order; a repeat of a claim and
    disjoint claims do not."""
    from pkm_ros.core.command_pipeline import CommandAssembler

    for first, second in ((("d1",), ("d3", "d1")), (("d3", "d1"), ("d1",))):
        assembler = CommandAssembler(("d1", "d3"))
        assert assembler.claim(first) == ""
        assembler.add(first, np.zeros(len(first)), np.zeros(2))
        assert "actuator d1 is claimed by two controllers" in assembler.claim(second)
    assembler = CommandAssembler(("d1", "d3"))
    assembler.add(("d1",), np.zeros(1), np.zeros(2))
    assert assembler.claim(("d1",)) == "" and assembler.claim(("d3",)) == ""


def test_a_bad_message_of_a_known_controller_is_no_second_claim() -> None:
    """After the claim (d1, d3), a message naming (d1, wrist) or (d1, d1) is no conflict: it
    is rejected by add, d1 and d3 held at the fallback."""
    from pkm_ros.core.command_pipeline import CommandAssembler

    assembler = CommandAssembler(("d1", "d3"))
    fallback = np.array([0.5, -0.5])
    assembler.add(("d1", "d3"), np.zeros(2), fallback)
    for bad in (("d1", "wrist"), ("d1", "d1")):
        assert assembler.claim(bad) == ""
        assembler.start()
        assert assembler.add(bad, np.ones(2), fallback)
        np.testing.assert_array_equal(assembler.values[:1], [0.5])
    assert assembler.rejected == 2
