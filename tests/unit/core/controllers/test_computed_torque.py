"""PID computed torque of seed 001 eq 15-19."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.controllers.sampled_stability import pid_double_integrator_radius
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("planar2dof")
GAINS = {"natural_frequency_rad_s": 100.0, "damping_ratio": 0.8, "ki": 2.0e5}
TS = 5e-4


def reference(q: np.ndarray, q_dot: np.ndarray, q_ddot: np.ndarray) -> Reference:
    return Reference(position=q, velocity=q_dot, acceleration=q_ddot)


def test_two_updates_match_a_hand_calculation() -> None:
    """Second update: F = M(q)(qdd_d + Kp e + Ki sum(e) Ts + Kd (qd_d - dq/Ts)) + C(q, dq/Ts)."""
    controller = build_controller("computed_torque", ROBOT, GAINS, TS)
    q0, q1 = np.array([0.0795, 0.1395]), np.array([0.07951, 0.13949])
    q_d, q_dot_d = np.array([0.0796, 0.1394]), np.array([0.1, -0.05])
    q_ddot_d = np.array([2.0, 1.0])
    controller.update(0.0, Measurement(position=q0), reference(q_d, q_dot_d, q_ddot_d))
    u = controller.update(TS, Measurement(position=q1), reference(q_d, q_dot_d, q_ddot_d))
    kp, kd, ki = 100.0 ** 2, 2 * 0.8 * 100.0, 2.0e5
    q_dot = (q1 - q0) / TS
    integral = TS * ((q_d - q0) + (q_d - q1))
    v = q_ddot_d + kp * (q_d - q1) + ki * integral + kd * (q_dot_d - q_dot)
    expected = ROBOT.mass_matrix(q1) @ v + ROBOT.velocity_coupling(q1, q_dot)
    assert_allclose(u, expected, rtol=1e-12)


def test_integral_gain_at_the_routh_bound_is_refused() -> None:
    """Ki >= Kd Kp (unstable eq 19) is refused with the bound in the message."""
    with pytest.raises(GainError, match="K_i < K_d K_p"):
        build_controller("computed_torque", ROBOT, {**GAINS, "ki": 1.6e6}, TS)


def test_negative_gains_are_refused() -> None:
    """A negative natural frequency or integral gain is refused."""
    with pytest.raises(ConfigError, match="natural_frequency_rad_s"):
        build_controller("computed_torque", ROBOT, {**GAINS, "natural_frequency_rad_s": -5.0}, TS)
    with pytest.raises(GainError, match="ki"):
        build_controller("computed_torque", ROBOT, {**GAINS, "ki": -1.0}, TS)


def test_gains_unstable_at_the_sample_rate_are_refused() -> None:
    """wn = 3000 rad/s is Routh-stable but unstable when sampled at 2 kHz."""
    with pytest.raises(GainError, match="unstable when sampled at 2000 Hz"):
        build_controller("computed_torque", ROBOT,
                         {"natural_frequency_rad_s": 3000.0, "damping_ratio": 1.0, "ki": 0.0}, TS)


def test_sampled_radius_matches_a_simulation_of_the_discrete_loop() -> None:
    """The spectral radius predicts the decay rate of a simulated sampled PID loop."""
    kp, ki, kd = 1.4e5, 4.0e6, 750.0
    q, q_dot, q_prev, integral = 1.0, 0.0, 1.0, 0.0
    history = []
    for _ in range(4000):
        velocity = (q - q_prev) / TS
        integral += TS * -q
        u = -(kp * q + kd * velocity - ki * integral)
        q_prev = q
        q, q_dot = q + TS * q_dot + 0.5 * TS * TS * u, q_dot + TS * u
        history.append(abs(q) + abs(q_dot) * TS)
    measured_rate = (history[-1] / history[-1001]) ** (1 / 1000)
    assert_allclose(measured_rate, pid_double_integrator_radius(kp, ki, kd, TS), rtol=2e-3)


def test_nan_measurement_is_an_input_error() -> None:
    """A NaN encoder position raises ControllerInputError rather than a NaN force."""
    controller = build_controller("computed_torque", ROBOT, GAINS, TS)
    with pytest.raises(ControllerInputError, match="NaN"):
        controller.update(0.0, Measurement(position=np.array([np.nan, 0.14])),
                          reference(np.zeros(2), np.zeros(2), np.zeros(2)))


def test_time_must_increase() -> None:
    """A second update at the same time (dt = 0) raises ControllerInputError."""
    controller = build_controller("computed_torque", ROBOT, GAINS, TS)
    ref = reference(np.array([0.0795, 0.1395]), np.zeros(2), np.zeros(2))
    controller.update(0.0, Measurement(position=np.array([0.0795, 0.1395])), ref)
    with pytest.raises(ControllerInputError, match="time must increase"):
        controller.update(0.0, Measurement(position=np.array([0.0795, 0.1395])), ref)


def test_unknown_scheme_is_a_config_error() -> None:
    """An unknown scheme name is refused with a one-line message."""
    with pytest.raises(ConfigError, match="unknown control scheme 'nope'"):
        build_controller("nope", ROBOT, GAINS, TS)
