"""Build a robot's plant from its `Mechanism` and its YAML ``plant`` section.

    plant:
      integrator: {max_substep_s, baumgarte_kp, baumgarte_kd}      # plain numbers
      actuators:  {type: force_source | direct_drive | dc_motor_ball_screw, ...}
                  (or a list of such groups, each naming its ``actuators``)
      sensors:
        encoder: {...}                       # core/plant/sensors.py: encoder_from_mapping
                                             # (or groups [{actuators: [...], ...}] per unit)
        drive_velocity: {resolution?, noise?, seed?}   # optional: the drives report speed
        drive_current: {resolution?, noise?, seed?}    # optional: ... and current
                                             # ({} for an exact measurement)
        force_torque: [{name, joint}]        # optional: wrench across a named joint
      friction: {...}                        # optional, core/plant/friction.py
      transmission: {..., encoder_on: motor | joint}  # optional, core/plant/transmission.py
      ratings: {policy: warn | stop, speed?, current?, voltage?}   # optional (or groups)
      environment: {wrenches: [...]}         # optional, core/plant/environment.py

Every physical value is ``{value, unit, source}``; unknown keys are refused.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pkm_ros.core.config import check_keys
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.mechanism import Mechanism, MechanismSource
from pkm_ros.core.plant.actuators import ACTUATOR_TYPES, actuator_groups
from pkm_ros.core.plant.closed_chain import IntegratorConfig
from pkm_ros.core.plant.closed_chain_plant import ClosedChainPlant, PlantParts
from pkm_ros.core.plant.contact import CONTACT_KEYS
from pkm_ros.core.plant.dc_motor import _FIELDS as DC_MOTOR_FIELDS
from pkm_ros.core.plant.environment import SOURCE_KEYS, environment_from_mapping
from pkm_ros.core.plant.friction import LuGreFriction, friction_from_mapping
from pkm_ros.core.plant.ratings import RatingsConfig, RatingsMonitor, ratings_from_mapping
from pkm_ros.core.plant.sensors import (
    DriveSignal,
    Encoder,
    EncoderConfig,
    drive_signal_from_mapping,
    encoder_from_mapping,
)
from pkm_ros.core.plant.transmission import CompliantTransmission, transmission_from_mapping
from pkm_ros.core.plant.wrench_sensor import SENSOR_KEYS as WRENCH_SENSOR_KEYS
from pkm_ros.core.plant.wrench_sensor import WrenchSensorConfig, wrench_sensor_from_mapping

PLANT_KEYS = ("integrator", "actuators", "sensors", "friction", "transmission", "ratings",
              "environment")
TRANSMISSION_KEYS = ("motor_inertia", "stiffness", "damping", "backlash", "encoder_on")
SENSOR_KEYS = ("encoder", "drive_velocity", "drive_current", "force_torque")
# what each part's reader takes (core/plant/*.py); `check_plant_keys` refuses anything else
INTEGRATOR_KEYS = ("max_substep_s", "baumgarte_kp", "baumgarte_kd")
ENCODER_KEYS = ("resolution", "periods", "interpolation", "noise_counts", "seed")
DRIVE_SIGNAL_KEYS = ("resolution", "noise", "seed")
RATINGS_KEYS = ("policy", "speed", "current", "voltage")
ENVIRONMENT_KEYS = ("wrenches", "contacts")
FRICTION_KEYS = ("coulomb", "static", "stribeck_velocity", "viscous", "bristle_stiffness",
                 "bristle_damping", "coulomb_positive", "coulomb_negative",
                 "coulomb_slope_positive", "coulomb_slope_negative", "coulomb_min",
                 "coulomb_max", "static_excess", "coulomb_position_offset")
DC_MOTOR_KEYS = (*(key for key, _ in DC_MOTOR_FIELDS), "efficiency")
ACTUATOR_KEYS = {kind: ("type", "actuators", *(DC_MOTOR_KEYS if kind == "dc_motor_ball_screw"
                                               else ("effort_limit",)))
                 for kind in ACTUATOR_TYPES}
EFFORT_UNITS = {"m": "N", "rad": "N*m"}
SPEED_UNITS = {"m": "m/s", "rad": "rad/s"}


def _groups(data: Any, where: str) -> list[tuple[dict[str, Any], str, bool]]:
    """The mappings of a part given as one mapping or a list of groups: (mapping, where,
    is a group); what is neither is left to the part's reader to refuse."""
    if isinstance(data, dict):
        return [(data, where, False)]
    if isinstance(data, list):
        return [(entry, f"{where}[{i}]", True) for i, entry in enumerate(data)
                if isinstance(entry, dict)]
    return []


