"""Compliant contact of a tool-tip sphere (or point) with a spherical workpiece.

Penalty law (Hunt & Crossley 1975, linear in the penetration), per contact:
    r = tip centre - sphere centre,  rho = |r|,  n = r / rho      (outward normal)
    delta = R + r_t - rho                                        penetration [m]
    delta_dot = -n . v                                           penetration rate [m/s]
    f_n = max(0, k delta (1 + d delta_dot))                      normal force [N], delta > 0
    f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_eps^2)                  regularised Coulomb [N]
    f = f_n n + f_t  on the tool tip;  -f on the workpiece at the contact point c + R n
with v the tip's velocity relative to the workpiece point under it and v_t = v - (n . v) n.
Outside contact (delta <= 0) f = 0.

Energy: with U = k delta^2 / 2 (`SphereContact.potential_energy`) the tool's kinetic energy
plus U changes at the rate delta_dot (k delta - f_n) + f_t . v_t, which is -k d delta
delta_dot^2 <= 0 while f_n > 0, k delta delta_dot < 0 where the clip acts (f_n would be
negative only while separating fast, delta_dot < -1/d) and never positive from the friction
term: the law dissipates energy and never creates it.

YAML (``contact_from_mapping``), one entry of ``plant.environment.contacts``::

    - type: sphere
      body: table                  # frame the sphere is fixed to (its centre in that frame)
      tool: tool                   # frame whose origin is the tool tip's centre
      centre:      {value: [0.0, 0.0, -0.02755], unit: m,     source: "..."}
      radius:      {value: 0.150,  unit: m,     source: "..."}  # R > 0
      tool_radius: {value: 0.003,  unit: m,     source: "..."}  # r_t >= 0 (0: a point)
      stiffness:   {value: 1.0e5,  unit: N/m,   source: "..."}  # k > 0
      damping:     {value: 20.0,   unit: s/m,   source: "..."}  # d >= 0 (Hunt-Crossley)
      friction:    {value: 0.0,    unit: "1",   source: "..."}  # mu >= 0, optional (0)
      friction_velocity: {value: 1.0e-3, unit: m/s, source: "..."}  # v_eps > 0 (mu > 0)
      safety_limit: {value: 500.0, unit: N,     source: "..."}  # |f| above it stops the run
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import physical, physical_per_joint
from pkm_ros.core.errors import ConfigError, PkmError

CONTACT_KEYS = ("type", "body", "tool", "centre", "radius", "tool_radius", "stiffness",
                "damping", "friction", "friction_velocity", "safety_limit")


class ContactLimitError(PkmError):
    """A contact force exceeded its configured safety limit (the run stops with an event)."""


@dataclass(frozen=True)
class SphereContactConfig:
    """A spherical workpiece and the tool tip that touches it (SI).

    Attributes:
        body: Frame the sphere is fixed to.
        tool: Frame whose origin is the tool-tip centre.
        centre_m: Sphere centre in the ``body`` frame [m] (3).
        radius_m: R > 0 [m].
        tool_radius_m: r_t >= 0 [m] (0: a point tip).
        stiffness_n_m: k > 0 [N/m].
        damping_s_m: Hunt-Crossley d >= 0 [s/m].
        friction: Coulomb coefficient mu >= 0 [-].
        friction_velocity_m_s: Regularisation speed v_eps > 0 [m/s].
        safety_limit_n: Largest acceptable |f| [N].
    """

    body: str
    tool: str
    centre_m: np.ndarray
    radius_m: float
    tool_radius_m: float
    stiffness_n_m: float
    damping_s_m: float
    friction: float
    friction_velocity_m_s: float
    safety_limit_n: float


def contact_from_mapping(data: dict[str, Any], where: str) -> SphereContactConfig:
    """Read and validate one ``type: sphere`` contact (keys in the module docstring).

    Raises:
        ConfigError: An unknown key, another type, a missing or malformed value, a value
            without unit or source, or a value out of its range (naming ``where.key``).
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping")
    unknown = sorted(set(data) - set(CONTACT_KEYS))
    if unknown:
        raise ConfigError(f"{where}: unknown key '{unknown[0]}' (expected "
                          f"{', '.join(CONTACT_KEYS)})")
    if data.get("type") != "sphere":
        raise ConfigError(f"{where}.type: expected 'sphere', got {data.get('type')!r}")
    frames = {}
    for key in ("body", "tool"):
        value = data.get(key)
        if not isinstance(value, str) or not value:
            raise ConfigError(f"{where}.{key}: expected a frame name, got {value!r}")
        frames[key] = value

    def positive(key: str, unit: str) -> float:
        value = physical(data, key, unit, where)
        if not value > 0.0:
            raise ConfigError(f"{where}.{key}: must be > 0, got {value:g}")
        return value

    def non_negative(key: str, unit: str, default: float | None = None) -> float:
        if key not in data and default is not None:
            return default
        value = physical(data, key, unit, where)
        if value < 0.0:
            raise ConfigError(f"{where}.{key}: must be >= 0, got {value:g}")
        return value

    friction = non_negative("friction", "1", default=0.0)
    friction_velocity = positive("friction_velocity", "m/s") \
        if friction > 0.0 or "friction_velocity" in data else 1.0
    return SphereContactConfig(
        body=frames["body"], tool=frames["tool"],
        centre_m=physical_per_joint(data, "centre", "m", where, 3, minimum=None),
        radius_m=positive("radius", "m"), tool_radius_m=non_negative("tool_radius", "m"),
        stiffness_n_m=positive("stiffness", "N/m"), damping_s_m=non_negative("damping", "s/m"),
        friction=friction, friction_velocity_m_s=friction_velocity,
        safety_limit_n=positive("safety_limit", "N"))


