"""Joint PD control of seed 004 (Saied et al., VELOCE), eq 5:

    Gamma = K_p e + K_d e_dot,   e = q_d - q,   e_dot = q_dot_d - q_dot              (5)
    Gamma_sat = clip(Gamma, lower, upper)

K_p, K_d diagonal (one value per joint; the seed uses the same on all joints, Table 1).
q is the encoder reading. e_dot is q_dot_d - q_dot with the drive's velocity if it reports
one, else the backward difference of e (the VELOCE drives give positions only), the
discretisation of the existing pid.py (seed 002 eq 35); see ErrorRate.

This module also holds what the seed 004 schemes (npd, apd, affpd) share: the joint error
and its rate (ErrorRate, JointErrorController) and the PD gains (PdConfig; every gain finite
and >= 0, base.gain, and optional output limits with lower < upper).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.controllers.base import (
    OUTPUT_LIMIT_KEYS,
    ConfigT,
    Controller,
    ControllerInputError,
    gain,
    limits_to_mapping,
    output_limits,
)
from pkm_ros.core.controllers.estimation import BackwardDifference
from pkm_ros.core.errors import GainError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference


class ErrorRate:
    """q_dot and e_dot from the measurement, sampled the way pid.py (seed 002 eq 35) does.

    With a drive velocity: q_dot = measured, e_dot = q_dot_d - q_dot (both at t_k). With
    encoder positions only: q_dot = (q_k - q_k-1)/Ts and e_dot = (e_k - e_k-1)/Ts, so reference
    and encoder are compared at the same instant (the middle of the last sample); both are 0
    on the first sample. (Differencing q alone against the analytic q_dot_d(t_k) would bias
    e_dot by Ts/2 q_ddot_d, i.e. a torque error K_d Ts/2 q_ddot_d.)
    """

    def __init__(self, n: int) -> None:
        self._position = BackwardDifference(n)
        self._error = BackwardDifference(n)
        self._rate = np.zeros(n)

    def reset(self) -> None:
        """Forget the previous sample."""
        self._position.reset()
        self._error.reset()

    def update(self, measurement: Measurement, reference: Reference, error: np.ndarray,
               dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_dot [rad/s], e_dot [rad/s]) for this sample (views reused every call)."""
        if measurement.velocity is not None:
            if not np.all(np.isfinite(measurement.velocity)):
                raise ControllerInputError("measurement has NaN or inf velocities")
            np.subtract(reference.velocity, measurement.velocity, out=self._rate)
            return measurement.velocity, self._rate
        return (self._position.update(measurement.position, dt_s),
                self._error.update(error, dt_s))


class JointErrorController(Controller[ConfigT]):
    """A law on the joint error e = q_d - q and its rate e_dot (ErrorRate), the seed 004 way.

    Subclasses call `_errors` first in ``update``; e is then in ``self._error`` and
    ``self._raw`` is a free buffer of the command before saturation.
    """

    def __init__(self, robot: Robot, config: ConfigT, period_s: float) -> None:
        n = robot.n_actuators
        self._rates = ErrorRate(n)
        self._error = np.zeros(n)
        self._raw = np.zeros(n)
        super().__init__(robot, config, period_s)

    def reset(self) -> None:
        super().reset()
        self._rates.reset()

    def _errors(self, t: float, measurement: Measurement,
                reference: Reference) -> tuple[float, np.ndarray, np.ndarray]:
        """Validate the inputs; (dt [s], q_dot [rad/s], e_dot [rad/s]) of this sample, with
        e = q_d - q written to ``self._error``."""
        dt = self._step_period(t, measurement, reference)
        np.subtract(reference.position, measurement.position, out=self._error)
        q_dot, error_dot = self._rates.update(measurement, reference, self._error, dt)
        return dt, q_dot, error_dot


@dataclass(frozen=True)
class PdConfig:
    """Gains and limits of eq 5, one value per actuator.

    Attributes:
        kp: Proportional gain K_p [N*m/rad].
        kd: Derivative gain K_d [N*m*s/rad].
        output_lower: Lowest command [N*m] (-inf: none).
        output_upper: Highest command [N*m] (+inf: none).
    """

    kp: np.ndarray
    kd: np.ndarray
    output_lower: np.ndarray
    output_upper: np.ndarray


PD_KEYS = ("kp", "kd", *OUTPUT_LIMIT_KEYS)  # what pd_config_from_mapping reads


def pd_config_from_mapping(data: dict[str, Any], where: str, n: int) -> PdConfig:
    """PdConfig from ``{kp, kd, output_limit | output_lower + output_upper}``."""
    lower, upper = output_limits(data, where, n)
    config = PdConfig(kp=gain(data, "kp", where, n), kd=gain(data, "kd", where, n, default=0.0),
                      output_lower=lower, output_upper=upper)
    if np.all(config.kp == 0.0):
        raise GainError(f"{where}.kp: all zero, the loop would not hold position")
    return config


def pd_config_to_mapping(config: PdConfig) -> dict[str, Any]:
    """Flat mapping of a PdConfig (inverse of pd_config_from_mapping)."""
    return {"kp": config.kp.tolist(), "kd": config.kd.tolist(),
            **limits_to_mapping(config.output_lower, config.output_upper)}


class PdController(JointErrorController[PdConfig]):
    """Independent joint PD (eq 5) with optional output limits."""

    scheme = "pd"
    gain_keys = PD_KEYS

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> PdConfig:
        cls.check_gain_keys(data, where)
        return pd_config_from_mapping(data, where, robot.n_actuators)

    @staticmethod
    def config_to_mapping(config: PdConfig) -> dict[str, Any]:
        return pd_config_to_mapping(config)

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated Gamma [N*m] for time t [s] (eq 5)."""
        _, _, error_dot = self._errors(t, measurement, reference)
        c = self.config
        np.multiply(c.kp, self._error, out=self._raw)
        self._raw += c.kd * error_dot
        np.clip(self._raw, c.output_lower, c.output_upper, out=self._u)
        return self._u


CONTROLLER = PdController
