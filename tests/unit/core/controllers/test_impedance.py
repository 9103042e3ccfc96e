"""Seed 003 impedance control (eq 9-11): ZOH filter, units, J^T h compensation, by hand."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.controllers.impedance import ImpedanceController, zoh_impedance_step
from pkm_ros.core.errors import GainError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("h4")
GAINS = load_yaml(resolve("controllers", "h4_impedance"))["gains"]
TS = 1e-3
X_REF = np.array([0.01, 0.005, 0.118, 0.1, -0.05])


def controller(**changes) -> ImpedanceController:
    """The seed gains with ``changes``, at 1 kHz."""
    gains = {**copy.deepcopy(GAINS), **changes}
    cls = ImpedanceController
    return cls(ROBOT, cls.config_from_mapping(gains, "impedance.gains", ROBOT), TS)


def at_rest(wrench: np.ndarray) -> tuple[Measurement, Reference]:
    """Measurement exactly at the reference pose, at rest, with a table-sensor wrench."""
    q = ROBOT.ik(X_REF)
    zero = np.zeros(5)
    return (Measurement(q, wrench=np.asarray(wrench, dtype=float)),
            Reference(q, zero, zero, X_REF.copy(), zero.copy(), zero.copy()))


def test_gains_are_read_in_the_seeds_units() -> None:
    """P_K = 6.4, 8, 15.42 N/mm -> N/m and 37000 N mm/rad -> 37 N m/rad; D_K likewise."""
    c = controller().config
    assert_allclose(c.stiffness, [6400.0, 8000.0, 15420.0, 37.0], rtol=1e-12)
    assert_allclose(c.damping, [700.0, 3600.0, 12000.0, 9.0], rtol=1e-12)


def test_zoh_step_is_the_exact_solution_with_the_force_held() -> None:
    """One axis, m = 1.5 kg, d = 12000 N s/m, k = 15420 N/m, h = 80 N held: (Phi, Gamma)
    reproduce a tight ODE solve over Ts from a non-zero state (rtol 1e-9)."""
    m, d, k, h = 1.5, 12000.0, 15420.0, 80.0
    Phi, Gamma = zoh_impedance_step(np.array([[m]]), np.array([d]), np.array([k]), TS)
    s0 = np.array([2e-3, -0.01])
    exact = solve_ivp(lambda _, s: [s[1], (h - d * s[1] - k * s[0]) / m], (0.0, TS), s0,
                      method="Radau", rtol=1e-12, atol=1e-15).y[:, -1]
    assert_allclose(Phi @ s0 + Gamma @ [h], exact, rtol=1e-9, atol=1e-14)


def test_zoh_filter_is_stable_where_forward_euler_diverges() -> None:
    """D/M = 8000 1/s: the ZOH step's spectral radius is < 1 and its fixed point is P^-1 h;
    forward Euler at 1 kHz has an eigenvalue of modulus 1 - Ts D/M = -7."""
    M = np.diag([1.5, 1.5, 1.5, 1e-3])
    P, D = np.array([6400.0, 8000.0, 15420.0, 37.0]), np.array([700.0, 3600.0, 12000.0, 9.0])
    Phi, Gamma = zoh_impedance_step(M, D, P, TS)
    assert np.max(np.abs(np.linalg.eigvals(Phi))) < 1.0
    h = np.array([50.0, 30.0, 140.0, 0.01])
    fixed = np.linalg.solve(np.eye(8) - Phi, Gamma @ h)
    assert_allclose(fixed[:4], h / P, rtol=1e-9)
    assert_allclose(fixed[4:], 0.0, atol=1e-12)
    assert abs(1.0 - TS * 12000.0 / 1.5) > 1.0


def test_wrench_compensation_is_in_the_inner_loop() -> None:
    """From rest at the reference with a zero filter state, M_d = Lambda makes the filter's
    Lambda Delta_p_ddot = h cancel the -h compensation exactly: the torques do not depend on h.
    Without the compensation they change by J_m^-T h (the motion loop would yield)."""
    wrench = np.array([12.0, -6.0, 60.0, 0.3, -0.2, 0.1])
    h = ROBOT.task_force(wrench, X_REF)
    J = ROBOT.h4_jacobian(X_REF)[0]
    for compensate, expected in ((True, np.zeros(4)), (False, np.linalg.solve(J.T, h))):
        pushed = controller(compensate_wrench=compensate).update(0.0, *at_rest(wrench))[:4]
        free = controller(compensate_wrench=compensate).update(0.0, *at_rest(np.zeros(6)))[:4]
        assert_allclose(pushed - free, expected, rtol=1e-9, atol=1e-11)


def test_filter_state_after_one_step_is_gamma_h_and_moves_the_target() -> None:
    """After one sample the deviation is Gamma h (internal state), and the next command
    targets x_d + Delta p: the K_P term acts on Delta p."""
    wrench = np.array([0.0, 0.0, 100.0, 0.0, 0.0, 0.0])
    law = controller(friction_scale=0.0)
    measurement, reference = at_rest(wrench)
    law.update(0.0, measurement, reference)
    h = ROBOT.task_force(wrench, X_REF)
    M = ROBOT.task_model(X_REF, np.zeros(5))[0]
    Gamma = zoh_impedance_step(M, law.config.damping, law.config.stiffness, TS)[1]
    s1 = Gamma @ h
    assert_allclose(law.internal_state()[:4], s1[:4], rtol=1e-12)
    assert_allclose(law.internal_state()[4:], h, rtol=1e-12)
    assert s1[2] > 0.0  # pushed up by the surface, the compliant frame lifts


def test_quasi_static_deviation_tends_to_h_over_p_k() -> None:
    """Iterating the sampled filter with a constant h for 5 D/P of the slowest axis brings
    Delta p within 1 % of P_K^-1 h (the steady ratio the experiment measures)."""
    law = controller()
    M = ROBOT.task_model(X_REF, np.zeros(5))[0]
    Phi, Gamma = zoh_impedance_step(M, law.config.damping, law.config.stiffness, TS)
    h = np.array([50.0, 30.0, 140.0, 0.0])
    s = np.zeros(8)
    for _ in range(round(5 * 12.0 / 15.42 / TS)):
        s = Phi @ s + Gamma @ h
    assert_allclose(s[:3] * law.config.stiffness[:3], h[:3], rtol=1e-2)


@pytest.mark.parametrize(("changes", "message"), [
    ({"stiffness": [6.4, 0.0, 15.42, 37000.0]}, "stiffness: P_K entries must be > 0"),
    ({"damping": -1.0}, "damping: D_K entries must be > 0"),
    ({"kp": [0.0, 8000.0, 8000.0, 7000.0]}, "kp: K_P entries must be > 0")])
def test_non_positive_impedance_gains_are_refused(changes: dict, message: str) -> None:
    """Stiffness, damping and inner-loop gains must be > 0, naming the key."""
    with pytest.raises(GainError, match=message):
        controller(**changes)


def test_missing_wrench_is_an_input_error() -> None:
    """The scheme needs the force/torque sensor's reading."""
    measurement, reference = at_rest(np.zeros(6))
    measurement.wrench = None
    with pytest.raises(ControllerInputError, match="force/torque sensor 0"):
        controller().update(0.0, measurement, reference)


def test_config_round_trips_in_the_seeds_units() -> None:
    """config_to_mapping gives the seed's numbers back and reads them to the same config."""
    cls = ImpedanceController
    mapping = cls.config_to_mapping(controller().config)
    assert_allclose(mapping["stiffness"], [6.4, 8.0, 15.42, 37000.0], rtol=1e-12)
    assert cls.config_to_mapping(cls.config_from_mapping(mapping, "g", ROBOT)) == mapping
