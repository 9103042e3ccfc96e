"""The second-order integrator of the closed chain: its stability bound and its convergence
against a 1 us-substep run for every shipped robot."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.closed_chain import (
    IntegratorConfig,
    corrector_eigenvalues,
    rk2_amplification,
)
from pkm_ros.core.plant.convergence import CASES, errors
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


@pytest.mark.parametrize("name", sorted(CASES))
def test_error_falls_as_h_squared_for_every_robot(name: str) -> None:
    """Against a 1 us-substep run the error falls by >= 3.5x per halving of the substep at
    100, 50 and 25 us (first order would give 2x)."""
    e = errors(name, (1e-4, 5e-5, 2.5e-5))
    assert e[0] / e[1] >= 3.5 and e[1] / e[2] >= 3.5, e


def test_planar_open_loop_response_is_within_a_tenth_of_a_count_at_default_settings() -> None:
    """(1.0, -0.5) N from rest at mid-stroke for 50 ms at 2 kHz, default substep: within
    0.02 um (0.1 count of the 0.2 um encoder) of the 1 us run."""
    default = load_robot("planar2dof").plant_section["integrator"]["max_substep_s"]
    assert errors("planar2dof", (default,))[0] < 2e-8
