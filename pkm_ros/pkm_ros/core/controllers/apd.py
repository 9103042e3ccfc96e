"""Augmented PD (PD+) control of seed 004 (Saied et al., VELOCE), eq 9:

    Gamma = M(q) q_ddot_d + C(q, q_dot) q_dot_d + G(q) + Gamma_Fload + K_p e + K_d e_dot   (9)
    e = q_d - q,   e_dot = q_dot_d - q_dot,   Gamma_sat = clip(Gamma, lower, upper)

M, C, G, Gamma_Fload are the robot's paper model (eq 3) evaluated at the measured state (the
robot's ``passivity_torque(q, q_dot, q_dot_d, q_ddot_d)``), with
the controller's parameter vector Phi_model = [MTP, MUTP, Ms, Ia, ma_ra, m_load] (eq 4):
by default the robot's nominal paper parameters (for VELOCE: the split-mass lumping of the
robot YAML's bodies, with m_load = 0, the seed's nominal scenario). The plant differs from
this model by the forearm inertia (uniform bars instead of the split point masses) and by
any payload it carries. The pose for M, C, G comes from FK of the encoder angles, started
from the reference pose; q_dot and e_dot as in pd.py (ErrorRate: drive velocity, else
backward differences of q and e).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.capabilities import HasPassivityTorque
from pkm_ros.core.controllers.pd import (
    PD_KEYS,
    JointErrorController,
    PdConfig,
    pd_config_from_mapping,
    pd_config_to_mapping,
)
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference


def parameter_vector(data: dict[str, Any], key: str, where: str, robot: Robot) -> np.ndarray:
    """Phi (eq 4) from ``data[key]`` (a list in the robot's order), default the robot's nominal.

    Raises:
        ConfigError: The robot has no paper parameters, or the list is malformed, non-finite
            or negative (names ``where.key``).
    """
    nominal = getattr(robot, "paper_parameters", None)
    if nominal is None:
        raise ConfigError(f"{where}.{key}: robot '{robot.name}' has no paper parameters (eq 4)")
    default = nominal.vector()
    if key not in data:
        return default.copy()
    raw = data[key]
    try:
        values = np.array([float(v) for v in raw], dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}.{key}: expected a list of {default.size} numbers, "
                          f"got {raw!r}") from None
    if values.size != default.size:
        raise ConfigError(f"{where}.{key}: expected {default.size} values, got {values.size}")
    if not np.all(np.isfinite(values)) or np.any(values < 0.0):
        raise ConfigError(f"{where}.{key}: values must be finite and >= 0, got {raw!r}")
    return values


@dataclass(frozen=True)
class ApdConfig:
    """Gains of eq 9 and the controller's model parameters.

    Attributes:
        pd: K_p [N*m/rad], K_d [N*m*s/rad] and output limits [N*m].
        model_phi: Phi_model = [MTP kg, MUTP kg, Ms kg, Ia kg*m^2, ma_ra kg*m, m_load kg].
    """

    pd: PdConfig
    model_phi: np.ndarray


class ApdController(JointErrorController[ApdConfig]):
    """PD+ with the robot's paper model at the measured state (eq 9)."""

    scheme = "apd"
    gain_keys = (*PD_KEYS, "model_phi")
    uses_task_reference = True  # FK guess / task-space regressor from the task reference

    def __init__(self, robot: Robot, config: ApdConfig, period_s: float) -> None:
        if not isinstance(robot, HasPassivityTorque):
            raise ConfigError(f"apd needs a robot with a paper model (passivity_torque), "
                              f"'{robot.name}' has none")
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> ApdConfig:
        cls.check_gain_keys(data, where)
        return ApdConfig(pd=pd_config_from_mapping(data, where, robot.n_actuators),
                         model_phi=parameter_vector(data, "model_phi", where, robot))

    @staticmethod
    def config_to_mapping(config: ApdConfig) -> dict[str, Any]:
        return {**pd_config_to_mapping(config.pd), "model_phi": config.model_phi.tolist()}

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated Gamma [N*m] for time t [s] (eq 9)."""
        _, q_dot, error_dot = self._errors(t, measurement, reference)
        q = measurement.position
        c = self.config
        guess = (reference.task_position
                 if reference.task_position.size == len(self.robot.task_names) else None)
        model = self.robot.passivity_torque(q, q_dot, reference.velocity,
                                            reference.acceleration, guess, c.model_phi)
        np.multiply(c.pd.kp, self._error, out=self._raw)
        self._raw += c.pd.kd * error_dot
        self._raw += model
        np.clip(self._raw, c.pd.output_lower, c.pd.output_upper, out=self._u)
        return self._u


CONTROLLER = ApdController
