"""Three-loop cascade PID per DC motor of seed 000 (eq 47-49): 6 motors x 3 loops = 18 loops.

Per motor, all loops sampled at the control rate Ts:
    omega_d = (Kp1 + Ki1 int dt + Kd1 d/dt) (theta_d - theta_m)     (47) speed reference
    i_d     = (Kp2 + Ki2 int dt + Kd2 d/dt) (omega_d - omega_a)     (48) current reference
    v_d     = (Kp3 + Ki3 int dt + Kd3 d/dt) (i_d - i_a)             (49) voltage command
with theta_m the encoder angle [rad], omega_a its backward difference (theta_k -
theta_{k-1})/Ts [rad/s] (optionally smoothed by a first-order Tustin low-pass, tau
``speed_filter_tau_s``), i_a the drive's current measurement [A]. Discrete forms:
rectangular integral I_k = I_{k-1} + Ki Ts e_k, derivative Kd (e_k - e_{k-1})/Ts (zero on the
first sample). i_d is limited to +-``current_limit_a`` and v_d to +-``voltage_limit_v`` (the
supply); a saturated loop does not integrate further into saturation (conditional
integration). omega_d is not limited: no reference is clipped silently.

`CascadePidLagController` (cascade_pid_lag.py) inserts the eq-50 compensator between eq 47 and
eq 48 through `_shape_speed_reference`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import number
from pkm_ros.core.controllers.base import (
    Controller,
    ControllerInputError,
    gain,
    positive_gain,
)
from pkm_ros.core.controllers.discrete_filters import TustinFirstOrder
from pkm_ros.core.controllers.estimation import BackwardDifference
from pkm_ros.core.errors import GainError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

GAIN_KEYS = ("kp1", "ki1", "kd1", "kp2", "ki2", "kd2", "kp3", "ki3", "kd3")
# what cascade_config_fields reads
CASCADE_KEYS = (*GAIN_KEYS, "current_limit_a", "voltage_limit_v", "speed_filter_tau_s")


@dataclass(frozen=True)
class CascadePidConfig:
    """Gains (one value per motor) and limits of the three loops.

    Attributes:
        kp1: Position loop proportional gain [(rad/s)/rad = 1/s] (eq 47).
        ki1: Position loop integral gain [1/s^2].
        kd1: Position loop derivative gain [-].
        kp2: Speed loop proportional gain [A/(rad/s)] (eq 48).
        ki2: Speed loop integral gain [A/rad].
        kd2: Speed loop derivative gain [A*s^2/rad].
        kp3: Current loop proportional gain [V/A] (eq 49).
        ki3: Current loop integral gain [V/(A*s)].
        kd3: Current loop derivative gain [V*s/A].
        current_limit_a: Limit of the current reference |i_d| [A].
        voltage_limit_v: Limit of the voltage command |v_d| [V] (the drive supply).
        speed_filter_tau_s: Time constant of the speed-estimate low-pass [s]; 0 = none.
    """

    kp1: np.ndarray
    ki1: np.ndarray
    kd1: np.ndarray
    kp2: np.ndarray
    ki2: np.ndarray
    kd2: np.ndarray
    kp3: np.ndarray
    ki3: np.ndarray
    kd3: np.ndarray
    current_limit_a: np.ndarray
    voltage_limit_v: np.ndarray
    speed_filter_tau_s: float


def cascade_config_fields(data: dict[str, Any], where: str, robot: Robot) -> dict[str, Any]:
    """Validated field values of `CascadePidConfig` read from a gains mapping."""
    n = robot.n_actuators
    fields: dict[str, Any] = {}
    for key in GAIN_KEYS:
        fields[key] = gain(data, key, where, n, default=None if key.startswith("kp") else 0.0)
    for loop in ("1", "2", "3"):
        if np.any(fields["kp" + loop] == 0.0):
            raise GainError(f"{where}.kp{loop}: must be > 0 on every motor (the loop would be "
                            "open)")
    for key in ("current_limit_a", "voltage_limit_v"):
        fields[key] = positive_gain(data, key, where, n, "a symmetric limit")
    tau = number(data, "speed_filter_tau_s", where, default=0.0)
    if tau < 0.0:
        raise GainError(f"{where}.speed_filter_tau_s: must be >= 0, got {tau:g}")
    fields["speed_filter_tau_s"] = tau
    return fields


def cascade_config_mapping(config: CascadePidConfig) -> dict[str, Any]:
    """Flat ROS-parameter mapping of the cascade fields."""
    mapping: dict[str, Any] = {key: getattr(config, key).tolist() for key in GAIN_KEYS}
    mapping["current_limit_a"] = config.current_limit_a.tolist()
    mapping["voltage_limit_v"] = config.voltage_limit_v.tolist()
    mapping["speed_filter_tau_s"] = config.speed_filter_tau_s
    return mapping


class PidLoop:
    """One discrete PID per channel with an optional symmetric output limit.

    u_k = Kp e_k + I_k + Kd (e_k - e_{k-1}) / dt,  I_k = I_{k-1} + Ki dt e_k, then clipped
    to +-limit; where the output is clipped and e_k pushes further out, I_k = I_{k-1}.
    """

    def __init__(self, n: int) -> None:
        self.kp = np.zeros(n)
        self.ki = np.zeros(n)
        self.kd = np.zeros(n)
        self.limit: np.ndarray | None = None
        self._lower: np.ndarray | None = None  # -limit, kept so update() allocates nothing
        self.integral = np.zeros(n)
        self._previous_error = np.zeros(n)
        self._primed = False
        self._out = np.zeros(n)
        self._raw = np.zeros(n)
        self._tmp = np.zeros(n)
        self._increment = np.zeros(n)
        self._saturated = np.zeros(n, dtype=bool)

    def set_gains(self, kp: np.ndarray, ki: np.ndarray, kd: np.ndarray,
                  limit: np.ndarray | None) -> None:
        """Replace the gains (state kept)."""
        self.kp, self.ki, self.kd, self.limit = kp, ki, kd, limit
        self._lower = None if limit is None else -limit

    def reset(self) -> None:
        """Zero the integral and forget the previous error."""
        self.integral[:] = 0.0
        self._previous_error[:] = 0.0
        self._primed = False

    def update(self, error: np.ndarray, dt_s: float) -> np.ndarray:
        """Loop output for ``error`` after ``dt_s`` [s] (a view reused every call)."""
        raw, tmp, inc = self._raw, self._tmp, self._increment
        np.multiply(self.ki, error, out=inc)
        inc *= dt_s
        self.integral += inc
        np.multiply(self.kp, error, out=raw)
        raw += self.integral
        if self._primed:
            np.subtract(error, self._previous_error, out=tmp)
            tmp *= self.kd
            tmp /= dt_s
            raw += tmp
        self._primed = True
        self._previous_error[:] = error
        if self.limit is None:
            self._out[:] = raw
            return self._out
        np.clip(raw, self._lower, self.limit, out=self._out)
        np.not_equal(self._out, raw, out=self._saturated)
        if self._saturated.any():
            winding = self._saturated & (error * raw > 0.0)
            self.integral[winding] -= inc[winding]
        return self._out


class CascadePidController(Controller[CascadePidConfig]):
    """Position -> speed -> current -> voltage cascade per motor (seed 000 eq 47-49)."""

    scheme = "cascade_pid"
    gain_keys = CASCADE_KEYS

    def __init__(self, robot: Robot, config: CascadePidConfig, period_s: float) -> None:
        n = robot.n_actuators
        self.position_loop = PidLoop(n)
        self.speed_loop = PidLoop(n)
        self.current_loop = PidLoop(n)
        self._speed_estimator = BackwardDifference(n)
        self._speed_filter: TustinFirstOrder | None = None
        self._speed = np.zeros(n)
        self._error = np.zeros(n)
        self._state = np.zeros(4 * n)
        self._names = tuple(f"{kind}_{name}" for kind in ("speed_ref", "speed", "current_ref",
                                                          "current")
                            for name in robot.actuator_names)
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str,
                            robot: Robot) -> CascadePidConfig:
        cls.check_gain_keys(data, where)
        return CascadePidConfig(**cascade_config_fields(data, where, robot))

    @staticmethod
    def config_to_mapping(config: CascadePidConfig) -> dict[str, Any]:
        return cascade_config_mapping(config)

    def set_config(self, config: CascadePidConfig) -> None:
        super().set_config(config)
        c = config
        self.position_loop.set_gains(c.kp1, c.ki1, c.kd1, None)
        self.speed_loop.set_gains(c.kp2, c.ki2, c.kd2, c.current_limit_a)
        self.current_loop.set_gains(c.kp3, c.ki3, c.kd3, c.voltage_limit_v)
        self._speed_filter = (TustinFirstOrder.low_pass(
            np.full(self.robot.n_actuators, c.speed_filter_tau_s), self.period_s)
            if c.speed_filter_tau_s > 0.0 else None)

    def reset(self) -> None:
        super().reset()
        for loop in (self.position_loop, self.speed_loop, self.current_loop):
            loop.reset()
        self._speed_estimator.reset()
        if self._speed_filter is not None:
            self._speed_filter.reset()
        self._state[:] = 0.0

    def _shape_speed_reference(self, omega_d: np.ndarray) -> np.ndarray:
        """Hook between eq 47 and eq 48: identity here, the eq-50 compensator in the lag one."""
        return omega_d

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Motor voltages [V] for time t [s] (eq 47-49)."""
        dt = self._step_period(t, measurement, reference)
        current = measurement.current
        if current is None:
            raise ControllerInputError("cascade_pid needs the drives' motor currents "
                                       "(measurement.current is None)")
        if not np.all(np.isfinite(current)):
            raise ControllerInputError("measurement has NaN or inf currents")
        speed = self._speed_estimator.update(measurement.position, dt)
        if self._speed_filter is not None:
            speed = self._speed_filter.step(speed)
        error = self._error
        np.subtract(reference.position, measurement.position, out=error)
        omega_d = self._shape_speed_reference(self.position_loop.update(error, dt))
        np.subtract(omega_d, speed, out=error)
        i_d = self.speed_loop.update(error, dt)
        np.subtract(i_d, current, out=error)
        self._u[:] = self.current_loop.update(error, dt)
        n = self.robot.n_actuators
        state = self._state
        state[:n] = omega_d
        state[n:2 * n] = speed
        state[2 * n:3 * n] = i_d
        state[3 * n:] = current
        return self._u

    def internal_state_names(self) -> tuple[str, ...]:
        """speed_ref_* [rad/s] (after any compensator), speed_* [rad/s] (estimate),
        current_ref_* [A], current_* [A] (measured)."""
        return self._names

    def internal_state(self) -> np.ndarray:
        return self._state


CONTROLLER = CascadePidController