class SphereContact:
    """The contact law of one sphere and tool tip, with its last force and contact point.

    Attributes:
        config: The parameters.
        point: Last contact point relative to the sphere centre, R n [m] (world axes; zero
            out of contact), where the reaction -f acts on the workpiece.
        peak_force_n: Largest |f| since the last `reset` or `check_limit` [N].
    """

    def __init__(self, config: SphereContactConfig) -> None:
        self.config = config
        self._reach = config.radius_m + config.tool_radius_m  # R + r_t [m]
        self._k, self._d = config.stiffness_n_m, config.damping_s_m
        self._mu, self._v_eps2 = config.friction, config.friction_velocity_m_s ** 2
        self._force = np.zeros(3)
        self.point = np.zeros(3)
        self.peak_force_n = 0.0

    def reset(self) -> None:
        """Forget the last force and the peak."""
        self._force[:] = 0.0
        self.point[:] = 0.0
        self.peak_force_n = 0.0

    def penetration(self, relative_position: np.ndarray) -> float:
        """delta = R + r_t - |r| [m] (> 0 in contact) for r = tip centre - sphere centre."""
        r = relative_position
        return self._reach - math.sqrt(float(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]))

    def check_start(self, relative_position: np.ndarray, where: str) -> None:
        """Refuse a start pose whose tool tip already penetrates the sphere.

        Raises:
            ConfigError: delta > 0 at the start (naming ``where.centre``).
        """
        delta = self.penetration(relative_position)
        if delta > 0.0:
            raise ConfigError(f"{where}.centre: the start pose's tool tip already penetrates "
                              f"the sphere by {1e3 * delta:.4g} mm (move the obstacle or "
                              "start the trajectory outside it)")

    def potential_energy(self, relative_position: np.ndarray) -> float:
        """U = k delta^2 / 2 [J] in contact, 0 outside (the law's conservative part)."""
        delta = self.penetration(relative_position)
        return 0.5 * self._k * delta * delta if delta > 0.0 else 0.0

    def force(self, relative_position: np.ndarray, relative_velocity: np.ndarray) -> np.ndarray:
        """Force on the tool tip [N] (world axes; a view overwritten by the next call).

        Args:
            relative_position: Tip centre minus sphere centre [m], world axes.
            relative_velocity: Tip velocity minus that of the workpiece point under it [m/s],
                world axes.
        """
        f = self._force
        rx, ry, rz = float(relative_position[0]), float(relative_position[1]), \
            float(relative_position[2])
        rho = math.sqrt(rx * rx + ry * ry + rz * rz)
        delta = self._reach - rho
        if delta <= 0.0 or rho == 0.0:
            f[:] = 0.0
            self.point[:] = 0.0
            return f
        nx, ny, nz = rx / rho, ry / rho, rz / rho
        vx, vy, vz = float(relative_velocity[0]), float(relative_velocity[1]), \
            float(relative_velocity[2])
        vn = nx * vx + ny * vy + nz * vz  # = -delta_dot
        fn = self._k * delta * (1.0 - self._d * vn)
        if fn < 0.0:
            fn = 0.0
        fx, fy, fz = fn * nx, fn * ny, fn * nz
        if self._mu > 0.0 and fn > 0.0:
            tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
            scale = -self._mu * fn / math.sqrt(tx * tx + ty * ty + tz * tz + self._v_eps2)
            fx, fy, fz = fx + scale * tx, fy + scale * ty, fz + scale * tz
        f[0], f[1], f[2] = fx, fy, fz
        radius = self.config.radius_m
        self.point[0], self.point[1], self.point[2] = radius * nx, radius * ny, radius * nz
        magnitude = math.sqrt(fx * fx + fy * fy + fz * fz)
        if magnitude > self.peak_force_n:
            self.peak_force_n = magnitude
        return f

    def check_limit(self) -> None:
        """Raise if |f| exceeded the safety limit since the last call (then restart the peak).

        Raises:
            ContactLimitError: The peak force is above ``safety_limit``.
        """
        peak, self.peak_force_n = self.peak_force_n, 0.0
        if peak > self.config.safety_limit_n:
            raise ContactLimitError(
                f"contact force {peak:.4g} N on the sphere of frame {self.config.body} exceeds "
                f"the safety limit {self.config.safety_limit_n:g} N")
