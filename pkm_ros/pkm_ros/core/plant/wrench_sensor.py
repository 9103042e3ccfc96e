"""Measurement side of a six-axis force/torque sensor: its frame, tare, noise, quantisation.

`pkm_ros.core.plant.force_sensor.JointWrenchSensors` gives the exact wrench w_j the parent
passes across a joint (joint frame, at the joint origin). A real sensor in that joint reports,
per sample:
    1. tare: the distal bodies' weight removed for the present orientation R_wj of the joint
       (a gravity-compensated tare, as a tilting table needs): with the distal mass m and
       centre of mass c (joint frame), at rest w_j = [-m R_wj^T g; -c x m R_wj^T g], so
           w_t = w_j + [m R_wj^T g; c x m R_wj^T g]
       is the wrench of everything but gravity (contact and inertia of the distal bodies);
    2. frame: w_t expressed in the sensor frame S (rotation R_js and origin p_js in the joint
       frame): f_s = R_js^T f_t,  m_s = R_js^T (m_t - p_js x f_t);
    3. noise: zero-mean Gaussian, standard deviation ``noise_force`` on each force axis and
       ``noise_moment`` on each moment axis, from a generator seeded by ``seed`` (reset
       restarts it, so runs are reproducible);
    4. quantisation: each force (moment) rounded to the nearest multiple of
       ``resolution_force`` (``resolution_moment``); 0 keeps the value.

YAML (``wrench_sensor_from_mapping``), an entry of ``plant.sensors.force_torque``::

    - name: wrist
      joint: table                 # the joint it sits in
      frame: table                 # frame the reading is expressed in (default: the joint's)
      tare: weight                 # weight (gravity-compensated) | none; default weight
      noise_force:       {value: 0.2,  unit: N,     source: "..."}  # optional, default 0
      noise_moment:      {value: 0.01, unit: "N*m", source: "..."}  # optional, default 0
      resolution_force:  {value: 0.05, unit: N,     source: "..."}  # optional, default 0
      resolution_moment: {value: 0.002, unit: "N*m", source: "..."} # optional, default 0
      seed: 3                      # optional, default 0
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from pkm_ros.core.config import physical
from pkm_ros.core.errors import ConfigError

SENSOR_KEYS = ("name", "joint", "frame", "tare", "noise_force", "noise_moment",
               "resolution_force", "resolution_moment", "seed")
TARE_MODES = ("weight", "none")


@dataclass(frozen=True)
class WrenchSensorConfig:
    """One sensor's measurement settings (SI).

    Attributes:
        name: Sensor name.
        joint: Joint it sits in.
        frame: Frame of the reading (the joint's own frame when equal to ``joint``).
        tare: Remove the distal weight (gravity-compensated) or not.
        noise_force_n: Standard deviation per force axis [N].
        noise_moment_n_m: Standard deviation per moment axis [N*m].
        resolution_force_n: Force quantum [N] (0: none).
        resolution_moment_n_m: Moment quantum [N*m] (0: none).
        seed: Noise generator seed.
    """

    name: str
    joint: str
    frame: str
    tare: bool
    noise_force_n: float = 0.0
    noise_moment_n_m: float = 0.0
    resolution_force_n: float = 0.0
    resolution_moment_n_m: float = 0.0
    seed: int = 0


def wrench_sensor_from_mapping(data: dict[str, Any], where: str) -> WrenchSensorConfig:
    """Read and validate one sensor entry (keys in the module docstring).

    Raises:
        ConfigError: An unknown key, a missing name or joint, an unknown tare mode, or a
            negative noise or resolution (naming ``where.key``).
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping")
    unknown = sorted(set(data) - set(SENSOR_KEYS))
    if unknown:
        raise ConfigError(f"{where}: unknown key '{unknown[0]}' (expected "
                          f"{', '.join(SENSOR_KEYS)})")
    names = {}
    for key in ("name", "joint"):
        value = data.get(key)
        if not isinstance(value, str) or not value:
            raise ConfigError(f"{where}.{key}: expected a name, got {value!r}")
        names[key] = value
    frame = data.get("frame", names["joint"])
    if not isinstance(frame, str) or not frame:
        raise ConfigError(f"{where}.frame: expected a frame name, got {frame!r}")
    tare = data.get("tare", "weight")
    if tare not in TARE_MODES:
        raise ConfigError(f"{where}.tare: expected one of {', '.join(TARE_MODES)}, got {tare!r}")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"{where}.seed: expected an integer >= 0, got {seed!r}")

    def optional(key: str, unit: str) -> float:
        if key not in data:
            return 0.0
        value = physical(data, key, unit, where)
        if value < 0.0:
            raise ConfigError(f"{where}.{key}: must be >= 0, got {value:g}")
        return value

    return WrenchSensorConfig(
        name=names["name"], joint=names["joint"], frame=frame, tare=tare == "weight",
        noise_force_n=optional("noise_force", "N"),
        noise_moment_n_m=optional("noise_moment", "N*m"),
        resolution_force_n=optional("resolution_force", "N"),
        resolution_moment_n_m=optional("resolution_moment", "N*m"), seed=seed)


