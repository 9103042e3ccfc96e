"""Nonlinear PD control of seed 004 (Saied et al., VELOCE), eq 7-8:

    Gamma = K_p f(e, alpha_1, delta_1) e + K_d f(e_dot, alpha_2, delta_2) e_dot         (7)
    f(x, alpha, delta) = |x|^(alpha - 1)  if |x| > delta,   delta^(alpha - 1)  otherwise  (8)
                       = max(|x|, delta)^(alpha - 1)
    e = q_d - q,   e_dot = q_dot_d - q_dot,   Gamma_sat = clip(Gamma, lower, upper)

elementwise per joint. With alpha_1 in [0.5, 1] the position gain grows as the error shrinks
(up to K_p delta_1^(alpha_1 - 1)); with alpha_2 in [1, 1.5] the rate gain grows with the
error rate (seed 004 section 3.3, the intervals enforced here). delta > 0 keeps f finite.
e_dot as in pd.py (ErrorRate: drive velocity, else backward difference of e).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.controllers.base import gain
from pkm_ros.core.controllers.pd import (
    PD_KEYS,
    JointErrorController,
    PdConfig,
    pd_config_from_mapping,
    pd_config_to_mapping,
)
from pkm_ros.core.errors import GainError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

ALPHA1_RANGE = (0.5, 1.0)  # seed 004 section 3.3
ALPHA2_RANGE = (1.0, 1.5)  # seed 004 section 3.3


def nonlinear_gain(x: np.ndarray, alpha: np.ndarray, delta: np.ndarray,
                   out: np.ndarray | None = None) -> np.ndarray:
    """f(x, alpha, delta) of eq 8, elementwise: max(|x|, delta)^(alpha - 1)."""
    out = np.abs(x, out=out)
    np.maximum(out, delta, out=out)
    return np.power(out, alpha - 1.0, out=out)


@dataclass(frozen=True)
class NpdConfig:
    """Gains of eq 7-8, one value per actuator.

    Attributes:
        pd: K_p [N*m/rad^alpha_1], K_d [N*m*s^alpha_2/rad^alpha_2] and output limits [N*m]
            (read as pd.py reads them).
        alpha1: Exponent of the position term [-], in [0.5, 1].
        delta1: Position threshold delta_1 [rad], > 0.
        alpha2: Exponent of the rate term [-], in [1, 1.5].
        delta2: Rate threshold delta_2 [rad/s], > 0.
    """

    pd: PdConfig
    alpha1: np.ndarray
    delta1: np.ndarray
    alpha2: np.ndarray
    delta2: np.ndarray


class NpdController(JointErrorController[NpdConfig]):
    """Joint PD whose gains are the nonlinear functions of eq 8 of the error and its rate."""

    scheme = "npd"
    gain_keys = (*PD_KEYS, "alpha1", "delta1", "alpha2", "delta2")

    def __init__(self, robot: Robot, config: NpdConfig, period_s: float) -> None:
        self._f = np.zeros(robot.n_actuators)
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> NpdConfig:
        cls.check_gain_keys(data, where)
        n = robot.n_actuators
        config = NpdConfig(
            pd=pd_config_from_mapping(data, where, n),
            alpha1=gain(data, "alpha1", where, n), delta1=gain(data, "delta1", where, n),
            alpha2=gain(data, "alpha2", where, n), delta2=gain(data, "delta2", where, n))
        for key, (low, high) in (("alpha1", ALPHA1_RANGE), ("alpha2", ALPHA2_RANGE)):
            values = getattr(config, key)
            if np.any(values < low) or np.any(values > high):
                raise GainError(f"{where}.{key}: must lie in [{low:g}, {high:g}] (seed 004 "
                                f"section 3.3), got {data[key]!r}")
        for key in ("delta1", "delta2"):
            if np.any(getattr(config, key) <= 0.0):
                raise GainError(f"{where}.{key}: must be > 0 (f of eq 8 would be infinite)")
        return config

    @staticmethod
    def config_to_mapping(config: NpdConfig) -> dict[str, Any]:
        return {**pd_config_to_mapping(config.pd),
                "alpha1": config.alpha1.tolist(), "delta1": config.delta1.tolist(),
                "alpha2": config.alpha2.tolist(), "delta2": config.delta2.tolist()}

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated Gamma [N*m] for time t [s] (eq 7-8)."""
        _, _, error_dot = self._errors(t, measurement, reference)
        c = self.config
        nonlinear_gain(self._error, c.alpha1, c.delta1, out=self._f)
        np.multiply(self._f, self._error, out=self._raw)
        self._raw *= c.pd.kp
        nonlinear_gain(error_dot, c.alpha2, c.delta2, out=self._f)
        self._f *= error_dot
        self._raw += c.pd.kd * self._f
        np.clip(self._raw, c.pd.output_lower, c.pd.output_upper, out=self._u)
        return self._u


CONTROLLER = NpdController
