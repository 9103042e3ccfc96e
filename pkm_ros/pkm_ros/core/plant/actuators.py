"""Actuators: map a command to the joint effort, and the bank of actuator groups a robot has.

A robot YAML's ``plant.actuators`` is one mapping (every actuator) or a list of mappings, each
naming its ``actuators``, so a robot may mix types (ARROW: linear motors and a direct-drive
turntable). Types:
    force_source         ideal force on a prismatic joint, clipped at ``effort_limit`` [N]
    direct_drive         ideal torque on a revolute joint, clipped at ``effort_limit`` [N*m]
    dc_motor_ball_screw  voltage-driven DC motor + screw with electrics (`dc_motor`)
An ideal source takes the drive's current loop as infinitely fast: effort = clip(u, +-limit).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.plant.dc_motor import DcMotorBallScrew, dc_motor_from_mapping

# type -> (joint kind, command interface, effort unit)
ACTUATOR_TYPES = {
    "force_source": ("prismatic", "effort", "N"),
    "direct_drive": ("revolute", "effort", "N*m"),
    "dc_motor_ball_screw": ("prismatic", "voltage", "N"),
}


class Actuator(Protocol):
    """What the plant calls on an actuator part."""

    effort: np.ndarray
    current: np.ndarray | None
    voltage: np.ndarray | None

    def reset(self) -> None:
        """Forget every internal state."""

    def latch(self, u: np.ndarray) -> None:
        """Hold the command ``u`` for the coming control period."""

    def advance(self, velocity: np.ndarray, dt_s: float) -> None:
        """Advance internal states over ``dt_s`` with the joint velocity held."""


class EffortSource:
    """Ideal force or torque source with a symmetric saturation (a linear or torque motor).

    Attributes:
        effort: The saturated command [N or N*m], fixed for a control period.
    """

    current = None
    voltage = None

    def __init__(self, limit: np.ndarray) -> None:
        """Args:
            limit: Peak effort per actuator [N or N*m], > 0.
        """
        limit = np.asarray(limit, dtype=float)
        if np.any(~np.isfinite(limit)) or np.any(limit <= 0.0):
            raise ConfigError(f"actuator effort limit must be finite and > 0, got {limit}")
        self.limit = limit
        self._negative_limit = -limit
        self.effort = np.zeros_like(limit)

    def reset(self) -> None:
        """Forget the last applied effort."""
        self.effort[:] = 0.0

    def latch(self, u: np.ndarray) -> None:
        """Saturate the command for the coming period (maximum then minimum: a third of
        np.clip's cost on short vectors)."""
        np.maximum(u, self._negative_limit, out=self.effort)
        np.minimum(self.effort, self.limit, out=self.effort)

    def advance(self, velocity: np.ndarray, dt_s: float) -> None:
        """Nothing to advance: the effort depends on the command only."""


@dataclass
class ActuatorGroup:
    """Actuators of one type.

    Attributes:
        indices: Their positions in the command vector.
        part: The model (EffortSource or DcMotorBallScrew).
        command_kind: ``effort`` (N or N*m) or ``voltage`` (V).
    """

    indices: np.ndarray
    part: Actuator
    command_kind: str


def _group(data: dict[str, Any], where: str, indices: np.ndarray,
           mechanism: Mechanism) -> ActuatorGroup:
    kind = data.get("type")
    if kind not in ACTUATOR_TYPES:
        raise ConfigError(f"{where}.type: expected one of {', '.join(ACTUATOR_TYPES)}, got "
                          f"{kind!r}")
    joint_kind, command_kind, unit = ACTUATOR_TYPES[kind]
    kinds = mechanism.joint_kinds()
    for i in indices:
        if kinds[i] != joint_kind:
            raise ConfigError(f"{where}.type: {kind} needs a {joint_kind} joint, but "
                              f"{mechanism.actuator_names[i]} is {kinds[i]}")
    allowed = {"type", "actuators"} | ({"effort_limit"} if kind != "dc_motor_ball_screw" else
                                       {"resistance", "inductance", "torque_constant",
                                        "back_emf_constant", "current_limit",
                                        "supply_voltage", "efficiency"})
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ConfigError(f"{where}: unknown key '{unknown[0]}' for a {kind} actuator")
    part: Actuator
    if kind == "dc_motor_ball_screw":
        part = DcMotorBallScrew(dc_motor_from_mapping(data, where),
                                mechanism.actuator_ratio[indices])
    else:
        limit = physical_per_joint(data, "effort_limit", unit, where, indices.size)
        part = EffortSource(limit)
    return ActuatorGroup(indices, part, command_kind)


def actuator_groups(data: dict[str, Any] | list[dict[str, Any]], where: str,
                    mechanism: Mechanism) -> list[ActuatorGroup]:
    """The robot YAML's ``plant.actuators``: one mapping for all actuators, or a list of
    mappings each naming its ``actuators``; every actuator must be in exactly one group."""
    names = mechanism.actuator_names
    if isinstance(data, dict):
        return [_group(data, where, np.arange(len(names)), mechanism)]
    if not isinstance(data, list) or not data:
        raise ConfigError(f"{where}: expected a mapping or a non-empty list of mappings")
    groups, owner = [], {}
    for g, entry in enumerate(data):
        here = f"{where}[{g}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("actuators"), list):
            raise ConfigError(f"{here}.actuators: expected a list of actuator names")
        indices = []
        for name in entry["actuators"]:
            if name not in names:
                raise ConfigError(f"{here}.actuators: unknown actuator {name!r} (expected "
                                  f"{', '.join(names)})")
            if name in owner:
                raise ConfigError(f"{here}.actuators: {name} is already in group {owner[name]}")
            owner[name] = g
            indices.append(names.index(name))
        groups.append(_group(entry, here, np.array(indices, dtype=int), mechanism))
    missing = [n for n in names if n not in owner]
    if missing:
        raise ConfigError(f"{where}: actuator {missing[0]} is in no group")
    return groups


class ActuatorBank:
    """Every actuator group of a robot, addressed with full-length arrays.

    Attributes:
        effort: Joint effort of every actuator [N or N*m] (overwritten by latch/advance).
        current: Motor currents [A] where every actuator has a motor model, else None.
        voltage: Applied voltages [V] likewise, else None.
        command_kind: The command interface, ``effort`` or ``voltage`` (one per robot).
    """

    def __init__(self, groups: list[ActuatorGroup], n: int) -> None:
        kinds = {g.command_kind for g in groups}
        if len(kinds) != 1:
            raise ConfigError(f"plant.actuators: mixed command interfaces {sorted(kinds)} (effort"
                              " and voltage actuators on one robot) are not supported")
        self.command_kind = kinds.pop()
        self.groups = groups
        self._single = groups[0].part if len(groups) == 1 else None
        self._stateful = [g for g in groups if isinstance(g.part, DcMotorBallScrew)]
        self.effort = self._single.effort if self._single else np.zeros(n)
        motors = len(self._stateful) == len(groups)
        if self._single is not None:
            self.current, self.voltage = self._single.current, self._single.voltage
        else:
            self.current = np.zeros(n) if motors else None
            self.voltage = np.zeros(n) if motors else None

    def reset(self) -> None:
        """Reset every part."""
        for group in self.groups:
            group.part.reset()
        self._gather()

    def latch(self, u: np.ndarray) -> None:
        """Hold the command for the coming control period."""
        if self._single is not None:
            self._single.latch(u)
        else:
            for group in self.groups:
                group.part.latch(u[group.indices])
        self._gather()

    def advance(self, velocity: np.ndarray, dt_s: float) -> None:
        """Advance the parts with internal states (motor currents) over ``dt_s``."""
        if not self._stateful:
            return
        if self._single is not None:
            self._single.advance(velocity, dt_s)
        else:
            for group in self._stateful:
                group.part.advance(velocity[group.indices], dt_s)
        self._gather()

    def _gather(self) -> None:
        if self._single is not None:
            return  # effort, current and voltage are the part's own arrays
        for group in self.groups:
            self.effort[group.indices] = group.part.effort
            if self.current is not None and self.voltage is not None:
                self.current[group.indices] = group.part.current
                self.voltage[group.indices] = group.part.voltage
