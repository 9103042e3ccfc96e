"""DC motor + reduction + ball screw driving a prismatic joint, with its drive's limits.

Electrical and mechanical equations (seed 000 eq 43-46):
    L di/dt = v - R i - Ke w_m          (45, with e = Ke w_m, eq 44)
    T_em = Kt i                         (43)
    w_m = k x_dot,  k [rad/m]            (motor angle per metre of joint travel: the
                                          mechanism's actuator ratio, 2 pi gamma / Lbs)
    F = eta k T_em = eta Kt k i          (joint force; efficiency eta)
The rotor's (and screw's) inertia is not integrated here: it is a pure inertia on the joint
coordinate that the robot adds to the Pinocchio model (``armature``), so eq 46 is solved
inside the multibody dynamics instead of with a time-varying J_eq (the paper's point, 2.4).

Discretisation: the plant splits each substep h symmetrically (Strang): `advance` over h/2
with the joint velocity held, the multibody step over h with the current (so the force)
held, `advance` over h/2 again; second order overall. Over each half step eq 45 is linear
with constant input, so it is integrated exactly:
    a = exp(-dt R / L),  i_ss = (v - e) / R,  i(dt) = i_ss + (i0 - i_ss) a = a i0 + b (v - e)
with b = (1 - a) / R, which is stable for any dt.

Drive limits: the applied voltage is clipped to the supply +-V_s; the drive's current limit
then lowers |v| so that the current at the end of the step is at most i_max. Because i(t) is
monotone within a step, |i| <= i_max holds throughout. (If the back-emf alone exceeded
V_s + R i_max the drive could not hold the limit; the current would then exceed it, visibly.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import physical
from pkm_ros.core.errors import ConfigError

_FIELDS = (("resistance", "ohm"), ("inductance", "H"), ("torque_constant", "N*m/A"),
           ("back_emf_constant", "V*s/rad"), ("current_limit", "A"), ("supply_voltage", "V"))


@dataclass(frozen=True)
class DcMotorConfig:
    """One motor type and its drive (every actuator of the group has the same).

    Attributes:
        resistance_ohm: Armature resistance R [ohm].
        inductance_h: Armature inductance L [H].
        torque_constant_n_m_per_a: Kt [N*m/A].
        back_emf_constant_v_s_per_rad: Ke [V*s/rad].
        current_limit_a: Drive current limit i_max [A].
        supply_voltage_v: Drive supply V_s [V].
        efficiency: Screw/gear efficiency eta [-], in (0, 1].
    """

    resistance_ohm: float
    inductance_h: float
    torque_constant_n_m_per_a: float
    back_emf_constant_v_s_per_rad: float
    current_limit_a: float
    supply_voltage_v: float
    efficiency: float = 1.0

    def __post_init__(self) -> None:
        for key, value in self.__dict__.items():
            if key != "efficiency" and not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"dc_motor.{key}: must be finite and > 0, got {value}")
        if not (math.isfinite(self.efficiency) and 0.0 < self.efficiency <= 1.0):
            raise ConfigError(f"dc_motor.efficiency: must be in (0, 1], got {self.efficiency}")


def dc_motor_from_mapping(data: dict[str, Any], where: str) -> DcMotorConfig:
    """Read ``resistance`` [ohm], ``inductance`` [H], ``torque_constant`` [N*m/A],
    ``back_emf_constant`` [V*s/rad], ``current_limit`` [A], ``supply_voltage`` [V] and
    ``efficiency`` ["1", optional, default 1], each ``{value, unit, source}``."""
    values = [physical(data, key, unit, where, positive=True) for key, unit in _FIELDS]
    efficiency = physical(data, "efficiency", "1", where) if "efficiency" in data else 1.0
    return DcMotorConfig(*values, efficiency=efficiency)


class DcMotorBallScrew:
    """n DC motors with drives on prismatic joints.

    Attributes:
        current: Armature currents after the last `advance` [A].
        voltage: Voltages the drives applied over the last `advance` [V].
        effort: Joint forces eta Kt k i of the present current [N].
    """

    def __init__(self, config: DcMotorConfig, transmission_rad_per_m: np.ndarray) -> None:
        """Args:
            config: Motor and drive.
            transmission_rad_per_m: k per actuator [rad/m], > 0.
        """
        k = np.asarray(transmission_rad_per_m, dtype=float)
        if np.any(~np.isfinite(k)) or np.any(k <= 0.0):
            raise ConfigError(f"dc_motor transmission must be finite and > 0, got {k}")
        self.config = config
        n = k.size
        self.current = np.zeros(n)
        self.voltage = np.zeros(n)
        self.effort = np.zeros(n)
        self._emf_per_speed = config.back_emf_constant_v_s_per_rad * k  # [V*s/m]
        self._force_per_current = config.efficiency * config.torque_constant_n_m_per_a * k
        self._time_constant_s = config.inductance_h / config.resistance_ohm
        self._command = np.zeros(n)
        self._emf = np.zeros(n)
        self._i_ss = np.zeros(n)  # a i: the decayed part of the present current [A]
        self._end = np.zeros(n)
        self._dt = -1.0
        self._a = self._b = 0.0

    def reset(self) -> None:
        """Zero current, voltage, force and command."""
        for array in (self.current, self.voltage, self.effort, self._command):
            array[:] = 0.0

    @property
    def torque(self) -> np.ndarray:
        """Electromagnetic torques Kt i [N*m] (eq 43)."""
        return self.config.torque_constant_n_m_per_a * self.current

    def latch(self, u_volts: np.ndarray) -> None:
        """Hold the voltage command ``u_volts`` [V], clipped to the supply, for the coming
        control period."""
        supply = self.config.supply_voltage_v
        np.clip(u_volts, -supply, supply, out=self._command)

    def _coefficients(self, dt_s: float) -> None:
        if not dt_s > 0.0:
            raise ConfigError(f"dc_motor step must be > 0 s, got {dt_s}")
        self._dt = dt_s
        self._a = math.exp(-dt_s / self._time_constant_s)
        self._b = -math.expm1(-dt_s / self._time_constant_s) / self.config.resistance_ohm

    def advance(self, velocity: np.ndarray, dt_s: float) -> None:
        """Advance the currents exactly over ``dt_s`` with the joint ``velocity`` [m/s] held:
        i(dt) = a i + b (v - e) with a = exp(-dt R/L), b = (1 - a)/R, e = Ke k x_dot.

        Raises:
            ConfigError: ``dt_s`` <= 0.
        """
        if dt_s != self._dt:
            self._coefficients(dt_s)
        a, b, c = self._a, self._b, self.config
        limit = c.current_limit_a
        emf, end, v = self._emf, self._end, self.voltage
        np.multiply(velocity, self._emf_per_speed, out=emf)
        np.copyto(v, self._command)
        np.subtract(v, emf, out=end)
        end *= b
        np.multiply(self.current, a, out=self._i_ss)
        end += self._i_ss
        if end.max() > limit or end.min() < -limit:
            # the drive lowers |v| so the current reaches at most the limit, within the supply:
            # v = e + (i_end - a i) / b, clipped to the supply, then i_end again
            supply = c.supply_voltage_v
            np.clip(end, -limit, limit, out=end)
            np.subtract(end, self._i_ss, out=v)
            v /= b
            v += emf
            np.clip(v, -supply, supply, out=v)
            np.subtract(v, emf, out=end)
            end *= b
            end += self._i_ss
        np.copyto(self.current, end)
        np.multiply(end, self._force_per_current, out=self.effort)
