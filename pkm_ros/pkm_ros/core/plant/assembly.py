"""Build a robot's plant from its `Mechanism` and its YAML ``plant`` section.

    plant:
      integrator: {max_substep_s, baumgarte_kp, baumgarte_kd}      # plain numbers
      actuators:  {type: force_source | direct_drive | dc_motor_ball_screw, ...}
                  (or a list of such groups, each naming its ``actuators``)
      sensors:
        encoder: {...}                       # core/plant/sensors.py: encoder_from_mapping
        drive_velocity: {resolution?, noise?, seed?}   # optional: the drives report speed
        drive_current: {resolution?, noise?, seed?}    # optional: ... and current
                                             # ({} for an exact measurement)
        force_torque: [{name, joint}]        # optional: wrench across a named joint
      friction: {...}                        # optional, core/plant/friction.py
      transmission: {..., encoder_on: motor | joint}  # optional, core/plant/transmission.py
      ratings: {policy: warn | stop, speed?, current?, voltage?}   # optional
      environment: {wrenches: [...]}         # optional, core/plant/environment.py

Every physical value is ``{value, unit, source}``; unknown keys are refused.
"""

from __future__ import annotations

from typing import Any

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.mechanism import Mechanism, MechanismSource
from pkm_ros.core.plant.actuators import actuator_groups
from pkm_ros.core.plant.closed_chain import IntegratorConfig
from pkm_ros.core.plant.closed_chain_plant import ClosedChainPlant, PlantParts
from pkm_ros.core.plant.environment import environment_from_mapping
from pkm_ros.core.plant.friction import LuGreFriction, friction_from_mapping
from pkm_ros.core.plant.ratings import RatingsMonitor, ratings_from_mapping
from pkm_ros.core.plant.sensors import (
    DriveSignal,
    Encoder,
    drive_signal_from_mapping,
    encoder_from_mapping,
)
from pkm_ros.core.plant.transmission import CompliantTransmission, transmission_from_mapping

PLANT_KEYS = ("integrator", "actuators", "sensors", "friction", "transmission", "ratings",
              "environment")
TRANSMISSION_KEYS = ("motor_inertia", "stiffness", "damping", "backlash", "encoder_on")
SENSOR_KEYS = ("encoder", "drive_velocity", "drive_current", "force_torque")
EFFORT_UNITS = {"m": "N", "rad": "N*m"}
SPEED_UNITS = {"m": "m/s", "rad": "rad/s"}


def _known(data: dict[str, Any], keys: tuple[str, ...], where: str) -> None:
    unknown = sorted(set(data) - set(keys))
    if unknown:
        raise ConfigError(f"{where}: unknown key '{unknown[0]}' (expected {', '.join(keys)})")


def _mapping(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key) or {}
    if not isinstance(value, dict):
        raise ConfigError(f"{where}.{key}: expected a mapping")
    return value


def _uniform(units: tuple[str, ...], what: str, where: str) -> str:
    if len(set(units)) != 1:
        raise ConfigError(f"{where}: {what} on joints of mixed units ({', '.join(units)}) is "
                          "not supported yet")
    return units[0]


def _force_sensors(data: Any, where: str) -> list[tuple[str, str]]:
    if not isinstance(data, list):
        raise ConfigError(f"{where}: expected a list of {{name, joint}}")
    sensors = []
    for i, entry in enumerate(data):
        here = f"{where}[{i}]"
        if not isinstance(entry, dict) or not {"name", "joint"} <= set(entry):
            raise ConfigError(f"{here}: expected {{name, joint}}")
        _known(entry, ("name", "joint"), here)
        sensors.append((str(entry["name"]), str(entry["joint"])))
    return sensors


def build_parts(mechanism: Mechanism, section: dict[str, Any], where: str) -> PlantParts:
    """The parts the ``plant`` section declares, validated against the mechanism."""
    n = len(mechanism.actuator_names)
    joint_units = tuple("m" if k == "prismatic" else "rad" for k in mechanism.joint_kinds())
    actuator_units = mechanism.actuator_units
    if "actuators" not in section:
        raise ConfigError(f"{where}.actuators: missing")
    sensors = _mapping(section, "sensors", where)
    _known(sensors, SENSOR_KEYS, f"{where}.sensors")
    if "encoder" not in sensors:
        raise ConfigError(f"{where}.sensors.encoder: missing")
    position_unit = _uniform(actuator_units, "an encoder", f"{where}.sensors.encoder")
    speed_unit = SPEED_UNITS[position_unit]
    parts = PlantParts(
        actuators=actuator_groups(section["actuators"], f"{where}.actuators", mechanism),
        encoder=Encoder.from_config(encoder_from_mapping(
            sensors["encoder"], f"{where}.sensors.encoder", n, position_unit)),
    )
    for key, unit in (("drive_velocity", speed_unit), ("drive_current", "A")):
        if key in sensors:
            config = drive_signal_from_mapping(_mapping(sensors, key, f"{where}.sensors"),
                                               f"{where}.sensors.{key}", n, unit)
            setattr(parts, key, DriveSignal.from_config(config))
    if "force_torque" in sensors:
        parts.force_sensors = _force_sensors(sensors["force_torque"],
                                             f"{where}.sensors.force_torque")
    if "friction" in section:
        unit = _uniform(joint_units, "friction", f"{where}.friction")
        parts.friction = LuGreFriction(friction_from_mapping(
            _mapping(section, "friction", where), f"{where}.friction", n, EFFORT_UNITS[unit],
            SPEED_UNITS[unit], unit))
    if "transmission" in section:
        data = _mapping(section, "transmission", where)
        _known(data, TRANSMISSION_KEYS, f"{where}.transmission")
        side = data.get("encoder_on", "motor")
        if side not in ("motor", "joint"):
            raise ConfigError(f"{where}.transmission.encoder_on: expected motor or joint, got "
                              f"{side!r}")
        unit = _uniform(joint_units, "a transmission", f"{where}.transmission")
        parts.transmission = CompliantTransmission(transmission_from_mapping(
            data, f"{where}.transmission", n, unit))
        parts.encoder_on_motor = side == "motor"
    if "ratings" in section:
        parts.ratings = RatingsMonitor(
            ratings_from_mapping(_mapping(section, "ratings", where), f"{where}.ratings", n,
                                 speed_unit), mechanism.actuator_names)
    if "environment" in section:
        environment = environment_from_mapping(_mapping(section, "environment", where),
                                               f"{where}.environment")
        parts.wrenches = [(w.frame, w.axes, w.source) for w in environment.wrenches]
    return parts


def build_plant(robot: MechanismSource) -> ClosedChainPlant:
    """The robot's one plant: its mechanism assembled with the parts of its ``plant`` YAML.

    Raises:
        ConfigError: A malformed or unknown part, or a part that does not fit the mechanism.
    """
    where = f"{robot.name}.plant"
    section = robot.plant_section
    _known(section, PLANT_KEYS, where)
    mechanism = robot.mechanism()
    integrator = IntegratorConfig.from_mapping(_mapping(section, "integrator", where),
                                               f"{where}.integrator")
    return ClosedChainPlant(mechanism, build_parts(mechanism, section, where), integrator)
