"""The second-order integrator of the closed chain: its stability bound and its convergence
against a 1 us-substep run for every shipped robot."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.plant.closed_chain import (
    IntegratorConfig,
    corrector_eigenvalues,
    rk2_amplification,
)
from pkm_ros.core.robots import load_robot


def test_amplification_is_the_midpoint_polynomial() -> None:
    """|R(z)| = |1 + z + z^2/2|: 0.5 at z = -1, 1 at z = -2 (the real stability limit)."""
    assert_allclose(rk2_amplification(-1.0), 0.5, rtol=1e-15)
    assert_allclose(rk2_amplification(-2.0), 1.0, rtol=1e-15)
    assert_allclose(rk2_amplification(1j), abs(0.5 + 1j), rtol=1e-15)


def test_semi_implicit_euler_gains_are_refused_for_rk2() -> None:
    """Kp = 1e8, Kd = 500 at 100 us puts the corrector mode at |R| = 1.085: refused."""
    lam = corrector_eigenvalues(1e8, 500.0)[0]
    assert_allclose(rk2_amplification(1e-4 * lam), 1.085, atol=0.001)
    with pytest.raises(ConfigError, match="unstable for RK2"):
        IntegratorConfig(max_substep_s=1e-4, baumgarte_kp=1e8, baumgarte_kd=500.0)


def test_critically_damped_corrector_is_accepted_up_to_w_h_equal_two() -> None:
    """Kp = w^2, Kd = 2 w is stable for w h < 2 and refused at w h = 2."""
    IntegratorConfig(max_substep_s=1e-4, baumgarte_kp=1.9e4 ** 2, baumgarte_kd=3.8e4)
    with pytest.raises(ConfigError):
        IntegratorConfig(max_substep_s=1e-4, baumgarte_kp=2e4 ** 2, baumgarte_kd=4e4)


def test_unknown_integrator_key_is_refused() -> None:
    """A misspelt integrator setting is an error naming it, not a silent default."""
    with pytest.raises(ConfigError, match="max_substep"):
        IntegratorConfig.from_mapping({"max_substep": 1e-4}, "plant.integrator")


def plant_with_substep(name: str, substep_s: float):
    """The robot's plant with another max_substep_s (same Baumgarte gains: same ODE)."""
    robot = load_robot(name)
    robot.plant_section = copy.deepcopy(robot.plant_section)
    robot.plant_section["integrator"]["max_substep_s"] = substep_s
    return robot, build_plant(robot)


# robot -> (start pose, open-loop command, control period [s], steps)
CASES = {
    "planar2dof": (lambda r: r.fk(np.array([0.0795, 0.1395])),
                   lambda r, X: np.array([1.0, -0.5]), 5e-4, 100),
    "stewart": (lambda r: np.zeros(6),
                lambda r, X: np.array([2.0, -1.0, 1.5, -2.0, 1.0, 0.5]), 1e-4, 200),
    "veloce": (lambda r: r.home_pose,
               lambda r, X: r.gravity(r.ik(X)) + np.array([1.0, -0.5, 0.3, 0.8]), 1e-4, 200),
}


def open_loop_positions(name: str, substep_s: float) -> np.ndarray:
    """Exact actuator positions after the case's open-loop run at ``substep_s``."""
    start, command, period, steps = CASES[name]
    robot, plant = plant_with_substep(name, substep_s)
    X0 = start(robot)
    plant.reset(X0)
    u = command(robot, X0)
    for _ in range(steps):
        plant.step(u, period)
    return plant.truth().actuator_position


@pytest.mark.parametrize("name", sorted(CASES))
def test_error_falls_as_h_squared_for_every_robot(name: str) -> None:
    """Against a 1 us-substep run the error falls by >= 3.5x per halving of the substep at
    100, 50 and 25 us (first order would give 2x)."""
    reference = open_loop_positions(name, 1e-6)
    errors = [float(np.max(np.abs(open_loop_positions(name, h) - reference)))
              for h in (1e-4, 5e-5, 2.5e-5)]
    assert errors[0] / errors[1] >= 3.5 and errors[1] / errors[2] >= 3.5, errors


def test_planar_open_loop_response_is_within_a_tenth_of_a_count_at_default_settings() -> None:
    """(1.0, -0.5) N from rest at mid-stroke for 50 ms at 2 kHz, default substep: within
    0.02 um (0.1 count of the 0.2 um encoder) of the 1 us run."""
    robot = load_robot("planar2dof")
    default = robot.plant_section["integrator"]["max_substep_s"]
    error = np.abs(open_loop_positions("planar2dof", default)
                   - open_loop_positions("planar2dof", 1e-6))
    assert np.max(error) < 2e-8
