"""Joint PD of seed 004 eq 5 (VELOCE): the law, its limits and its input checks."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("veloce")
TS = 1e-4
GAINS = {"kp": 4000.0, "kd": 6.0, "output_limit": 127.0}
Q_D = np.array([0.2, 0.1, 0.25, 0.05])
Q_DOT_D = np.array([1.0, -0.5, 0.2, 0.0])


def reference() -> Reference:
    return Reference(position=Q_D.copy(), velocity=Q_DOT_D.copy(), acceleration=np.zeros(4))


def test_two_updates_match_eq_5() -> None:
    """Gamma = Kp e_k + Kd (e_k - e_k-1)/Ts with e = q_d - q (e_dot = 0 on the first sample)."""
    controller = build_controller("pd", ROBOT, GAINS, TS)
    q0 = Q_D - np.array([1e-4, -2e-4, 3e-5, 0.0])
    q1 = q0 + np.array([2e-5, 1e-5, -1e-5, 3e-6])
    q_d1 = Q_D + TS * Q_DOT_D
    u0 = controller.update(0.0, Measurement(position=q0.copy()), reference()).copy()
    assert_allclose(u0, 4000.0 * (Q_D - q0), rtol=1e-12)
    moved = Reference(position=q_d1, velocity=Q_DOT_D.copy(), acceleration=np.zeros(4))
    u1 = controller.update(TS, Measurement(position=q1.copy()), moved)
    e0, e1 = Q_D - q0, q_d1 - q1
    assert_allclose(u1, 4000.0 * e1 + 6.0 * (e1 - e0) / TS, rtol=1e-10)


def test_drive_velocity_replaces_the_difference() -> None:
    """A measured velocity is used as q_dot directly."""
    controller = build_controller("pd", ROBOT, GAINS, TS)
    q_dot = np.array([0.3, 0.2, 0.1, 0.0])
    u = controller.update(0.0, Measurement(position=Q_D.copy(), velocity=q_dot), reference())
    assert_allclose(u, 6.0 * (Q_DOT_D - q_dot), rtol=1e-12)


def test_output_is_clipped_to_the_limits() -> None:
    """A 0.1 rad error (400 N*m) gives exactly the 127 N*m limit."""
    controller = build_controller("pd", ROBOT, {"kp": 4000.0, "output_limit": 127.0}, TS)
    u = controller.update(0.0, Measurement(position=Q_D - [0.1, -0.1, 0.0, 0.0]), reference())
    assert_allclose(u, [127.0, -127.0, 0.0, 0.0])


def test_no_limit_means_no_clipping() -> None:
    """Without output limits the raw law is returned."""
    controller = build_controller("pd", ROBOT, {"kp": 4000.0}, TS)
    u = controller.update(0.0, Measurement(position=Q_D - 0.1), reference())
    assert_allclose(u, np.full(4, 400.0))


def test_nan_measurement_is_refused() -> None:
    """A NaN encoder angle or drive velocity raises ControllerInputError."""
    controller = build_controller("pd", ROBOT, GAINS, TS)
    with pytest.raises(ControllerInputError, match="NaN"):
        controller.update(0.0, Measurement(position=np.array([0.1, np.nan, 0.2, 0.0])),
                          reference())
    with pytest.raises(ControllerInputError, match="velocities"):
        controller.update(TS, Measurement(position=Q_D.copy(),
                                          velocity=np.array([0.0, np.inf, 0.0, 0.0])),
                          reference())


def test_inverted_limits_are_refused() -> None:
    """output_lower above output_upper is a configuration error naming the field."""
    gains = {"kp": 1.0, "output_lower": 5.0, "output_upper": -5.0}
    with pytest.raises(ConfigError, match=r"output_lower: limits inverted"):
        build_controller("pd", ROBOT, gains, TS)
    with pytest.raises(ConfigError, match=r"output_limit: must be > 0"):
        build_controller("pd", ROBOT, {"kp": 1.0, "output_limit": -3.0}, TS)


def test_negative_and_non_finite_gains_are_refused() -> None:
    """Negative kd (GainError), NaN kp (ConfigError) and all-zero kp are refused by name."""
    with pytest.raises(GainError, match=r"pd\.gains\.kd: gains must be >= 0"):
        build_controller("pd", ROBOT, {**GAINS, "kd": -1.0}, TS)
    with pytest.raises(ConfigError, match=r"kp: values must be finite"):
        build_controller("pd", ROBOT, {**GAINS, "kp": float("nan")}, TS)
    with pytest.raises(GainError, match="all zero"):
        build_controller("pd", ROBOT, {**GAINS, "kp": 0.0}, TS)


def test_config_round_trips_through_its_mapping() -> None:
    """config_to_mapping then config_from_mapping gives the same gains and limits."""
    cls = type(build_controller("pd", ROBOT, GAINS, TS))
    config = cls.config_from_mapping(GAINS, "pd", ROBOT)
    again = cls.config_from_mapping(cls.config_to_mapping(config), "pd", ROBOT)
    for field in ("kp", "kd", "output_lower", "output_upper"):
        assert_allclose(getattr(again, field), getattr(config, field))


def test_reset_forgets_the_previous_sample() -> None:
    """After reset the first update again takes e_dot = 0."""
    controller = build_controller("pd", ROBOT, GAINS, TS)
    controller.update(0.0, Measurement(position=Q_D - 1e-3), reference())
    controller.reset()
    u = controller.update(0.0, Measurement(position=Q_D - 1e-4), reference())
    assert_allclose(u, np.full(4, 0.4), rtol=1e-10)
