"""Actuator ratings: counting, peaks, the warn and stop policies, and the YAML parser."""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError, RatingError
from pkm_ros.core.plant.ratings import RatingsConfig, RatingsMonitor, ratings_from_mapping

NAMES = ("m1", "m2", "m3")
SRC = "drive datasheet"


def mapping(policy: str = "warn", **extra: Any) -> dict[str, Any]:
    """A ratings mapping with a speed and a per-actuator current rating."""
    return {"policy": policy,
            "speed": {"value": 50.0, "unit": "rad/s", "source": SRC},
            "current": {"value": [2.0, 3.0, 4.0], "unit": "A", "source": SRC}, **extra}


def monitor(policy: str = "warn") -> RatingsMonitor:
    """A monitor of three motors rated 50 rad/s and 2, 3, 4 A, with no voltage rating."""
    return RatingsMonitor(ratings_from_mapping(mapping(policy), "robot.ratings", 3, "rad/s"),
                          NAMES)


def test_steps_over_peak_ratio_and_actuator_are_tracked() -> None:
    """Steps with any actuator over are counted once each; the peak |x| / rating, its actuator
    and time are kept."""
    m = monitor()
    currents = [[1.0, 1.0, 1.0], [2.4, 0.0, 0.0], [2.4, -3.3, 0.0], [0.0, 0.0, -5.0],
                [0.0, 0.0, 1.0]]
    for k, current in enumerate(currents):
        m.check(0.1 * k, None, np.array(current), None)
    record = m.records["current"]
    assert record.steps_over == 3
    assert_allclose(record.peak_ratio, 5.0 / 4.0, rtol=1e-15)
    assert record.peak_actuator == 2 and record.peak_time_s == pytest.approx(0.3, abs=1e-15)
    assert record.first_over_s == pytest.approx(0.1, abs=1e-15)
    assert m.summary() == {
        "rating_speed_steps_over": 0, "rating_speed_peak_ratio": 0.0,
        "rating_speed_peak_actuator": "",
        "rating_current_steps_over": 3, "rating_current_peak_ratio": 1.25,
        "rating_current_peak_actuator": "m3",
    }


def test_value_at_the_rating_is_not_over() -> None:
    """|x| equal to the rating is within it (ratio 1, not counted)."""
    m = monitor()
    assert m.check(0.0, np.array([-50.0, 50.0, 0.0]), None, None) is False
    assert m.records["speed"].steps_over == 0
    assert m.records["speed"].peak_ratio == 1.0


def test_warn_returns_true_once_per_rating() -> None:
    """Under warn, check is True at the first excursion of each rating only, and message()
    names the rating first exceeded at that check."""
    m = monitor()
    fast, slow = np.array([0.0, 60.0, 0.0]), np.zeros(3)
    high = np.array([0.0, 0.0, 4.5])
    results, messages = [], []
    for t, speed, current in ((0.0, fast, slow), (0.1, fast, slow), (0.2, slow, high),
                              (0.3, fast, high)):
        results.append(m.check(t, speed, current, None))
        messages.append(m.message())
    assert results == [True, False, True, False]
    assert m.records["speed"].steps_over == 3 and m.records["current"].steps_over == 2
    assert messages == [
        "speed rating exceeded: actuator 'm2' at 60 rad/s, rating 50 rad/s, t = 0 s", "",
        "current rating exceeded: actuator 'm3' at 4.5 A, rating 4 A, t = 0.2 s", ""]


def test_two_ratings_first_exceeded_together_both_warn() -> None:
    """Speed and current first exceeded at the same step give True and one message naming
    both."""
    m = monitor()
    assert m.check(0.5, np.array([51.0, 0.0, 0.0]), np.array([0.0, 3.5, 0.0]), None) is True
    assert m.message() == ("speed rating exceeded: actuator 'm1' at 51 rad/s, rating 50 rad/s, "
                           "t = 0.5 s; current rating exceeded: actuator 'm2' at 3.5 A, rating "
                           "3 A, t = 0.5 s")


