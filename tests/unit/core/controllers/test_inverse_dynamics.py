"""Seed 003 operational-space inverse dynamics (eq 1-8) on the H-4: each term by hand."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.controllers.inverse_dynamics import (
    InverseDynamicsController,
    sampled_pd_radius,
)
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("h4")
GAINS = load_yaml(resolve("controllers", "h4_inverse_dynamics"))["gains"]
TS = 1e-3
X_REF = np.array([0.02, -0.01, 0.115, 0.15, -0.1])


def controller(**changes) -> InverseDynamicsController:
    """The seed gains with ``changes``, at 1 kHz."""
    gains = {**copy.deepcopy(GAINS), **changes}
    cls = InverseDynamicsController
    return cls(ROBOT, cls.config_from_mapping(gains, "inverse_dynamics.gains", ROBOT), TS)


def reference(X: np.ndarray, X_dot: np.ndarray | None = None,
              X_ddot: np.ndarray | None = None) -> Reference:
    """The consistent joint and task reference at (X, X_dot, X_ddot)."""
    X_dot = np.zeros(5) if X_dot is None else X_dot
    X_ddot = np.zeros(5) if X_ddot is None else X_ddot
    q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
    return Reference(q, q_dot, q_ddot, X.copy(), X_dot.copy(), X_ddot.copy())


def test_friction_feed_forward_reads_the_seed_table_in_degrees() -> None:
    """At 10 deg from the offset, motor 1 gives 0.0019743 * 10 + 0.15 moving up and
    -(-0.0022429 * 10 + 0.1) moving down; a line below zero is clipped (motor 2 at +40 deg)."""
    f = controller().motion.friction
    q0 = GAINS["friction_position_offset"]
    q = np.full(4, q0 + math.radians(10.0))
    up, down = f.torque(q, np.full(4, 1.0)), f.torque(q, np.full(4, -1.0))
    assert_allclose(up[0], 0.0019743 * 10 + 0.15, rtol=1e-6)
    assert_allclose(down[0], -(-0.0022429 * 10 + 0.1), rtol=1e-6)
    assert_allclose(down[3], -(0.00112815 * 10 + 0.2), rtol=1e-6)
    far = f.torque(np.full(4, q0 + math.radians(40.0)), np.full(4, -1.0))
    assert far[1] == 0.0  # -0.00338445 * 40 + 0.1 < 0
    assert_allclose(f.torque(q, np.zeros(4))[0], 0.5 * (up[0] + down[0]), rtol=1e-12)
    assert_allclose(controller(friction_scale=1.2).motion.friction.torque(q, np.ones(4)),
                    1.2 * up, rtol=1e-12)


def test_command_is_eq_2_with_eq_7_on_the_measured_pose() -> None:
    """Measured pose off by (1, -2, 0.5) mm and 2 mrad: tau = J_m^-T (Lambda K_P (x_d - x_e)
    + mu) + tau_f at the measured pose, and the table PD 550 (alpha_d - alpha)."""
    law = controller(friction_scale=0.0)
    offset = np.array([1e-3, -2e-3, 5e-4, 2e-3, -1e-3])
    X_e = X_REF + offset
    u = law.update(0.0, Measurement(ROBOT.ik(X_e)), reference(X_REF))
    Lambda, mu, J, _, _ = ROBOT.task_model(X_e, np.zeros(5))
    a = np.array([8400.0, 8000.0, 8000.0, 7000.0]) * -offset[:4]
    assert_allclose(u[:4], np.linalg.solve(J.T, Lambda @ a + mu), rtol=1e-9, atol=1e-12)
    assert_allclose(u[4], 550.0 * 1e-3, rtol=1e-9)


def test_rate_terms_use_the_differenced_encoder_and_the_reference_rates() -> None:
    """Second sample after a move of J_m X_dot Ts: x_dot_e = X_dot, so
    a = x_ddot_d + K_D (x_dot_d - X_dot) and the table gets 4 (alpha_dot_d - alpha_dot)."""
    law = controller(friction_scale=0.0)
    X_dot = np.array([0.02, -0.01, 0.005, 0.05, 0.1])
    q0 = ROBOT.ik(X_REF)
    q1 = q0 + ROBOT.inverse_jacobian(X_REF) @ X_dot * TS
    law.update(0.0, Measurement(q0), reference(X_REF))
    X_e = ROBOT.fk(q1, X_REF)
    ref = reference(X_e, np.zeros(5), np.array([0.1, 0.2, -0.1, 1.0, 0.0]))
    u = law.update(TS, Measurement(q1), ref)
    X_dot_e = np.append(np.linalg.solve(ROBOT.h4_jacobian(X_e)[0], (q1 - q0)[:4] / TS),
                        (q1 - q0)[4] / TS)
    Lambda, mu, J, _, _ = ROBOT.task_model(X_e, X_dot_e)
    a = ref.task_acceleration[:4] - np.array([90.0, 80.0, 80.0, 80.0]) * X_dot_e[:4]
    assert_allclose(u[:4], np.linalg.solve(J.T, Lambda @ a + mu), rtol=1e-7, atol=1e-9)
    assert_allclose(u[4], -4.0 * X_dot[4], rtol=1e-7)


def test_commands_are_clipped_at_the_output_limit() -> None:
    """A 5 cm error saturates the motors at +-30 N m."""
    law = controller()
    far = ROBOT.ik(X_REF + np.array([0.05, 0, 0, 0, 0.5]))
    u = law.update(0.0, Measurement(far), reference(X_REF))
    assert np.max(np.abs(u)) == 30.0


def test_sampled_pd_radius_matches_the_continuous_roots_at_fast_sampling() -> None:
    """At Ts -> 0 the sampled poles tend to exp(s Ts) of s^2 + kd s + kp; the seed gains are
    stable at 1 kHz and a kd of 3000 1/s is not."""
    kp, kd, h = 8400.0, 90.0, 1e-6
    s = np.roots([1.0, kd, kp])
    assert_allclose(sampled_pd_radius(kp, kd, h), np.max(np.abs(np.exp(s * h))), rtol=1e-6)
    assert sampled_pd_radius(8400.0, 90.0, 1e-3) < 1.0
    assert sampled_pd_radius(8400.0, 3000.0, 1e-3) > 1.0


@pytest.mark.parametrize(("changes", "error", "message"), [
    ({"kp": [8400.0, -1.0, 8000.0, 7000.0]}, GainError, "kp: K_P entries must be > 0"),
    ({"kd": 0.0}, GainError, "kd: K_D entries must be > 0"),
    ({"kd": 3000.0}, GainError, "unstable at Ts"),
    ({"table_kp": 0.0}, GainError, "table_kp"),
    ({"friction_scale": -0.2}, GainError, "friction_scale"),
    ({"friction_velocity_band": 0.0}, ConfigError, "friction_velocity_band"),
    ({"friction_positive": [0.1, 0.2]}, ConfigError, "friction_positive")])
def test_bad_gains_are_refused_naming_the_key(changes: dict, error: type,
                                              message: str) -> None:
    """Each bad gain raises naming its key."""
    with pytest.raises(error, match=message):
        controller(**changes)


def test_config_round_trips_through_its_mapping() -> None:
    """config_to_mapping then config_from_mapping gives the same gains."""
    law = controller()
    cls = InverseDynamicsController
    again = cls.config_from_mapping(cls.config_to_mapping(law.config), "g", ROBOT)
    assert cls.config_to_mapping(again) == cls.config_to_mapping(law.config)
