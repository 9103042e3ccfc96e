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