def test_stop_raises_naming_actuator_value_rating_unit_and_time() -> None:
    """Under stop, the first excursion raises RatingError with a one-line message."""
    m = monitor("stop")
    m.check(0.0, np.array([10.0, 10.0, 10.0]), None, None)
    message = "speed rating exceeded: actuator 'm3' at -61.5 rad/s, rating 50 rad/s, t = 0.0125 s"
    with pytest.raises(RatingError, match=re.escape(message)):
        m.check(0.0125, np.array([10.0, 55.0, -61.5]), None, None)
    assert m.records["speed"].first_over_s == 0.0125


def test_absent_ratings_and_quantities_are_ignored() -> None:
    """A voltage passed without a voltage rating, and a rated speed passed as None, are not
    checked."""
    m = monitor("stop")
    assert m.check(0.0, None, np.zeros(3), np.array([1e6, 1e6, 1e6])) is False
    assert "voltage" not in m.records
    assert "rating_voltage_steps_over" not in m.summary()
    assert m.records["speed"].peak_actuator == -1


def test_reset_forgets_counts_peaks_and_warnings() -> None:
    """After reset the first excursion warns again."""
    m = monitor()
    assert m.check(0.0, np.array([60.0, 0.0, 0.0]), None, None)
    m.reset()
    assert m.records["speed"].steps_over == 0 and m.message() == ""
    assert m.check(1.0, np.array([60.0, 0.0, 0.0]), None, None)


def test_config_reads_units_and_leaves_absent_ratings_none() -> None:
    """Speed broadcasts to every actuator, current is per actuator, voltage absent is None."""
    config = ratings_from_mapping(mapping(), "r", 3, "rad/s")
    assert config == RatingsConfig(policy="warn", speed=config.speed,
                                   current_a=config.current_a, voltage_v=None,
                                   speed_unit="rad/s")
    assert_allclose(config.speed, [50.0, 50.0, 50.0], rtol=0)
    assert_allclose(config.current_a, [2.0, 3.0, 4.0], rtol=0)


@pytest.mark.parametrize(("data", "message"), [
    (mapping(policy="halt"), "robot.ratings.policy: expected one of warn, stop, got 'halt'"),
    ({k: v for k, v in mapping().items() if k != "policy"}, "robot.ratings.policy: expected"),
    (mapping(voltage={"value": -48.0, "unit": "V", "source": SRC}),
     "robot.ratings.voltage.value: values must be >= 0"),
    (mapping(voltage={"value": 0.0, "unit": "V", "source": SRC}),
     "robot.ratings.voltage: values must be > 0"),
    (mapping(voltage={"value": float("inf"), "unit": "V", "source": SRC}),
     "robot.ratings.voltage.value: values must be finite"),
    (mapping(speed={"value": 50.0, "unit": "m/s", "source": SRC}),
     "robot.ratings.speed.unit: expected 'rad/s', got 'm/s'"),
    (mapping(current={"value": 2.0, "unit": "A"}), "robot.ratings.current.source"),
    (mapping(torque={"value": 2.0, "unit": "N*m", "source": SRC}),
     "robot.ratings.torque: unknown key"),
])
def test_bad_ratings_are_refused(data: dict[str, Any], message: str) -> None:
    """Unknown or missing policy, negative, zero or infinite ratings, a wrong unit, a missing
    source and an unknown key raise ConfigError naming the field."""
    with pytest.raises(ConfigError, match=re.escape(message)):
        ratings_from_mapping(data, "robot.ratings", 3, "rad/s")


def test_actuator_count_must_match_the_ratings() -> None:
    """Two names for three ratings is a configuration error."""
    with pytest.raises(ConfigError, match="3 values for 2 actuators"):
        RatingsMonitor(ratings_from_mapping(mapping(), "r", 3, "rad/s"), NAMES[:2])