def _check_grouped(data: Any, keys: tuple[str, ...], where: str) -> None:
    for entry, here, grouped in _groups(data, where):
        check_keys(entry, (*keys, "actuators") if grouped else keys, here)


def check_plant_keys(section: dict[str, Any], where: str) -> None:
    """Refuse an unknown key anywhere in a robot's ``plant`` section (the parts, their
    groups and entries), with the closest known key, before anything is built: what
    `build_plant` and `pkm_ros.core.robots.load_robot` (naming the file) call.

    Raises:
        ConfigError: The first unknown key (`pkm_ros.core.config.check_keys`).
    """
    check_keys(section, PLANT_KEYS, where)
    parts = {key: value for key, value in section.items() if value is not None}
    if isinstance(parts.get("integrator"), dict):
        check_keys(parts["integrator"], INTEGRATOR_KEYS, f"{where}.integrator")
    for entry, here, _ in _groups(parts.get("actuators"), f"{where}.actuators"):
        kind = entry.get("type")
        if kind in ACTUATOR_KEYS:
            check_keys(entry, ACTUATOR_KEYS[kind], here)
    sensors = parts.get("sensors")
    if isinstance(sensors, dict):
        check_keys(sensors, SENSOR_KEYS, f"{where}.sensors")
        _check_grouped(sensors.get("encoder"), ENCODER_KEYS, f"{where}.sensors.encoder")
        for key in ("drive_velocity", "drive_current"):
            if isinstance(sensors.get(key), dict):
                check_keys(sensors[key], DRIVE_SIGNAL_KEYS, f"{where}.sensors.{key}")
        for entry, here, _ in _groups(sensors.get("force_torque"),
                                      f"{where}.sensors.force_torque"):
            check_keys(entry, WRENCH_SENSOR_KEYS, here)
    if isinstance(parts.get("friction"), dict):
        check_keys(parts["friction"], FRICTION_KEYS, f"{where}.friction")
    if isinstance(parts.get("transmission"), dict):
        check_keys(parts["transmission"], TRANSMISSION_KEYS, f"{where}.transmission")
    _check_grouped(parts.get("ratings"), RATINGS_KEYS, f"{where}.ratings")
    environment = parts.get("environment")
    if isinstance(environment, dict):
        check_keys(environment, ENVIRONMENT_KEYS, f"{where}.environment")
        for entry, here, _ in _groups(environment.get("wrenches"),
                                      f"{where}.environment.wrenches"):
            kind = entry.get("type")
            if kind in SOURCE_KEYS:
                check_keys(entry, ("frame", "axes", "type", *SOURCE_KEYS[kind]), here)
        for entry, here, _ in _groups(environment.get("contacts"),
                                      f"{where}.environment.contacts"):
            check_keys(entry, CONTACT_KEYS, here)


def _mapping(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key) or {}
    if not isinstance(value, dict):
        raise ConfigError(f"{where}.{key}: expected a mapping")
    return value


def actuator_groups_of(data: Any, where: str, names: tuple[str, ...]
                       ) -> list[tuple[dict[str, Any], str, np.ndarray]]:
    """A part given for every actuator (one mapping) or per group (a list of mappings, each
    naming its ``actuators``, every actuator in exactly one): (mapping without
    ``actuators``, where, indices) per group."""
    if isinstance(data, dict):
        return [(data, where, np.arange(len(names)))]
    if not isinstance(data, list) or not data:
        raise ConfigError(f"{where}: expected a mapping or a non-empty list of groups")
    groups, seen = [], []
    for g, entry in enumerate(data):
        here = f"{where}[{g}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("actuators"), list):
            raise ConfigError(f"{here}.actuators: expected a list of actuator names")
        for name in entry["actuators"]:
            if name not in names:
                raise ConfigError(f"{here}.actuators: unknown actuator {name!r}")
            if name in seen:
                raise ConfigError(f"{here}.actuators: {name} is in two groups")
            seen.append(name)
        groups.append(({k: v for k, v in entry.items() if k != "actuators"}, here,
                       np.array([names.index(n) for n in entry["actuators"]], dtype=int)))
    missing = [n for n in names if n not in seen]
    if missing:
        raise ConfigError(f"{where}: actuator {missing[0]} is in no group")
    return groups


