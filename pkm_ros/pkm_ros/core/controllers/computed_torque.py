"""PID computed-torque control of seed 001 (Cheung & Hung), eq 15-19.

    F_p = M_p(q) (q_ddot_d + K_p e + K_i int(e) dt + K_d e_dot) + C_p(q, q_dot)   (15, 17, 18)
    e = q_d - q,   Delta_c(s) = s^3 I + K_d s^2 + K_p s + K_i                       (19)
    K_p = wn^2,  K_d = 2 zeta wn,  0 <= K_i < K_d K_p                              (Routh)

q is the encoder position; q_dot is its backward difference (the stage's drives give no
velocity). The gains are checked twice: the continuous Routh bound of eq 19 and the spectral
radius of the loop as sampled at Ts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.capabilities import HasJointSpaceModel
from pkm_ros.core.config import number
from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.controllers.estimation import BackwardDifference
from pkm_ros.core.controllers.sampled_stability import pid_double_integrator_radius
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference


@dataclass(frozen=True)
class ComputedTorqueConfig:
    """Gains of the PID computed-torque law.

    Attributes:
        natural_frequency_rad_s: wn of the joint error dynamics [rad/s].
        damping_ratio: zeta [-].
        ki: Integral gain K_i [1/s^3], 0 <= K_i < K_d K_p.
    """

    natural_frequency_rad_s: float
    damping_ratio: float
    ki: float

    @property
    def kp(self) -> float:
        """K_p = wn^2 [1/s^2]."""
        return self.natural_frequency_rad_s ** 2

    @property
    def kd(self) -> float:
        """K_d = 2 zeta wn [1/s]."""
        return 2.0 * self.damping_ratio * self.natural_frequency_rad_s


class ComputedTorqueController(Controller[ComputedTorqueConfig]):
    """Joint-space PID computed torque with the robot's paper model M_p, C_p."""

    scheme = "computed_torque"
    gain_keys = ("natural_frequency_rad_s", "damping_ratio", "ki")

    def __init__(self, robot: Robot, config: ComputedTorqueConfig, period_s: float) -> None:
        if not isinstance(robot, HasJointSpaceModel):
            raise ConfigError("computed_torque needs a robot with a paper model (mass_matrix, "
                              "velocity_coupling)")
        n = robot.n_actuators
        self._velocity = BackwardDifference(n)
        self._integral = np.zeros(n)
        self._v = np.zeros(n)
        super().__init__(robot, config, period_s)
        check_stability(config, self.period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str,
                            robot: Robot) -> ComputedTorqueConfig:
        cls.check_gain_keys(data, where)
        config = ComputedTorqueConfig(
            natural_frequency_rad_s=number(data, "natural_frequency_rad_s", where, positive=True),
            damping_ratio=number(data, "damping_ratio", where, positive=True),
            ki=number(data, "ki", where, default=0.0),
        )
        if config.ki < 0.0:
            raise GainError(f"{where}.ki: must be >= 0, got {config.ki:g}")
        if config.ki >= config.kd * config.kp:
            raise GainError(
                f"{where}.ki: {config.ki:.6g} violates K_i < K_d K_p = {config.kd * config.kp:.6g}"
                " (seed 001 eq 19: the closed loop would be unstable)")
        return config

    @staticmethod
    def config_to_mapping(config: ComputedTorqueConfig) -> dict[str, Any]:
        return {
            "natural_frequency_rad_s": config.natural_frequency_rad_s,
            "damping_ratio": config.damping_ratio,
            "ki": config.ki,
        }

    def set_config(self, config: ComputedTorqueConfig) -> None:
        check_stability(config, self.period_s)
        super().set_config(config)

    def reset(self) -> None:
        super().reset()
        self._velocity.reset()
        self._integral[:] = 0.0

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """F_p [N] for time t [s] (eq 18)."""
        dt = self._step_period(t, measurement, reference)
        q = measurement.position
        q_dot = measurement.velocity if measurement.velocity is not None else \
            self._velocity.update(q, dt)
        c = self.config
        error = reference.position - q
        self._integral += dt * error
        self._v[:] = (reference.acceleration + c.kp * error + c.ki * self._integral
                      + c.kd * (reference.velocity - q_dot))
        self._u[:] = self.robot.mass_matrix(q) @ self._v + self.robot.velocity_coupling(q, q_dot)
        return self._u


def check_stability(config: ComputedTorqueConfig, period_s: float) -> None:
    """Raise GainError if the loop sampled at ``period_s`` is unstable."""
    radius = pid_double_integrator_radius(config.kp, config.ki, config.kd, period_s)
    if radius >= 1.0:
        raise GainError(
            f"computed_torque gains (wn = {config.natural_frequency_rad_s:g} rad/s, zeta = "
            f"{config.damping_ratio:g}) are unstable when sampled at {1.0 / period_s:g} Hz "
            f"(spectral radius {radius:.4f} >= 1)")


CONTROLLER = ComputedTorqueController
