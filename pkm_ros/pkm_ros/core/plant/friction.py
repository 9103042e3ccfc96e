"""LuGre friction per actuator (Canudas de Wit, Olsson, Astrom, Lischinsky 1995).

A bristle state z per joint carries the presliding (stiction) behaviour:
    g(v)  = Fc + (Fs - Fc) exp(-(v / vs)^2)          Stribeck curve [N or N*m]
    dz/dt = v - sigma0 |v| z / g(v)                  bristle deflection [m or rad]
    F     = -(sigma0 z + sigma1 dz/dt + sigma2 v)    friction effort on the joint [N or N*m]
F is continuous in v (no sign(v) jump at rest), so the integrator stays well-posed, and a load
below the static level Fs is held by the bristle spring with no creep: at rest dz/dt = 0.

Discretisation: with v held over a step h the bristle ODE is linear in z with the rate
a = sigma0 |v| / g(v) [1/s], so it is solved exactly:
    z(h) = z0 exp(-a h) + v h (1 - exp(-a h)) / (a h)
which relaxes z to z_ss = v / a = sign(v) g(v) / sigma0 and reduces to z0 + v h at a = 0 (no
division by v). z(h) is a convex combination of z0 and z_ss, so |z| <= Fs / sigma0 holds at
every step if it holds at the start (reset gives z = 0).

Stability in the plant's split (z advanced exactly with v held, F evaluated in the explicit
multibody stages): at rest the joint sits on the bristle spring sigma0, which the split
integrates like a Stoermer-Verlet step (stable for h sqrt(sigma0 / J) < 2), and -dF/dv at a
fixed z, at most `LuGreFriction.damping_bound`, is a real mode of the explicit stages;
`LuGreFriction.stiffness_bound` gives both rates for a joint inertia J.

YAML (``friction_from_mapping``), one number or one per actuator, e.g. for prismatic joints::

    coulomb:           {value: 1.0,    unit: N,       source: "..."}   # Fc > 0
    static:            {value: 1.5,    unit: N,       source: "..."}   # Fs >= Fc
    stribeck_velocity: {value: 0.001,  unit: "m/s",   source: "..."}   # vs > 0
    viscous:           {value: 0.4,    unit: "N*s/m", source: "..."}   # sigma2 >= 0
    bristle_stiffness: {value: 1.0e5,  unit: "N/m",   source: "..."}   # sigma0 > 0
    bristle_damping:   {value: 316.2,  unit: "N*s/m", source: "..."}   # sigma1 >= 0

(revolute joints: N*m, rad/s, N*m*s/rad, N*m/rad).

Position- and direction-dependent Coulomb level (an identified friction table, e.g. seed 003's
two straight lines per motor, one per direction of motion). Instead of ``coulomb`` and
``static`` the mapping then gives::

    coulomb_positive:        {value: 0.15,   unit: "N*m",     source: "..."}  # level at q0, v >= 0
    coulomb_negative:        {value: 0.10,   unit: "N*m",     source: "..."}  # level at q0, v < 0
    coulomb_slope_positive:  {value: 0.113,  unit: "N*m/rad", source: "..."}  # d level / dq, v >= 0
    coulomb_slope_negative:  {value: -0.129, unit: "N*m/rad", source: "..."}  # d level / dq, v < 0
    coulomb_position_offset: {value: 0.47,   unit: rad,       source: "..."}  # q0 (default 0)
    coulomb_min:             {value: 0.02,   unit: "N*m",     source: "..."}  # level floor, > 0
    coulomb_max:             {value: 0.50,   unit: "N*m",     source: "..."}  # level ceiling
    static_excess:           {value: 0.05,   unit: "N*m",     source: "..."}  # Fs - Fc >= 0

so that Fc(q, v) = clip(coulomb_dir + coulomb_slope_dir (q - q0), coulomb_min, coulomb_max)
with dir the sign of v, and g(v) = Fc(q, v) + static_excess exp(-(v / vs)^2). The level enters
only through g, which the bristle rate divides |v| by: at v = 0 the rate is 0 whichever branch
is read, so the model stays continuous in v and well-posed at rest. The plant calls
`LuGreFriction.set_position` with the joint positions before each substep's `advance` and
`effort`; without a table the call changes nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError


@dataclass(frozen=True)
class FrictionConfig:
    """LuGre parameters per actuator, in the joint's units (built by `friction_from_mapping`,
    which validates them).

    Attributes:
        coulomb: Fc, > 0 [N or N*m].
        static: Fs, >= Fc [N or N*m].
        stribeck_velocity: vs, > 0 [m/s or rad/s].
        viscous: sigma2, >= 0 [N*s/m or N*m*s/rad].
        bristle_stiffness: sigma0, > 0 [N/m or N*m/rad].
        bristle_damping: sigma1, >= 0 [N*s/m or N*m*s/rad].
    """

    coulomb: np.ndarray
    static: np.ndarray
    stribeck_velocity: np.ndarray
    viscous: np.ndarray
    bristle_stiffness: np.ndarray
    bristle_damping: np.ndarray
    table: CoulombTable | None = None


@dataclass(frozen=True)
class CoulombTable:
    """A Coulomb level depending on the joint position and the direction of motion.

    With a table, `FrictionConfig.coulomb` holds its floor ``minimum`` and `FrictionConfig.static`
    the floor plus the static excess (Fs - Fc), so the bounds derived from them stay valid.

    Attributes:
        positive: Level at q0 for v >= 0 [N or N*m].
        negative: Level at q0 for v < 0 [N or N*m].
        slope_positive: d level / dq for v >= 0 [N/m or N*m/rad].
        slope_negative: d level / dq for v < 0 [N/m or N*m/rad].
        position_offset: q0 [m or rad].
        minimum: Floor of the level, > 0 [N or N*m].
        maximum: Ceiling of the level, >= minimum [N or N*m].
    """

    positive: np.ndarray
    negative: np.ndarray
    slope_positive: np.ndarray
    slope_negative: np.ndarray
    position_offset: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray


def friction_from_mapping(data: dict[str, Any], where: str, n: int, effort_unit: str,
                          speed_unit: str, position_unit: str) -> FrictionConfig:
    """Read and validate the LuGre parameters of ``n`` actuators.

    Args:
        data: The friction mapping (keys in the module docstring).
        where: Dotted path of ``data`` for error messages.
        n: Number of actuators.
        effort_unit: ``N`` or ``N*m``.
        speed_unit: ``m/s`` or ``rad/s``.
        position_unit: ``m`` or ``rad`` (builds ``N*s/m``, ``N/m``, ...).

    Raises:
        ConfigError: A value is missing, non-finite, negative, has another unit or no source;
            Fc, vs or sigma0 is not > 0; or Fs < Fc (naming ``where.key``).
    """
    damping_unit = f"{effort_unit}*s/{position_unit}"
    if "coulomb_positive" in data:
        return _table_friction_from_mapping(data, where, n, effort_unit, speed_unit,
                                            position_unit)
    units = {"coulomb": effort_unit, "static": effort_unit, "stribeck_velocity": speed_unit,
             "viscous": damping_unit, "bristle_stiffness": f"{effort_unit}/{position_unit}",
             "bristle_damping": damping_unit}
    values = {key: physical_per_joint(data, key, unit, where, n) for key, unit in units.items()}
    # g(v) >= Fc bounds the bristle rate sigma0 |v| / g and -dF/dv: Fc = 0 has no bound.
    for key in ("coulomb", "stribeck_velocity", "bristle_stiffness"):
        if np.any(values[key] <= 0.0):
            raise ConfigError(f"{where}.{key}: values must be > 0, got {values[key]}")
    if np.any(values["static"] < values["coulomb"]):
        raise ConfigError(f"{where}.static: must be >= coulomb ({values['coulomb']}), "
                          f"got {values['static']}")
    return FrictionConfig(**values)


def _table_friction_from_mapping(data: dict[str, Any], where: str, n: int, effort_unit: str,
                                 speed_unit: str, position_unit: str) -> FrictionConfig:
    """The table form of `friction_from_mapping` (keys in the module docstring)."""
    for key in ("coulomb", "static"):
        if key in data:
            raise ConfigError(f"{where}.{key}: not allowed with a Coulomb table "
                              "(coulomb_positive ...): use coulomb_min/max and static_excess")
    damping_unit = f"{effort_unit}*s/{position_unit}"
    slope_unit = f"{effort_unit}/{position_unit}"
    units = {"coulomb_positive": effort_unit, "coulomb_negative": effort_unit,
             "coulomb_slope_positive": slope_unit, "coulomb_slope_negative": slope_unit,
             "coulomb_min": effort_unit, "coulomb_max": effort_unit,
             "static_excess": effort_unit, "stribeck_velocity": speed_unit,
             "viscous": damping_unit, "bristle_stiffness": slope_unit,
             "bristle_damping": damping_unit}
    signed = ("coulomb_positive", "coulomb_negative", "coulomb_slope_positive",
              "coulomb_slope_negative")
    values = {key: physical_per_joint(data, key, unit, where, n,
                                      minimum=None if key in signed else 0.0)
              for key, unit in units.items()}
    offset = physical_per_joint(data, "coulomb_position_offset", position_unit, where, n,
                                minimum=None, default=0.0)
    for key in ("coulomb_min", "stribeck_velocity", "bristle_stiffness"):
        if np.any(values[key] <= 0.0):
            raise ConfigError(f"{where}.{key}: values must be > 0, got {values[key]}")
    if np.any(values["coulomb_max"] < values["coulomb_min"]):
        raise ConfigError(f"{where}.coulomb_max: must be >= coulomb_min "
                          f"({values['coulomb_min']}), got {values['coulomb_max']}")
    table = CoulombTable(
        positive=values["coulomb_positive"], negative=values["coulomb_negative"],
        slope_positive=values["coulomb_slope_positive"],
        slope_negative=values["coulomb_slope_negative"], position_offset=offset,
        minimum=values["coulomb_min"], maximum=values["coulomb_max"])
    return FrictionConfig(
        coulomb=table.minimum, static=table.minimum + values["static_excess"],
        stribeck_velocity=values["stribeck_velocity"], viscous=values["viscous"],
        bristle_stiffness=values["bristle_stiffness"],
        bristle_damping=values["bristle_damping"], table=table)


class LuGreFriction:
    """LuGre friction of n actuators with its bristle state.

    Attributes:
        config: The parameters.
        bristle: Bristle deflections z [m or rad] (the state; written by `advance`).
    """

    def __init__(self, config: FrictionConfig) -> None:
        """Args:
            config: Validated parameters (see `friction_from_mapping`).
        """
        self.config = config
        c = config
        self._coulomb = c.coulomb
        self._drop = c.static - c.coulomb  # Fs - Fc [N or N*m]
        self._inv_stribeck = 1.0 / c.stribeck_velocity
        self._sigma0, self._sigma1, self._sigma2 = (c.bristle_stiffness, c.bristle_damping,
                                                     c.viscous)
        n = c.coulomb.size
        self.bristle = np.zeros(n)
        self._g = np.zeros(n)
        self._rate = np.zeros(n)
        self._decay = np.zeros(n)
        self._weight = np.zeros(n)
        self._work = np.zeros(n)
        self._positive = np.zeros(n, dtype=bool)
        self._effort = np.zeros(n)
        # with a table the level follows set_position; its floor bounds g from below
        self._level_positive = np.array(c.coulomb, dtype=float)
        self._level_negative = np.array(c.coulomb, dtype=float)
        self._level = np.array(c.coulomb, dtype=float)
        self._forward = np.zeros(n, dtype=bool)
        if c.table is not None:
            self.set_position(c.table.position_offset)
        # max_v |d(|v| / g(v))/dv| <= 1/Fc + (2/e) (Fs - Fc) / Fc^2, since g >= Fc and
        # 2 u^2 exp(-u^2) <= 2/e; with |sigma0 z| <= max g (Fs, or the table's ceiling plus
        # the static excess) this bounds sigma1 d(dz/dt)/dv.
        slope = 1.0 / c.coulomb + 2.0 / math.e * self._drop / c.coulomb**2
        peak = c.static if c.table is None else c.table.maximum + self._drop
        self._damping_bound = c.viscous + c.bristle_damping * (1.0 + peak * slope)
        self._damping_bound.flags.writeable = False

    def reset(self) -> None:
        """Relax the bristles (z = 0)."""
        self.bristle[:] = 0.0

    def set_position(self, position: np.ndarray) -> None:
        """Read the Coulomb table at the joint positions (no effect without a table).

        The levels hold until the next call; the plant calls it before each substep's
        `advance` and `effort` with the joint positions at the substep's start.

        Args:
            position: Joint positions q [m or rad], one per actuator.
        """
        table = self.config.table
        if table is None:
            return
        offset = np.subtract(position, table.position_offset, out=self._work)
        for level, base, slope in ((self._level_positive, table.positive, table.slope_positive),
                                   (self._level_negative, table.negative, table.slope_negative)):
            np.multiply(offset, slope, out=level)
            level += base
            np.clip(level, table.minimum, table.maximum, out=level)

    def coulomb_level(self, velocity: np.ndarray) -> np.ndarray:
        """Fc at the last `set_position` for the direction of ``velocity`` (v >= 0 reads the
        positive branch) [N or N*m] (a view overwritten by the next call)."""
        if self.config.table is None:
            return self._coulomb
        np.greater_equal(velocity, 0.0, out=self._forward)
        np.copyto(self._level, self._level_negative)
        np.copyto(self._level, self._level_positive, where=self._forward)
        return self._level

    def _stribeck_and_rate(self, velocity: np.ndarray) -> None:
        """g(v) into ``_g`` and the bristle rate sigma0 |v| / g(v) [1/s] into ``_rate``."""
        g, rate = self._g, self._rate
        np.multiply(velocity, self._inv_stribeck, out=g)
        np.square(g, out=g)
        np.negative(g, out=g)
        np.exp(g, out=g)
        g *= self._drop
        g += self.coulomb_level(velocity)
        np.abs(velocity, out=rate)
        rate *= self._sigma0
        rate /= g

    def advance(self, velocity: np.ndarray, dt_s: float) -> None:
        """Advance the bristles exactly over ``dt_s`` with ``velocity`` held.

        Args:
            velocity: Joint velocities [m/s or rad/s], held over the step.
            dt_s: Step length [s], > 0.
        """
        if not dt_s > 0.0:
            raise ConfigError(f"friction step must be > 0 s, got {dt_s}")
        self._stribeck_and_rate(velocity)
        x, decay, weight = self._rate, self._decay, self._weight
        x *= dt_s  # a h [-]
        np.negative(x, out=decay)
        np.exp(decay, out=decay)
        # (1 - exp(-a h)) / (a h) by expm1, accurate for small a h, and 1 at a = 0
        np.negative(x, out=self._work)
        np.expm1(self._work, out=self._work)
        np.negative(self._work, out=self._work)
        np.greater(x, 0.0, out=self._positive)
        weight.fill(1.0)
        np.divide(self._work, x, out=weight, where=self._positive)
        weight *= velocity
        weight *= dt_s
        self.bristle *= decay
        self.bristle += weight

    def effort(self, velocity: np.ndarray) -> np.ndarray:
        """Friction effort on the joints at the current bristle state (a view overwritten by
        the next call).

        Args:
            velocity: Joint velocities [m/s or rad/s].

        Returns:
            F = -(sigma0 z + sigma1 dz/dt + sigma2 v) [N or N*m].
        """
        self._stribeck_and_rate(velocity)
        z, work, effort = self.bristle, self._work, self._effort
        np.multiply(self._rate, z, out=work)
        np.subtract(velocity, work, out=work)  # dz/dt
        work *= self._sigma1
        np.multiply(z, self._sigma0, out=effort)
        effort += work
        np.multiply(velocity, self._sigma2, out=work)
        effort += work
        np.negative(effort, out=effort)
        return effort

    def damping_bound(self) -> np.ndarray:
        """Upper bound of -dF/dv (at a fixed bristle state) over every reachable state
        |z| <= Fs / sigma0 and every velocity [N*s/m or N*m*s/rad] (read-only).

        -dF/dv = sigma2 + sigma1 (1 - sigma0 z d(|v| / g)/dv) lies in [sigma2 + sigma1 (1 -
        Fs s), sigma2 + sigma1 (1 + Fs s)] with s = max |d(|v| / g)/dv|, so the bound also
        bounds |dF/dv|.
        """
        return self._damping_bound

    def stiffness_bound(self, joint_inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Presliding mode of the joint on its bristles, for the integrator stability check.

        Args:
            joint_inertia: Smallest inertia seen at each joint [kg or kg*m^2].

        Returns:
            omega = sqrt(sigma0 / J) [1/s] and the damping rate damping_bound / J [1/s].
        """
        joint_inertia = np.asarray(joint_inertia, dtype=float)
        return (np.sqrt(self._sigma0 / joint_inertia), self._damping_bound / joint_inertia)
