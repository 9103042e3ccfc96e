"""Cascade PID + eq-50 compensator of seed 000."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.cascade_pid import CascadePidConfig, CascadePidController
from pkm_ros.core.controllers.cascade_pid_lag import CascadePidLagController, cascade_part
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("stewart")
TS = 1e-4
GAINS = {"kp1": 5.0, "ki1": 0.5, "kd1": 0.0, "kp2": 0.01, "ki2": 1.25, "kp3": 1.4,
         "ki3": 2.2e4, "current_limit_a": 3.4, "voltage_limit_v": 48.0}


def inputs(k: int) -> tuple[Measurement, Reference]:
    """A varying measurement and reference at step k."""
    theta = np.full(6, 1e-3 * k) + np.arange(6) * 1e-4
    ref = Reference(position=np.full(6, 0.01 * k), velocity=np.zeros(6),
                    acceleration=np.zeros(6))
    return Measurement(position=theta, current=np.full(6, 0.01 * np.sin(k))), ref


def test_is_the_cascade_with_a_shaped_speed_reference() -> None:
    """The lag controller subclasses the cascade and its config is a cascade config."""
    c = build_controller("cascade_pid_lag", ROBOT, {**GAINS, "t1_s": 1.0, "t2_s": 0.1}, TS)
    assert isinstance(c, CascadePidController) and isinstance(c.config, CascadePidConfig)
    assert c.scheme == "cascade_pid_lag"


def test_equal_time_constants_reproduce_the_plain_cascade() -> None:
    """T1 = T2 makes C(s) = 1: the commands equal the plain cascade's, step by step."""
    lag = build_controller("cascade_pid_lag", ROBOT, {**GAINS, "t1_s": 0.3, "t2_s": 0.3}, TS)
    plain = build_controller("cascade_pid", ROBOT, GAINS, TS)
    for k in range(20):
        m, r = inputs(k)
        assert_allclose(lag.update(k * TS, m, r), plain.update(k * TS, m, r), rtol=1e-12)


def test_speed_reference_is_the_tustin_image_of_the_position_loop_output() -> None:
    """omega_d*_k = b0 omega_d_k + b1 omega_d_{k-1} - a1 omega_d*_{k-1} (eq 50, Tustin)."""
    t1, t2 = 20.0, 0.8
    lag = build_controller("cascade_pid_lag", ROBOT, {**GAINS, "t1_s": t1, "t2_s": t2}, TS)
    plain = build_controller("cascade_pid", ROBOT, GAINS, TS)
    c = 2 / TS
    b0, b1, a1 = (1 + c * t1) / (1 + c * t2), (1 - c * t1) / (1 + c * t2), \
        (1 - c * t2) / (1 + c * t2)
    previous_in = previous_out = np.zeros(6)
    for k in range(5):
        m, r = inputs(k)
        lag.update(k * TS, m, r)
        plain.update(k * TS, m, r)
        omega_d = plain.internal_state()[:6]  # the position loop's output (eq 47)
        expected = b0 * omega_d + b1 * previous_in - a1 * previous_out
        assert_allclose(lag.internal_state()[:6], expected, rtol=1e-12)
        previous_in, previous_out = omega_d.copy(), expected


@pytest.mark.parametrize("key, value", [("t1_s", 0.0), ("t2_s", -0.8), ("t1_s", float("inf"))])
def test_non_positive_or_non_finite_time_constants_are_refused(key: str, value: float) -> None:
    """T1, T2 <= 0 raise GainError; inf raises ConfigError."""
    gains = {**GAINS, "t1_s": 20.0, "t2_s": 0.8, key: value}
    with pytest.raises(ConfigError, match=key):
        build_controller("cascade_pid_lag", ROBOT, gains, TS)
    if np.isfinite(value):
        with pytest.raises(GainError):
            build_controller("cascade_pid_lag", ROBOT, gains, TS)


def test_missing_time_constant_is_refused() -> None:
    """t1_s and t2_s are required."""
    with pytest.raises(ConfigError, match="t2_s"):
        build_controller("cascade_pid_lag", ROBOT, {**GAINS, "t1_s": 1.0}, TS)


def test_shipped_gains_are_the_cascade_gains_plus_the_compensator() -> None:
    """The lag YAML has exactly the NC gains plus T1 = 20 s, T2 = 0.8 s; mapping round-trips."""
    lag = load_yaml(resolve("controllers", "stewart_cascade_pid_lag"))["gains"]
    plain = load_yaml(resolve("controllers", "stewart_cascade_pid"))["gains"]
    config = CascadePidLagController.config_from_mapping(lag, "gains", ROBOT)
    baseline = CascadePidController.config_from_mapping(plain, "gains", ROBOT)
    for key, value in CascadePidController.config_to_mapping(baseline).items():
        assert_allclose(np.asarray(CascadePidController.config_to_mapping(
            cascade_part(config))[key]), np.asarray(value), rtol=0)
    assert_allclose(config.t1_s, 20.0) and assert_allclose(config.t2_s, 0.8)
    mapping = CascadePidLagController.config_to_mapping(config)
    again = CascadePidLagController.config_from_mapping(mapping, "gains", ROBOT)
    assert_allclose(again.t1_s, config.t1_s) and assert_allclose(again.t2_s, config.t2_s)


def test_new_gains_keep_the_compensator_state() -> None:
    """set_config swaps the coefficients but keeps the section's last input and output."""
    c = build_controller("cascade_pid_lag", ROBOT, {**GAINS, "t1_s": 1.0, "t2_s": 0.1}, TS)
    for k in range(3):
        c.update(k * TS, *inputs(k))
    state = c._compensator._y.copy()
    c.set_config(CascadePidLagController.config_from_mapping(
        {**GAINS, "t1_s": 2.0, "t2_s": 0.1}, "gains", ROBOT))
    assert_allclose(c._compensator._y, state, rtol=0)
    c.reset()
    assert_allclose(c._compensator._y, 0.0, atol=0)
