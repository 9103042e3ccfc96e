"""The floor of a lockstep step: an empty raw round trip in one process and across two."""

from __future__ import annotations

import math

import pytest

from pkm_ros.tools.floor_bench import round_trip_floor_us


@pytest.mark.parametrize("layout", ["composed", "processes"])
def test_the_empty_round_trip_is_measured_in_each_layout(ros_domain: int, layout: str) -> None:
    """100 round trips after the warm-up give a finite positive mean, in one process and
    with the echo in a child process."""
    floor_us = round_trip_floor_us(layout, round_trips=100)
    assert math.isfinite(floor_us) and floor_us > 0.0


def test_bad_arguments_are_refused() -> None:
    """An unknown layout or fewer than one round trip is a ValueError naming it."""
    with pytest.raises(ValueError, match="layout"):
        round_trip_floor_us("core")
    with pytest.raises(ValueError, match="round_trips"):
        round_trip_floor_us("composed", round_trips=0)
