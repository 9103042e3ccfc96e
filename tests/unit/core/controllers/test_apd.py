"""Augmented PD (PD+) of seed 004 eq 9 with the VELOCE paper model."""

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
GAINS = {"kp": 4000.0, "kd": 6.0}
X_D = np.array([0.04, -0.03, -0.69, 0.2])
X_DOT_D = np.array([0.3, 0.2, -0.1, 1.0])
X_DDOT_D = np.array([4.0, -3.0, 2.0, 20.0])


def reference(t: float = 0.0) -> Reference:
    """Joint reference of the task path X_D + t X_DOT_D + t^2/2 X_DDOT_D, with its task fields."""
    X = X_D + t * X_DOT_D + 0.5 * t * t * X_DDOT_D
    X_dot = X_DOT_D + t * X_DDOT_D
    q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_DDOT_D)
    return Reference(position=q, velocity=q_dot, acceleration=q_ddot, task_position=X,
                     task_velocity=X_dot, task_acceleration=X_DDOT_D.copy())


def test_zero_error_gives_the_inverse_dynamics_of_the_reference() -> None:
    """With q = q_d and the drive's q_dot = q_dot_d, Gamma = M q_ddot_d + C q_dot_d + G."""
    controller = build_controller("apd", ROBOT, GAINS, TS)
    ref = reference()
    u = controller.update(0.0, Measurement(position=ref.position.copy(),
                                           velocity=ref.velocity.copy()), ref)
    assert_allclose(u, ROBOT.inverse_dynamics(ref.position, ref.velocity, ref.acceleration),
                    rtol=1e-12)


def test_second_update_matches_eq_9_with_matrices_at_the_measured_state() -> None:
    """Gamma = M(q) q_ddot_d + C(q, q_dot) q_dot_d + G(q) + Kp e + Kd e_dot, differenced rates."""
    controller = build_controller("apd", ROBOT, GAINS, TS)
    r0, r1 = reference(0.0), reference(TS)
    q0 = r0.position - np.array([2e-4, -1e-4, 5e-5, 3e-5])
    q1 = q0 + TS * r0.velocity + np.array([1e-6, 0.0, -2e-6, 1e-6])
    controller.update(0.0, Measurement(position=q0), r0)
    u = controller.update(TS, Measurement(position=q1), r1)
    q_dot = (q1 - q0) / TS
    e0, e1 = r0.position - q0, r1.position - q1
    expected = (ROBOT.mass_matrix(q1) @ r1.acceleration
                + ROBOT.coriolis_matrix(q1, q_dot) @ r1.velocity + ROBOT.gravity(q1)
                + 4000.0 * e1 + 6.0 * (e1 - e0) / TS)
    assert_allclose(u, expected, rtol=1e-10, atol=1e-10)


def test_model_parameters_can_be_overridden() -> None:
    """model_phi with m_load = 1 kg adds the payload term J_m^-T m_load (a + g e_z)."""
    phi = ROBOT.paper_parameters.vector()
    phi[5] = 1.0
    controller = build_controller("apd", ROBOT, {**GAINS, "model_phi": phi.tolist()}, TS)
    ref = reference()
    u = controller.update(0.0, Measurement(position=ref.position.copy(),
                                           velocity=ref.velocity.copy()), ref)
    assert_allclose(u, ROBOT.inverse_dynamics(ref.position, ref.velocity, ref.acceleration,
                                              phi=phi), rtol=1e-12)
    assert not np.allclose(u, ROBOT.inverse_dynamics(ref.position, ref.velocity,
                                                     ref.acceleration), rtol=1e-3)


def test_bad_model_parameters_and_gains_are_refused() -> None:
    """Five model values, a negative mass, a negative gain or inverted limits are refused."""
    with pytest.raises(ConfigError, match=r"model_phi: expected 6 values"):
        build_controller("apd", ROBOT, {**GAINS, "model_phi": [0.6, 0.25, 0.6, 0.03, 0.05]}, TS)
    with pytest.raises(ConfigError, match=r"model_phi: values must be finite and >= 0"):
        build_controller("apd", ROBOT, {**GAINS, "model_phi": [0.6, -0.25, 0.6, 0.03, 0.05, 0]},
                         TS)
    with pytest.raises(GainError, match=r"kd: gains must be >= 0"):
        build_controller("apd", ROBOT, {**GAINS, "kd": -6.0}, TS)
    with pytest.raises(ConfigError, match="limits inverted"):
        build_controller("apd", ROBOT, {**GAINS, "output_lower": 1.0, "output_upper": -1.0}, TS)


def test_robot_without_a_paper_model_is_refused() -> None:
    """APD on the planar stage (no eq 4 parameters) is a configuration error."""
    with pytest.raises(ConfigError, match="no paper parameters"):
        build_controller("apd", load_robot("planar2dof"), {"kp": 1.0, "kd": 0.0}, 5e-4)


def test_nan_measurement_is_refused() -> None:
    """A NaN encoder angle raises ControllerInputError before any model evaluation."""
    controller = build_controller("apd", ROBOT, GAINS, TS)
    with pytest.raises(ControllerInputError, match="NaN"):
        controller.update(0.0, Measurement(position=np.array([0.1, np.nan, 0.2, 0.1])),
                          reference())


def test_config_round_trips_through_its_mapping() -> None:
    """config_to_mapping then config_from_mapping gives the same gains and model."""
    cls = type(build_controller("apd", ROBOT, GAINS, TS))
    config = cls.config_from_mapping({**GAINS, "output_limit": 127.0}, "apd", ROBOT)
    again = cls.config_from_mapping(cls.config_to_mapping(config), "apd", ROBOT)
    assert_allclose(again.model_phi, config.model_phi)
    assert_allclose(again.pd.kp, config.pd.kp)
    assert_allclose(again.pd.output_upper, config.pd.output_upper)
