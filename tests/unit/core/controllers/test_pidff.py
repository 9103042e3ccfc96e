"""PIDFF of seed 002 (eq 35-46) and its unregularised twin pid_noreg, on ARROW."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.controllers.pid import PidConfig, PidController
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.arrow import MODULE_NAMES, TURNTABLE_NAMES
from pkm_ros.core.robots.subset import RobotSubset
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("arrow")
TS = 2e-4  # [s] seed 002's 5 kHz
X_D = ROBOT.home_pose + np.array([0.05, -0.04, 0.03, 0.2, 0.1])
V_D = np.array([0.01, -0.005, 0.002, 0.05, 0.02])
A_D = np.array([0.1, 0.05, -0.08, 0.3, 0.2])


def gains(name: str) -> dict:
    """The gains mapping of config/controllers/<name>.yaml."""
    return load_yaml(resolve("controllers", name))["gains"]


def module(scheme: str = "pidff", **changes: object):
    """A controller of ``scheme`` on the six sliders (a RobotSubset) with Table 2 gains."""
    return build_controller(scheme, RobotSubset(ROBOT, MODULE_NAMES),
                            {**gains("arrow_pidff_module"), **changes}, TS)


def reference(indices: slice) -> Reference:
    """The joint reference of the actuators ``indices`` at (X_D, V_D, A_D), task part whole."""
    q, q_dot, q_ddot = ROBOT.joint_reference(X_D, V_D, A_D)
    return Reference(q[indices], q_dot[indices], q_ddot[indices], X_D, V_D, A_D)


def projector(rows: slice, columns: slice) -> np.ndarray:
    """R_m = J J^+ of the J_m block, by numpy's pseudo-inverse (independent of the QR)."""
    J = ROBOT.inverse_jacobian(X_D)[rows, columns]
    return J @ np.linalg.pinv(J)


R_MODULE = projector(slice(0, 6), slice(0, 4))
R_TABLE = projector(slice(6, 8), slice(4, 5))
ERROR = np.array([3e-6, -2e-6, 1e-6, 4e-6, -5e-6, 2e-6])  # [m] reference - measurement


def test_projector_properties() -> None:
    """R_m is symmetric, idempotent, of rank 4 (module) / 1 (turntable, 0.5 [[1, -1], [-1, 1]])
    and annihilates the null space of J_m^T."""
    for R, rank in ((R_MODULE, 4), (R_TABLE, 1)):
        assert_allclose(R, R.T, atol=1e-15)
        assert_allclose(R @ R, R, atol=1e-14)
        assert np.linalg.matrix_rank(R, 1e-9) == rank
    assert_allclose(R_TABLE, 0.5 * np.array([[1.0, -1.0], [-1.0, 1.0]]), atol=1e-15)
    J = ROBOT.inverse_jacobian(X_D)[:6, :4]
    null = np.linalg.svd(J.T)[2][4:]
    assert_allclose(R_MODULE @ null.T, 0.0, atol=1e-14)


def test_first_step_terms_against_a_hand_calculation() -> None:
    """Step 0: Gamma = R (K_P e + K_I Ts R e) + Gamma_ff (no derivative yet, no excess), with
    Gamma_ff = eq 22 of the module at the desired motion."""
    c = module()
    ref = reference(slice(0, 6))
    u = c.update(0.0, Measurement(ref.position - ERROR), ref).copy()
    kp, ki = 5860796.8, 20425584.8
    integral = R_MODULE @ (ki * TS * (R_MODULE @ ERROR))
    ff = ROBOT.inverse_dynamics_task(X_D, V_D, A_D)[:6]
    assert_allclose(u, R_MODULE @ (kp * ERROR + integral) + ff, rtol=1e-12, atol=1e-8)


