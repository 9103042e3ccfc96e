"""Compliant transmission between a motor-side inertia and its joint, with optional backlash.

Per actuator, the motor side (position qm, velocity vm, inertia J_m in joint units) drives the
joint (qj, vj) through a spring k and a damper c with a dead band of total width b:
    d     = qm - qj                                   deflection [m or rad]
    d_eff = d - sign(d) b/2  if |d| > b/2, else 0
    F     = k d_eff + c (vm - vj)  if engaged (|d| > b/2, or b = 0), else 0
F [N or N*m] acts on the joint and -F on the motor side. The spring part is continuous at the
edge of the dead band (it is the gradient of k/2 max(|d| - b/2, 0)^2); the damper switches on
at contact. The motor state is integrated by the plant: J_m dvm/dt = motor effort - F.

Stability (two-mass mode, no backlash): omega^2 = k (1/J_m + 1/J_joint) and the damping rate
2 zeta omega = c (1/J_m + 1/J_joint), from `CompliantTransmission.stiffness_bound`.

YAML (``transmission_from_mapping``), one number or one per actuator, e.g. for revolute joints::

    motor_inertia: {value: 4.0e-3, unit: "kg*m^2",    source: "..."}   # J_m > 0, reflected
    stiffness:     {value: 2.0e4,  unit: "N*m/rad",   source: "..."}   # k > 0
    damping:       {value: 5.0,    unit: "N*m*s/rad", source: "..."}   # c >= 0
    backlash:      {value: 1.0e-4, unit: rad,         source: "..."}   # b >= 0; absent: 0

(prismatic joints: kg, N/m, N*s/m, m).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError

# inertia and effort units on a joint measured in each position unit
JOINT_UNITS = {"m": ("kg", "N"), "rad": ("kg*m^2", "N*m")}


@dataclass(frozen=True)
class TransmissionConfig:
    """Transmission parameters per actuator, in joint units (built by
    `transmission_from_mapping`, which validates them).

    Attributes:
        motor_inertia: J_m, motor-side inertia reflected to the joint, > 0 [kg or kg*m^2].
        stiffness: k, > 0 [N/m or N*m/rad].
        damping: c, >= 0 [N*s/m or N*m*s/rad].
        backlash: b, total width of the dead band, >= 0 [m or rad].
    """

    motor_inertia: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    backlash: np.ndarray


def transmission_from_mapping(data: dict[str, Any], where: str, n: int,
                              position_unit: str) -> TransmissionConfig:
    """Read and validate the transmissions of ``n`` actuators.

    Args:
        data: The transmission mapping (keys in the module docstring).
        where: Dotted path of ``data`` for error messages.
        n: Number of actuators.
        position_unit: ``m`` (prismatic) or ``rad`` (revolute).

    Raises:
        ConfigError: A value is missing, non-finite, negative, has another unit or no source;
            J_m or k is not > 0 (naming ``where.key``).
    """
    if position_unit not in JOINT_UNITS:
        raise ConfigError(f"{where}: position unit must be m or rad, got {position_unit!r}")
    inertia_unit, effort_unit = JOINT_UNITS[position_unit]
    config = TransmissionConfig(
        motor_inertia=physical_per_joint(data, "motor_inertia", inertia_unit, where, n),
        stiffness=physical_per_joint(data, "stiffness", f"{effort_unit}/{position_unit}",
                                     where, n),
        damping=physical_per_joint(data, "damping", f"{effort_unit}*s/{position_unit}",
                                   where, n),
        backlash=physical_per_joint(data, "backlash", position_unit, where, n, default=0.0),
    )
    for key in ("motor_inertia", "stiffness"):
        if np.any(getattr(config, key) <= 0.0):
            raise ConfigError(f"{where}.{key}: values must be > 0, got {getattr(config, key)}")
    return config


class CompliantTransmission:
    """Spring-damper with dead band between n motor sides and their joints (stateless: the
    plant integrates the motor state)."""

    def __init__(self, config: TransmissionConfig) -> None:
        """Args:
            config: Validated parameters (see `transmission_from_mapping`).
        """
        self.config = config
        self.motor_inertia = config.motor_inertia
        self._k, self._c = config.stiffness, config.damping
        self._half = 0.5 * config.backlash
        self._rigid = config.backlash == 0.0  # without a dead band the damper always acts
        n = config.stiffness.size
        self._deflection = np.zeros(n)
        self._spring = np.zeros(n)
        self._engaged = np.zeros(n, dtype=bool)
        self._effort = np.zeros(n)

    def coupling(self, motor_position: np.ndarray, motor_velocity: np.ndarray,
                 joint_position: np.ndarray, joint_velocity: np.ndarray) -> np.ndarray:
        """Effort of the transmission on the joints; the motor sides receive its negative.

        Args:
            motor_position: qm [m or rad].
            motor_velocity: vm [m/s or rad/s].
            joint_position: qj [m or rad].
            joint_velocity: vj [m/s or rad/s].

        Returns:
            F [N or N*m] (a view overwritten by the next call).
        """
        d, spring, engaged, effort = self._deflection, self._spring, self._engaged, self._effort
        np.subtract(motor_position, joint_position, out=d)
        np.abs(d, out=spring)
        np.greater(spring, self._half, out=engaged)
        engaged |= self._rigid
        spring -= self._half
        np.maximum(spring, 0.0, out=spring)
        np.copysign(spring, d, out=spring)  # d_eff
        np.subtract(motor_velocity, joint_velocity, out=effort)
        effort *= self._c
        effort *= engaged
        np.multiply(spring, self._k, out=spring)
        effort += spring
        return effort

    def stiffness_bound(self, joint_inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Two-mass mode of each transmission, for the integrator stability check.

        Args:
            joint_inertia: Smallest inertia seen at each joint [kg or kg*m^2].

        Returns:
            omega = sqrt(k (1/J_m + 1/J_joint)) [1/s] and the damping rate
            c (1/J_m + 1/J_joint) [1/s] (new arrays).
        """
        inverse = 1.0 / self.motor_inertia + 1.0 / np.asarray(joint_inertia, dtype=float)
        return np.sqrt(self._k * inverse), self._c * inverse