def _group_unit(units: tuple[str, ...], indices: np.ndarray, what: str, where: str) -> str:
    return _uniform(tuple(units[i] for i in indices), what, where)


def grouped_encoder(data: Any, where: str, mechanism: Mechanism) -> EncoderConfig:
    """The encoders of every actuator, one mapping or groups of one unit each (ARROW: metres
    on the sliders, radians on the turntable); the noise seed is the first group's."""
    n = len(mechanism.actuator_names)
    resolution, noise, seeds = np.zeros(n), np.zeros(n), []
    for entry, here, indices in actuator_groups_of(data, where, mechanism.actuator_names):
        unit = _group_unit(mechanism.actuator_units, indices, "an encoder group", here)
        config = encoder_from_mapping(entry, here, indices.size, unit)
        resolution[indices] = config.resolution
        noise[indices] = config.noise_counts
        seeds.append(config.seed)
    return EncoderConfig(resolution, noise, seeds[0])


def grouped_ratings(data: Any, where: str, mechanism: Mechanism) -> RatingsConfig:
    """The ratings, one mapping or groups (each in its speed unit); an actuator a group does
    not rate for a quantity has no limit (inf); one policy for all groups."""
    n = len(mechanism.actuator_names)
    merged: dict[str, np.ndarray | None] = {"speed": None, "current_a": None,
                                             "voltage_v": None}
    policies, units = set(), []
    for entry, here, indices in actuator_groups_of(data, where, mechanism.actuator_names):
        unit = SPEED_UNITS[_group_unit(mechanism.actuator_units, indices, "a ratings group",
                                       here)]
        config = ratings_from_mapping(entry, here, indices.size, unit)
        policies.add(config.policy)
        units.append(unit)
        for key in merged:
            values = getattr(config, key)
            if values is not None:
                merged[key] = np.full(n, np.inf) if merged[key] is None else merged[key]
                merged[key][indices] = values
    if len(policies) != 1:
        raise ConfigError(f"{where}: one policy for every group, got {sorted(policies)}")
    return RatingsConfig(policies.pop(), merged["speed"], merged["current_a"],
                         merged["voltage_v"], " or ".join(dict.fromkeys(units)))


def speed_ratings(robot: MechanismSource) -> tuple[np.ndarray, str] | None:
    """The actuators' speed ratings in their own units (inf where unrated) and where they
    come from, or None if the robot rates no speed (for planners: G-code feeds)."""
    data = robot.plant_section.get("ratings")
    if data is None:
        return None
    where = f"{robot.name}.plant.ratings"
    config = grouped_ratings(data, where, robot.mechanism())
    return (config.speed, f"{where}.speed, {config.speed_unit}") \
        if config.speed is not None else None


def _uniform(units: tuple[str, ...], what: str, where: str) -> str:
    if len(set(units)) != 1:
        raise ConfigError(f"{where}: {what} on joints of mixed units ({', '.join(units)}) is "
                          "not supported yet")
    return units[0]


def _force_sensors(data: Any, where: str
                   ) -> tuple[list[tuple[str, str]], list[WrenchSensorConfig | None]]:
    """(name, joint) of each sensor, and its measurement processing: None for ``{name,
    joint}`` alone (the exact wrench in the joint frame), else `wrench_sensor_from_mapping`
    (frame, tare, noise, quantisation)."""
    if not isinstance(data, list):
        raise ConfigError(f"{where}: expected a list of {{name, joint, ...}}")
    sensors, configs = [], []
    for i, entry in enumerate(data):
        here = f"{where}[{i}]"
        if not isinstance(entry, dict) or not {"name", "joint"} <= set(entry):
            raise ConfigError(f"{here}: expected {{name, joint, ...}}")
        sensors.append((str(entry["name"]), str(entry["joint"])))
        configs.append(None if set(entry) == {"name", "joint"} else
                       wrench_sensor_from_mapping(entry, here))
    return sensors, configs