def test_second_step_adds_the_derivative_and_accumulates_the_integral() -> None:
    """Step 1 with a new error: I_1 = R (I_0 + K_I Ts R e_1), D = K_D (e_1 - e_0) / Ts."""
    c = module()
    ref = reference(slice(0, 6))
    e0, e1 = ERROR, 1.5 * ERROR[::-1]
    c.update(0.0, Measurement(ref.position - e0), ref)
    u = c.update(TS, Measurement(ref.position - e1), ref).copy()
    kp, ki, kd = 5860796.8, 20425584.8, 8070.24
    i0 = R_MODULE @ (ki * TS * R_MODULE @ e0)
    i1 = R_MODULE @ (i0 + ki * TS * R_MODULE @ e1)
    ff = ROBOT.inverse_dynamics_task(X_D, V_D, A_D)[:6]
    # atol: the QR and pinv projectors differ by rounding (1e-16 of 300 N terms)
    assert_allclose(u, R_MODULE @ (kp * e1 + i1 + kd * (e1 - e0) / TS) + ff, rtol=1e-12,
                    atol=1e-8)
    assert_allclose(c.internal_state()[0], 0.0, atol=1e-9)  # integral null part
    assert c.internal_state()[1] == pytest.approx(np.linalg.norm(i1), rel=1e-12)


def test_a_null_space_error_produces_no_force_when_regularised() -> None:
    """An error in the null space of J_m^T moves neither the command nor the integral of pidff,
    while pid_noreg answers it with K_P e and integrates it."""
    J = ROBOT.inverse_jacobian(X_D)[:6, :4]
    null = np.linalg.svd(J.T)[2][4] * 1e-4  # [m]
    ref = reference(slice(0, 6))
    ff = ROBOT.inverse_dynamics_task(X_D, V_D, A_D)[:6]
    reg, noreg = module("pidff"), module("pid_noreg")
    for k in range(3):
        u_reg = reg.update(k * TS, Measurement(ref.position - null), ref)
        u_noreg = noreg.update(k * TS, Measurement(ref.position - null), ref)
    assert_allclose(u_reg, ff, atol=1e-8)
    expected_integral = 3 * 20425584.8 * TS * null
    assert_allclose(u_noreg - ff, 5860796.8 * null + expected_integral, rtol=1e-9)
    assert noreg.internal_state()[0] == pytest.approx(np.linalg.norm(expected_integral),
                                                      rel=1e-9)


def test_anti_windup_unwinds_by_the_excess_with_table_2_gains() -> None:
    """Saturated at 2500 N, the next integral step is R (K_I Ts (R e + K_AWP (G_sat - G))):
    the corrected eq 45 sign unwinds it, by K_I Ts K_AWP = 6.78 times the excess with Table 2
    (an overshoot past the limit, see pidff.py)."""
    c = module(feedforward=False)
    ref = reference(slice(0, 6))
    big = 2e-3 * np.ones(6)  # [m]: every slider by the same amount, i.e. pure x, in C(J_m)
    u0 = c.update(0.0, Measurement(ref.position - big), ref).copy()
    ki, k_awp = 20425584.8, 0.00166
    i0 = R_MODULE @ (ki * TS * R_MODULE @ big)
    raw0 = R_MODULE @ (5860796.8 * big) + i0
    assert_allclose(u0, 2500.0, atol=0.0)  # saturated
    excess = u0 - raw0  # < 0
    c.update(TS, Measurement(ref.position - big), ref)
    i1 = R_MODULE @ (i0 + ki * TS * (R_MODULE @ big + k_awp * excess))
    assert c.internal_state()[1] == pytest.approx(np.linalg.norm(i1), rel=1e-12)
    assert_allclose(i1 - i0 - ki * TS * big, ki * TS * k_awp * R_MODULE @ excess, rtol=1e-9)
    assert ki * TS * k_awp == pytest.approx(6.78, abs=0.01)
    assert np.all(i1 < i0)  # unwinding: the integral falls while the command is clipped high


