"""Force-source saturation, encoder quantization and integrator settings."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.actuators import ForceSource
from pkm_ros.core.plant.closed_chain import IntegratorConfig
from pkm_ros.core.plant.sensors import Encoder


def test_force_source_saturates_symmetrically() -> None:
    """Efforts beyond +-limit are clipped to the limit, others pass unchanged."""
    source = ForceSource(np.array([10.0, 5.0]))
    effort = source.substep(np.array([12.0, -3.0]), np.zeros(2), np.zeros(2), 1e-4)
    assert_allclose(effort, [10.0, -3.0])


def test_force_source_refuses_non_positive_limits() -> None:
    """A zero or negative limit is a configuration error."""
    with pytest.raises(ConfigError):
        ForceSource(np.array([0.0]))


def test_encoder_rounds_to_the_nearest_count() -> None:
    """Positions round to the nearest count: 0.29 um reads 0.2 um, 0.31 um reads 0.4 um."""
    encoder = Encoder(np.array([2e-7, 2e-7]))
    assert_allclose(encoder.read(np.array([2.9e-7, 3.1e-7])), [2e-7, 4e-7], atol=1e-15)


def test_encoder_refuses_non_positive_resolution() -> None:
    """A zero resolution is a configuration error."""
    with pytest.raises(ConfigError):
        Encoder(np.array([0.0]))


def test_unstable_baumgarte_gains_are_refused() -> None:
    """Gains whose semi-implicit Euler corrector diverges at the substep are refused."""
    with pytest.raises(ConfigError, match="Baumgarte gains unstable"):
        IntegratorConfig(max_substep_s=1e-4, baumgarte_kp=1e8, baumgarte_kd=2e4)