def force_sensor_frames(robot: MechanismSource) -> list[tuple[str, str]]:
    """(name, reading frame) of each force/torque sensor in the robot's ``plant`` YAML, in
    the order of ``Measurement.wrench`` (without building the plant)."""
    section = robot.plant_section.get("sensors")
    if not isinstance(section, dict) or "force_torque" not in section:
        return []
    sensors, configs = _force_sensors(section["force_torque"],
                                      f"{robot.name}.plant.sensors.force_torque")
    return [(name, joint if config is None else config.frame)
            for (name, joint), config in zip(sensors, configs)]


def build_parts(mechanism: Mechanism, section: dict[str, Any], where: str) -> PlantParts:
    """The parts the ``plant`` section declares, validated against the mechanism."""
    n = len(mechanism.actuator_names)
    joint_units = tuple("m" if k == "prismatic" else "rad" for k in mechanism.joint_kinds())
    actuator_units = mechanism.actuator_units
    if "actuators" not in section:
        raise ConfigError(f"{where}.actuators: missing")
    sensors = _mapping(section, "sensors", where)
    if "encoder" not in sensors:
        raise ConfigError(f"{where}.sensors.encoder: missing")
    parts = PlantParts(
        actuators=actuator_groups(section["actuators"], f"{where}.actuators", mechanism),
        encoder=Encoder.from_config(grouped_encoder(sensors["encoder"],
                                                    f"{where}.sensors.encoder", mechanism)),
    )
    speed_unit = SPEED_UNITS[_uniform(actuator_units, "a drive's velocity",
                                      f"{where}.sensors")] \
        if "drive_velocity" in sensors else "m/s"
    for key, unit in (("drive_velocity", speed_unit), ("drive_current", "A")):
        if key in sensors:
            config = drive_signal_from_mapping(_mapping(sensors, key, f"{where}.sensors"),
                                               f"{where}.sensors.{key}", n, unit)
            setattr(parts, key, DriveSignal.from_config(config))
    if "force_torque" in sensors:
        parts.force_sensors, parts.sensor_configs = _force_sensors(
            sensors["force_torque"], f"{where}.sensors.force_torque")
    if "friction" in section:
        unit = _uniform(joint_units, "friction", f"{where}.friction")
        parts.friction = LuGreFriction(friction_from_mapping(
            _mapping(section, "friction", where), f"{where}.friction", n, EFFORT_UNITS[unit],
            SPEED_UNITS[unit], unit))
    if "transmission" in section:
        data = _mapping(section, "transmission", where)
        side = data.get("encoder_on", "motor")
        if side not in ("motor", "joint"):
            raise ConfigError(f"{where}.transmission.encoder_on: expected motor or joint, got "
                              f"{side!r}")
        unit = _uniform(joint_units, "a transmission", f"{where}.transmission")
        parts.transmission = CompliantTransmission(transmission_from_mapping(
            data, f"{where}.transmission", n, unit))
        parts.encoder_on_motor = side == "motor"
    if "ratings" in section:
        parts.ratings = RatingsMonitor(grouped_ratings(section["ratings"], f"{where}.ratings",
                                                       mechanism), mechanism.actuator_names)
    if "environment" in section:
        environment = environment_from_mapping(_mapping(section, "environment", where),
                                               f"{where}.environment")
        parts.wrenches = [(w.frame, w.axes, w.source) for w in environment.wrenches]
        parts.contacts = list(environment.contacts)
    return parts


def build_plant(robot: MechanismSource) -> ClosedChainPlant:
    """The robot's one plant: its mechanism assembled with the parts of its ``plant`` YAML.

    Raises:
        ConfigError: A malformed or unknown part, an unknown key (`check_plant_keys`), or a
            part that does not fit the mechanism.
    """
    where = f"{robot.name}.plant"
    section = robot.plant_section
    check_plant_keys(section, where)
    mechanism = robot.mechanism()
    integrator = IntegratorConfig.from_mapping(_mapping(section, "integrator", where),
                                               f"{where}.integrator")
    return ClosedChainPlant(mechanism, build_parts(mechanism, section, where), integrator)