def test_pid_noreg_is_our_pid_with_the_feedforward() -> None:
    """pid_noreg's command equals PidController (eq 35, 45) plus Gamma_ff, step by step,
    through saturation."""
    g = gains("arrow_pidff_module")
    noreg = module("pid_noreg")
    n = 6
    pid = PidController(RobotSubset(ROBOT, MODULE_NAMES), PidConfig(
        kp=np.full(n, g["kp"]), ki=np.full(n, g["ki"]), kd=np.full(n, g["kd"]),
        k_awp=np.full(n, g["k_awp"]), output_lower=np.full(n, -np.inf),
        output_upper=np.full(n, np.inf)), TS)
    ref = reference(slice(0, 6))
    ff = ROBOT.inverse_dynamics_task(X_D, V_D, A_D)[:6]
    rng = np.random.default_rng(0)
    excess = np.zeros(n)
    for k in range(20):
        error = rng.normal(0.0, 2e-4, n)
        u = noreg.update(k * TS, Measurement(ref.position - error), ref)
        # our pid with the same back-calculation fed the excess of the whole command
        pid._saturation_excess[:] = excess
        raw = pid.update(k * TS, Measurement(ref.position - error), ref) + ff
        expected = np.clip(raw, -2500.0, 2500.0)
        excess = expected - raw
        assert_allclose(u, expected, rtol=1e-12, atol=1e-8)


def test_turntable_controller_regularises_with_J_T_and_feeds_I_T_over_two() -> None:
    """On (qT1, qT2): an equal offset on both motors (null space of J_T^T) produces no torque,
    and the feedforward is (I_T/2, -I_T/2) theta_x_ddot_d (eq 24, 46 with the corrected typo)."""
    c = build_controller("pidff", RobotSubset(ROBOT, TURNTABLE_NAMES),
                         gains("arrow_pidff_turntable"), TS)
    ref = reference(slice(6, 8))
    u = c.update(0.0, Measurement(ref.position - np.array([1e-3, 1e-3])), ref)
    assert_allclose(u, [0.5 * 1.204 * A_D[4], -0.5 * 1.204 * A_D[4]], rtol=1e-12)
    c.reset()
    u = c.update(0.0, Measurement(ref.position - np.array([1e-3, -1e-3])), ref)
    hand = 5550.0 * 1e-3 + 7400.0 * TS * 1e-3 + 0.5 * 1.204 * A_D[4]
    assert_allclose(u, [hand, -hand], rtol=1e-12)


def test_one_controller_on_all_eight_regularises_the_two_groups_apart() -> None:
    """On the whole robot, pidff's R_m is block diagonal: module and turntable as above."""
    g = {key: [gains("arrow_pidff_module")[key]] * 6 + [gains("arrow_pidff_turntable")[key]] * 2
         for key in ("kp", "ki", "kd", "k_awp", "output_limit")}
    whole = build_controller("pidff", ROBOT, g, TS)
    assert [grp.name for grp in whole.groups] == ["module", "turntable"]
    ref = reference(slice(0, 8))
    error = np.r_[ERROR, 1e-3, 1e-3]
    u = whole.update(0.0, Measurement(ref.position - error), ref)
    part = module().update(0.0, Measurement(ref.position[:6] - ERROR), reference(slice(0, 6)))
    assert_allclose(u[:6], part, rtol=1e-12)
    assert_allclose(u[6:], [0.5 * 1.204 * A_D[4], -0.5 * 1.204 * A_D[4]], rtol=1e-12)


def test_refusals() -> None:
    """Part of a redundancy group, a zero K_P, an unknown gain, a missing task reference and
    a non-increasing time are refused with the field or the cause named."""
    with pytest.raises(ConfigError, match="holds q1, q2, q3 of group 'module'"):
        build_controller("pidff", RobotSubset(ROBOT, ("q1", "q2", "q3")),
                         gains("arrow_pidff_module"), TS)
    with pytest.raises(GainError, match="kp"):
        module(kp=0.0)
    with pytest.raises(ConfigError, match="unknown key 'ko' \\(did you mean 'kp'\\?\\)"):
        module(ko=1.0)
    c = module()
    ref = reference(slice(0, 6))
    with pytest.raises(ControllerInputError, match="task reference"):
        c.update(0.0, Measurement(ref.position), Reference(ref.position, ref.velocity,
                                                           ref.acceleration))
    c.update(0.0, Measurement(ref.position), ref)  # the refused call consumed no time
    with pytest.raises(ControllerInputError, match="time must increase"):
        c.update(0.0, Measurement(ref.position), ref)
