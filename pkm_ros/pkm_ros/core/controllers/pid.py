"""Discrete joint PID of seed 002 (ARROW), eq 35, with output limits and back-calculation
anti-windup (eq 45), optionally with the robot's inverse-dynamics feedforward (eq 46).

    e(k) = q_d(k) - q(k)
    Gamma_P(k) = K_P e(k)
    Gamma_D(k) = K_D (e(k) - e(k-1)) / Ts                                          (35)
    Gamma_I(k) = Gamma_I(k-1) + K_I Ts (e(k) + K_AWP (Gamma_sat(k-1) - Gamma(k-1)))  (45)
    Gamma(k)   = Gamma_P + Gamma_I + Gamma_D [+ Gamma_ff(q_d, q_dot_d, q_ddot_d)]    (46)
    Gamma_sat  = clip(Gamma, lower, upper)

Eq 45 as extracted reads ``- K_AWP (Gamma_sat - Gamma)``, which would drive the integral
further into saturation; back-calculation (its ref [7]) feeds the saturation excess back
with the sign used here, so the integral unwinds while the output is clipped. Without
regularisation (R_m = I): the robots using this baseline are not redundant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.capabilities import HasInverseDynamics
from pkm_ros.core.controllers.base import (
    OUTPUT_LIMIT_KEYS,
    Controller,
    limits_to_mapping,
    output_limits,
    per_joint,
)
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference


@dataclass(frozen=True)
class PidConfig:
    """Gains and limits, one value per actuator.

    Attributes:
        kp: Proportional gain [N/m or N*m/rad].
        ki: Integral gain [N/(m*s) or N*m/(rad*s)].
        kd: Derivative gain [N*s/m or N*m*s/rad].
        k_awp: Back-calculation gain [m/N or rad/(N*m)].
        output_lower: Lowest command [N or N*m] (default: unlimited).
        output_upper: Highest command [N or N*m] (default: unlimited).
        feedforward: Add the robot's paper-model inverse dynamics at the reference.
    """

    kp: np.ndarray
    ki: np.ndarray
    kd: np.ndarray
    k_awp: np.ndarray
    output_lower: np.ndarray
    output_upper: np.ndarray
    feedforward: bool = False


class PidController(Controller[PidConfig]):
    """Independent joint PID with saturation and back-calculation anti-windup."""

    scheme = "pid"
    gain_keys = ("kp", "ki", "kd", "k_awp", *OUTPUT_LIMIT_KEYS, "feedforward")

    def __init__(self, robot: Robot, config: PidConfig, period_s: float) -> None:
        n = robot.n_actuators
        self._integral = np.zeros(n)
        self._previous_error = np.zeros(n)
        self._saturation_excess = np.zeros(n)
        self._primed = False
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> PidConfig:
        cls.check_gain_keys(data, where)
        n = robot.n_actuators
        lower, upper = output_limits(data, where, n)
        feedforward = data.get("feedforward", False)
        if not isinstance(feedforward, bool):
            raise ConfigError(f"{where}.feedforward: expected true or false, got {feedforward!r}")
        if feedforward and not isinstance(robot, HasInverseDynamics):
            raise ConfigError(f"{where}.feedforward: robot '{robot.name}' has no paper model")
        config = PidConfig(
            kp=per_joint(data, "kp", where, n),
            ki=per_joint(data, "ki", where, n, default=0.0),
            kd=per_joint(data, "kd", where, n, default=0.0),
            k_awp=per_joint(data, "k_awp", where, n, default=0.0),
            output_lower=lower,
            output_upper=upper,
            feedforward=feedforward,
        )
        if np.all(config.kp == 0.0):
            raise GainError(f"{where}.kp: all zero, the loop would not hold position")
        return config

    @staticmethod
    def config_to_mapping(config: PidConfig) -> dict[str, Any]:
        return {
            "kp": config.kp.tolist(),
            "ki": config.ki.tolist(),
            "kd": config.kd.tolist(),
            "k_awp": config.k_awp.tolist(),
            **limits_to_mapping(config.output_lower, config.output_upper),
            "feedforward": config.feedforward,
        }

    def reset(self) -> None:
        super().reset()
        self._integral[:] = 0.0
        self._previous_error[:] = 0.0
        self._saturation_excess[:] = 0.0
        self._primed = False

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated command for time t [s] (eq 35, 45, 46)."""
        dt = self._step_period(t, measurement, reference)
        c = self.config
        error = reference.position - measurement.position
        self._integral += c.ki * dt * (error + c.k_awp * self._saturation_excess)
        derivative = (error - self._previous_error) / dt if self._primed else 0.0 * error
        self._primed = True
        self._previous_error[:] = error
        raw = c.kp * error + self._integral + c.kd * derivative
        if c.feedforward:
            raw = raw + self.robot.inverse_dynamics(reference.position, reference.velocity,
                                                    reference.acceleration)
        np.clip(raw, c.output_lower, c.output_upper, out=self._u)
        self._saturation_excess[:] = self._u - raw
        return self._u


CONTROLLER = PidController
