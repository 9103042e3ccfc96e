"""Discrete joint PID of seed 002 eq 35 with saturation and back-calculation anti-windup."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.controllers import build_controller
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("planar2dof")
TS = 5e-4
GAINS = {"kp": 1.0e4, "ki": 2.0e5, "kd": 50.0, "k_awp": 1.0e-4, "output_limit": 40.0}


def ref(q: list[float]) -> Reference:
    return Reference(position=np.array(q), velocity=np.zeros(2), acceleration=np.zeros(2))


def test_two_updates_match_eq_35() -> None:
    """Gamma(k) = Kp e(k) + Gamma_I(k-1) + Ki Ts e(k) + Kd (e(k) - e(k-1))/Ts when unsaturated."""
    controller = build_controller("pid", ROBOT, GAINS, TS)
    e0, e1 = np.array([1e-4, -2e-4]), np.array([0.5e-4, -1e-4])
    q_d = [0.08, 0.14]
    controller.update(0.0, Measurement(position=np.array(q_d) - e0), ref(q_d))
    u = controller.update(TS, Measurement(position=np.array(q_d) - e1), ref(q_d))
    integral = 2.0e5 * TS * (e0 + e1)
    expected = 1.0e4 * e1 + integral + 50.0 * (e1 - e0) / TS
    assert_allclose(u, expected, rtol=1e-9)


def test_output_is_clipped_to_the_limits() -> None:
    """A large error gives exactly the output limit."""
    controller = build_controller("pid", ROBOT, GAINS, TS)
    u = controller.update(0.0, Measurement(position=np.array([0.07, 0.15])), ref([0.08, 0.14]))
    assert_allclose(u, [40.0, -40.0])


def test_back_calculation_bounds_the_integral_under_saturation() -> None:
    """While saturated, the anti-windup integral stays far below the plain integral."""
    plain = build_controller("pid", ROBOT, {**GAINS, "k_awp": 0.0}, TS)
    guarded = build_controller("pid", ROBOT, GAINS, TS)
    for k in range(200):
        for controller in (plain, guarded):
            controller.update(k * TS, Measurement(position=np.array([0.07, 0.15])),
                              ref([0.08, 0.14]))
    assert np.all(np.abs(guarded._integral) < 0.2 * np.abs(plain._integral))


def test_feedforward_adds_the_paper_model_at_the_reference() -> None:
    """With feedforward on and zero error the command is M(q_d) q_ddot_d + C(q_d, q_dot_d)."""
    controller = build_controller("pid", ROBOT, {**GAINS, "feedforward": True}, TS)
    q, q_dot, q_ddot = np.array([0.08, 0.14]), np.array([0.1, 0.05]), np.array([3.0, -2.0])
    u = controller.update(0.0, Measurement(position=q.copy()),
                          Reference(position=q, velocity=q_dot, acceleration=q_ddot))
    assert_allclose(u, ROBOT.inverse_dynamics(q, q_dot, q_ddot), rtol=1e-12)


def test_inverted_limits_are_refused() -> None:
    """output_lower above output_upper is a configuration error."""
    gains = {"kp": 1.0, "output_lower": [5.0, 5.0], "output_upper": [-5.0, -5.0]}
    with pytest.raises(ConfigError, match="limits inverted"):
        build_controller("pid", ROBOT, gains, TS)


def test_negative_and_non_finite_gains_are_refused() -> None:
    """Negative kd and NaN kp are refused naming the field; all-zero kp is refused."""
    with pytest.raises(ConfigError, match=r"kd: values must be >= 0"):
        build_controller("pid", ROBOT, {**GAINS, "kd": -1.0}, TS)
    with pytest.raises(ConfigError, match="kp: values must be finite"):
        build_controller("pid", ROBOT, {**GAINS, "kp": float("nan")}, TS)
    with pytest.raises(GainError, match="all zero"):
        build_controller("pid", ROBOT, {**GAINS, "kp": 0.0}, TS)


def test_gain_list_of_wrong_length_is_refused() -> None:
    """Three kp values for two actuators are refused."""
    with pytest.raises(ConfigError, match="expected 1 or 2 values, got 3"):
        build_controller("pid", ROBOT, {**GAINS, "kp": [1.0, 2.0, 3.0]}, TS)