def subtree_mass_com(model: pin.Model, data: pin.Data, joint_id: int) -> tuple[float, np.ndarray]:
    """Mass [kg] and centre of mass [m] (in the joint's frame) of every body distal of the
    joint (itself included), at the configuration ``data`` holds (after forwardKinematics)."""
    oMj = data.oMi[joint_id]
    mass, moment = 0.0, np.zeros(3)
    for j in model.subtrees[joint_id]:
        inertia = model.inertias[j]
        com_in_joint = oMj.actInv(data.oMi[j].act(inertia.lever))
        mass += inertia.mass
        moment += inertia.mass * com_in_joint
    return mass, (moment / mass if mass > 0.0 else moment)


class WrenchSensor:
    """Turns the exact joint wrench into the sensor's reading (tare, frame, noise, quanta).

    Attributes:
        config: The settings.
        reading: (fx, fy, fz, mx, my, mz) [N, N*m] in the sensor frame (a view overwritten
            by `read`).
    """

    def __init__(self, config: WrenchSensorConfig, sensor_in_joint: pin.SE3,
                 tare_mass_kg: float, tare_com_m: np.ndarray, gravity_m_s2: np.ndarray) -> None:
        """Args:
            config: Validated settings.
            sensor_in_joint: Placement of the sensor frame in the joint frame.
            tare_mass_kg: Distal mass m removed by the tare [kg] (`subtree_mass_com`).
            tare_com_m: Its centre of mass c in the joint frame [m].
            gravity_m_s2: Gravity vector g in the world [m/s^2].
        """
        self.config = config
        self._R = np.array(sensor_in_joint.rotation)
        self._p = np.array(sensor_in_joint.translation)
        self._m = float(tare_mass_kg) if config.tare else 0.0
        self._c = np.asarray(tare_com_m, dtype=float).copy()
        self._g = np.asarray(gravity_m_s2, dtype=float).copy()
        self._std = np.array([config.noise_force_n] * 3 + [config.noise_moment_n_m] * 3)
        self._noisy = bool(np.any(self._std > 0.0))
        self._quantum = np.array([config.resolution_force_n] * 3
                                 + [config.resolution_moment_n_m] * 3)
        self._quantised = self._quantum > 0.0
        self._rng = np.random.default_rng(config.seed)
        self._tared = np.zeros(6)
        self.reading = np.zeros(6)

    def reset(self) -> None:
        """Restart the noise generator from the seed."""
        self._rng = np.random.default_rng(self.config.seed)

    def tared(self, joint_wrench: np.ndarray, rotation_world_joint: np.ndarray) -> np.ndarray:
        """Step 1: the joint wrench without the distal weight (joint frame; a reused view).

        Args:
            joint_wrench: w_j (fx, fy, fz, mx, my, mz) [N, N*m], joint frame at its origin.
            rotation_world_joint: R_wj, the joint frame's orientation in the world.
        """
        out = self._tared
        weight = self._m * (np.asarray(rotation_world_joint).T @ self._g)  # m R^T g
        out[:3] = joint_wrench[:3] + weight
        out[3:] = joint_wrench[3:6] + np.cross(self._c, weight)
        return out

    def read(self, joint_wrench: np.ndarray, rotation_world_joint: np.ndarray) -> np.ndarray:
        """The sensor's reading for the exact joint wrench w_j at orientation R_wj (steps
        1-4 of the module docstring) [N, N*m] (a view overwritten by the next call)."""
        t = self.tared(joint_wrench, rotation_world_joint)
        out = self.reading
        out[:3] = self._R.T @ t[:3]
        out[3:] = self._R.T @ (t[3:] - np.cross(self._p, t[:3]))
        if self._noisy:
            out += self._std * self._rng.standard_normal(6)
        if np.any(self._quantised):
            q = self._quantum[self._quantised]
            out[self._quantised] = np.round(out[self._quantised] / q) * q
        return out
