"""Three-loop cascade PID of seed 000 (eq 47-49), each loop against a hand calculation."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.controllers import build_controller, load_scheme
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.controllers.cascade_pid import CascadePidController
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("stewart")
TS = 1e-4
GAINS = {"kp1": 5.0, "ki1": 0.5, "kd1": 0.01, "kp2": 0.01, "ki2": 1.25, "kd2": 1e-6,
         "kp3": 1.4, "ki3": 2.2e4, "kd3": 1e-5, "current_limit_a": 3.4,
         "voltage_limit_v": 48.0}


def controller(**changes: object) -> CascadePidController:
    """A cascade controller on the Stewart robot with GAINS (plus changes)."""
    return build_controller("cascade_pid", ROBOT, {**GAINS, **changes}, TS)


def reference(theta_d: np.ndarray) -> Reference:
    """A joint reference at motor angles theta_d [rad]."""
    return Reference(position=np.asarray(theta_d, float), velocity=np.zeros(6),
                     acceleration=np.zeros(6))


def measurement(theta: np.ndarray, current: np.ndarray) -> Measurement:
    """Encoder angles [rad] and drive currents [A]."""
    return Measurement(position=np.asarray(theta, float), current=np.asarray(current, float))


def test_first_sample_by_hand() -> None:
    """First sample: no derivative terms, zero speed estimate, rectangular integrals."""
    c = controller()
    theta_d = np.linspace(0.1, 0.6, 6)
    theta = np.linspace(0.0, 0.05, 6)
    current = np.full(6, 0.02)
    u = c.update(0.0, measurement(theta, current), reference(theta_d)).copy()
    e1 = theta_d - theta
    omega_d = 5.0 * e1 + 0.5 * TS * e1
    i_d = 0.01 * omega_d + 1.25 * TS * omega_d
    e3 = i_d - current
    assert_allclose(u, 1.4 * e3 + 2.2e4 * TS * e3, rtol=1e-13)
    state = c.internal_state()
    assert_allclose(state[:6], omega_d, rtol=1e-14)
    assert_allclose(state[6:12], 0.0, atol=0)
    assert_allclose(state[12:18], i_d, rtol=1e-14)
    assert_allclose(state[18:], current, rtol=0)


def test_second_sample_by_hand_with_derivatives_and_speed_estimate() -> None:
    """Second sample: backward-difference speed, accumulated integrals, D on the errors."""
    c = controller()
    theta_d0, theta0, i0 = np.full(6, 0.3), np.full(6, 0.01), np.full(6, 0.05)
    theta_d1, theta1, i1 = np.full(6, 0.32), np.full(6, 0.012), np.full(6, 0.07)
    c.update(1.0, measurement(theta0, i0), reference(theta_d0))
    u = c.update(1.0 + TS, measurement(theta1, i1), reference(theta_d1)).copy()
    # loop 1 (eq 47)
    e1_0, e1_1 = theta_d0 - theta0, theta_d1 - theta1
    w0 = 5.0 * e1_0 + 0.5 * TS * e1_0
    w1 = 5.0 * e1_1 + 0.5 * TS * (e1_0 + e1_1) + 0.01 * (e1_1 - e1_0) / TS
    # loop 2 (eq 48), speed estimate 0 then (theta1 - theta0)/Ts
    e2_0, e2_1 = w0, w1 - (theta1 - theta0) / TS
    i_d0 = 0.01 * e2_0 + 1.25 * TS * e2_0
    i_d1 = 0.01 * e2_1 + 1.25 * TS * (e2_0 + e2_1) + 1e-6 * (e2_1 - e2_0) / TS
    # loop 3 (eq 49)
    e3_0, e3_1 = i_d0 - i0, i_d1 - i1
    expected = 1.4 * e3_1 + 2.2e4 * TS * (e3_0 + e3_1) + 1e-5 * (e3_1 - e3_0) / TS
    assert_allclose(u, expected, rtol=1e-12)
    assert_allclose(c.internal_state()[6:12], (theta1 - theta0) / TS, rtol=1e-12)


def test_current_reference_is_limited_without_winding_up() -> None:
    """A huge speed error clips i_d at 3.4 A and freezes the speed integral."""
    c = controller()
    c.update(0.0, measurement(np.zeros(6), np.zeros(6)), reference(np.full(6, 1e3)))
    assert_allclose(c.internal_state()[12:18], 3.4, rtol=0)
    assert_allclose(c.speed_loop.integral, 0.0, atol=0)


def test_voltage_is_limited_to_the_supply() -> None:
    """A large current error clips the voltage at +-48 V and freezes the current integral."""
    c = controller()
    u = c.update(0.0, measurement(np.zeros(6), np.full(6, -50.0)), reference(np.zeros(6)))
    assert_allclose(u, 48.0, rtol=0)
    assert_allclose(c.current_loop.integral, 0.0, atol=0)


def test_integral_unwinds_when_the_error_reverses() -> None:
    """Clipped by a large integral, an error of the opposite sign is still integrated."""
    c = controller(kd3=0.0)
    c.current_loop.integral[:] = 100.0  # [V] output clipped at +48 V by the integral alone
    i_a = np.full(6, 0.01)  # error i_d - i_a = -0.01 A: pulls the output back
    u = c.update(0.0, measurement(np.zeros(6), i_a), reference(np.zeros(6)))
    assert_allclose(u, 48.0, rtol=0)
    assert_allclose(c.current_loop.integral, 100.0 + 2.2e4 * TS * (-0.01), rtol=1e-14)


def test_speed_filter_smooths_the_speed_estimate() -> None:
    """With speed_filter_tau_s the speed is the Tustin low-pass of the backward difference."""
    tau = 1e-3
    c = controller(speed_filter_tau_s=tau)
    c.update(0.0, measurement(np.zeros(6), np.zeros(6)), reference(np.zeros(6)))
    c.update(TS, measurement(np.full(6, 1e-3), np.zeros(6)), reference(np.zeros(6)))
    raw = 1e-3 / TS
    b0 = TS / (TS + 2 * tau)  # Tustin of 1/(1 + tau s): b0 = b1 = Ts/(Ts + 2 tau)
    assert_allclose(c.internal_state()[6:12], b0 * raw, rtol=1e-12)


def test_reset_restores_the_first_sample_behaviour() -> None:
    """After reset the same inputs give the first-sample command again."""
    c = controller()
    args = (measurement(np.full(6, 0.1), np.zeros(6)), reference(np.full(6, 0.2)))
    first = c.update(0.0, *args).copy()
    c.update(TS, *args)
    c.reset()
    assert_allclose(c.update(0.0, *args), first, rtol=0)


def test_nan_measurement_is_refused() -> None:
    """A NaN encoder angle raises ControllerInputError (base._step_period)."""
    with pytest.raises(ControllerInputError, match="NaN"):
        controller().update(0.0, measurement(np.full(6, np.nan), np.zeros(6)),
                            reference(np.zeros(6)))


def test_nan_or_missing_current_is_refused() -> None:
    """A NaN current or a drive without current measurement raises ControllerInputError."""
    with pytest.raises(ControllerInputError, match="currents"):
        controller().update(0.0, measurement(np.zeros(6), np.full(6, np.inf)),
                            reference(np.zeros(6)))
    with pytest.raises(ControllerInputError, match="current"):
        controller().update(0.0, Measurement(position=np.zeros(6)), reference(np.zeros(6)))


def test_time_must_increase() -> None:
    """dt <= 0 between updates raises ControllerInputError."""
    c = controller()
    args = (measurement(np.zeros(6), np.zeros(6)), reference(np.zeros(6)))
    c.update(1.0, *args)
    with pytest.raises(ControllerInputError, match="increase"):
        c.update(1.0, *args)


@pytest.mark.parametrize("key, value, error", [
    ("kp2", -0.01, GainError), ("ki3", float("nan"), ConfigError), ("kp1", 0.0, GainError),
    ("current_limit_a", 0.0, GainError), ("voltage_limit_v", -48.0, GainError),
    ("speed_filter_tau_s", -1e-3, GainError), ("kd1", [0.0, 0.0], ConfigError),
    ("kp3", "fast", ConfigError),
])
def test_invalid_gains_are_refused(key: str, value: object, error: type) -> None:
    """Negative, non-finite, zero-proportional, wrong-length gains and bad limits are refused."""
    with pytest.raises(error, match=key):
        controller(**{key: value})


def test_missing_proportional_gain_is_refused() -> None:
    """kp1..kp3 are required."""
    gains = dict(GAINS)
    del gains["kp2"]
    with pytest.raises(ConfigError, match="kp2"):
        build_controller("cascade_pid", ROBOT, gains, TS)


def test_mapping_round_trip_and_the_shipped_gains() -> None:
    """config_to_mapping inverts config_from_mapping; the YAML gains load per motor."""
    data = load_yaml(resolve("controllers", "stewart_cascade_pid"))
    cls = load_scheme(data["scheme"])
    assert cls is CascadePidController
    config = cls.config_from_mapping(data["gains"], "gains", ROBOT)
    again = cls.config_from_mapping(cls.config_to_mapping(config), "gains", ROBOT)
    for key, value in cls.config_to_mapping(config).items():
        assert_allclose(np.asarray(value), np.asarray(cls.config_to_mapping(again)[key]))
    assert_allclose(config.kp1, np.full(6, 5.0))
    # the documented design: Kp3 = L wc, Ki3 = R wc at wc = 2 pi 1 kHz
    wc = 2 * np.pi * 1e3
    assert_allclose(config.kp3, 2.2e-4 * wc, rtol=1e-4)
    assert_allclose(config.ki3, 3.6 * wc, rtol=1e-4)
