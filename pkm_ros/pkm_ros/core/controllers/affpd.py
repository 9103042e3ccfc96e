"""Adaptive feedforward + PD control of seed 004 (Saied et al., VELOCE), eq 10-11:

    tau_FB = K_p e + K_d e_dot,   e = q_d - q,   e_dot = q_dot_d - q_dot
    Gamma  = Y(q_d, q_dot_d, q_ddot_d) Phi_hat + tau_FB                                   (10)
    dPhi_hat/dt = K Y(q_d, q_dot_d, q_ddot_d)^T tau_FB                                     (11)
    Gamma_sat = clip(Gamma, lower, upper)

Y is the robot's regressor (eq 4) on the desired trajectory only (from the reference's task
pose and acceleration when present, so no FK of measured angles is needed), Phi =
[MTP, MUTP, Ms, Ia, ma_ra, m_load]. Eq 11 is integrated by forward Euler at the sample period:
the command at t_k uses Phi_hat_k, then
    Phi_hat_{k+1} = Phi_hat_k + Ts K Y_k^T tau_FB,k.
K is diagonal. Optionally (``phi_lower`` / ``phi_upper``) each estimate is projected onto a
box after the step, Phi_hat_{k+1} = clip(., lower, upper): the standard guard against
parameter drift of gradient adaptation under unmodelled dynamics (the paper's law is the
unbounded box, the default). Phi_hat_0 defaults to the robot's nominal paper parameters
(m_load = 0), "much closed values to the optimal numbers" (seed 004 section 4.1). The
estimates are exposed through internal_state() for plotting (seed Fig. 7). e_dot as in pd.py
(ErrorRate).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.controllers.apd import parameter_vector
from pkm_ros.core.controllers.base import Controller, per_joint
from pkm_ros.core.controllers.pd import (
    ErrorRate,
    PdConfig,
    gain,
    pd_config_from_mapping,
    pd_config_to_mapping,
)
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference


@dataclass(frozen=True)
class AffpdConfig:
    """Gains of eq 10-11.

    Attributes:
        pd: K_p [N*m/rad], K_d [N*m*s/rad] and output limits [N*m].
        adaptation_gain: diag(K), one entry per parameter of Phi (units make K Y^T tau_FB
            the rate of each parameter).
        initial_phi: Phi_hat at reset [kg, kg, kg, kg*m^2, kg*m, kg].
        phi_lower: Lower bound of each estimate (projection; -inf: none).
        phi_upper: Upper bound of each estimate (projection; +inf: none).
    """

    pd: PdConfig
    adaptation_gain: np.ndarray
    initial_phi: np.ndarray
    phi_lower: np.ndarray
    phi_upper: np.ndarray


class AffpdController(Controller[AffpdConfig]):
    """PD feedback plus the regressor feedforward on the desired trajectory, adapted online."""

    scheme = "affpd"
    uses_task_reference = True  # FK guess / task-space regressor from the task reference

    def __init__(self, robot: Robot, config: AffpdConfig, period_s: float) -> None:
        if not hasattr(robot, "regressor"):
            raise ConfigError(f"affpd needs a robot with a regressor (eq 4), '{robot.name}' "
                              "has none")
        n, m = robot.n_actuators, config.initial_phi.size
        self._rates = ErrorRate(n)
        self._error = np.zeros(n)
        self._feedback = np.zeros(n)
        self._raw = np.zeros(n)
        self._Y = np.zeros((n, m))
        self._phi = config.initial_phi.copy()
        names = getattr(robot, "parameter_names", None) or tuple(f"{i}" for i in range(m))
        self._state_names = tuple(f"phi_hat_{name}" for name in names)
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> AffpdConfig:
        initial = parameter_vector(data, "initial_phi", where, robot)
        adaptation = gain(data, "adaptation_gain", where, initial.size)
        m = initial.size
        lower = per_joint(data, "phi_lower", where, m, minimum=None, default=-np.inf) \
            if "phi_lower" in data else np.full(m, -np.inf)
        upper = per_joint(data, "phi_upper", where, m, minimum=None, default=np.inf) \
            if "phi_upper" in data else np.full(m, np.inf)
        if np.any(lower >= upper):
            raise ConfigError(f"{where}.phi_lower: projection bounds inverted or empty")
        if np.any(initial < lower) or np.any(initial > upper):
            raise ConfigError(f"{where}.initial_phi: outside [phi_lower, phi_upper]")
        return AffpdConfig(pd=pd_config_from_mapping(data, where, robot.n_actuators),
                           adaptation_gain=adaptation, initial_phi=initial, phi_lower=lower,
                           phi_upper=upper)

    @staticmethod
    def config_to_mapping(config: AffpdConfig) -> dict[str, Any]:
        mapping = {**pd_config_to_mapping(config.pd),
                   "adaptation_gain": config.adaptation_gain.tolist(),
                   "initial_phi": config.initial_phi.tolist()}
        if np.any(np.isfinite(config.phi_lower)):
            mapping["phi_lower"] = config.phi_lower.tolist()
        if np.any(np.isfinite(config.phi_upper)):
            mapping["phi_upper"] = config.phi_upper.tolist()
        return mapping

    def reset(self) -> None:
        super().reset()
        self._rates.reset()
        self._phi[:] = self.config.initial_phi

    @property
    def estimate(self) -> np.ndarray:
        """Phi_hat to be used at the next update (a copy)."""
        return self._phi.copy()

    def internal_state_names(self) -> tuple[str, ...]:
        return self._state_names

    def internal_state(self) -> np.ndarray:
        """Phi_hat after the last update (the value the next command uses)."""
        return self._phi

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated Gamma [N*m] for time t [s] (eq 10), then one Euler step of eq 11."""
        dt = self._step_period(t, measurement, reference)
        c = self.config
        np.subtract(reference.position, measurement.position, out=self._error)
        _, error_dot = self._rates.update(measurement, reference, self._error, dt)
        np.multiply(c.pd.kp, self._error, out=self._feedback)
        self._feedback += c.pd.kd * error_dot
        Y = self._desired_regressor(reference)
        np.dot(Y, self._phi, out=self._raw)
        self._raw += self._feedback
        np.clip(self._raw, c.pd.output_lower, c.pd.output_upper, out=self._u)
        self._phi += (dt * c.adaptation_gain) * (Y.T @ self._feedback)
        np.clip(self._phi, c.phi_lower, c.phi_upper, out=self._phi)
        return self._u

    def _desired_regressor(self, reference: Reference) -> np.ndarray:
        robot = self.robot
        if (reference.task_position.size == len(robot.task_names)
                and hasattr(robot, "regressor_task")):
            return robot.regressor_task(reference.task_position, reference.task_acceleration,
                                        reference.position, reference.acceleration, out=self._Y)
        self._Y[:] = robot.regressor(reference.position, reference.velocity,
                                     reference.acceleration)
        return self._Y


CONTROLLER = AffpdController
