"""External wrenches on the robot (e.g. a cutting force) and its contacts (a sphere).

A wrench w = (fx, fy, fz, mx, my, mz) [N, N*m] acts at the origin of a named Pinocchio frame,
with its components along the ``world`` axes or the frame's own (``local``) axes. A source
gives w(t):
    constant:  w(t) = w0
    periodic:  w_i(t) = offset_i + amplitude_i sin(2 pi f_i t + phase_i)
    table:     linear interpolation in rows (t_k, w_k), t strictly increasing; the first and
               last rows are held before and after the table.

YAML (``environment_from_mapping``)::

    environment:
      wrenches:
        - frame: tool
          axes: world                 # world | local; default world
          type: periodic
          offset:    {value: [0, 0, -50, 0, 0, 0], unit: "N, N*m", source: "..."}
          amplitude: {value: [0, 0, 10, 0, 0, 0],  unit: "N, N*m", source: "..."}
          frequency: {value: 400.0, unit: Hz,  source: "..."}   # one, or one per component
          phase:     {value: 0.0,   unit: rad, source: "..."}   # one, or one per component
        - frame: tool
          type: constant
          wrench: {value: [0, 0, -20, 0, 0, 0], unit: "N, N*m", source: "..."}
        - frame: tool
          type: table
          rows:                       # [t, fx, fy, fz, mx, my, mz] per row
            value: [[0.0, 0, 0, 0, 0, 0, 0], [0.1, 0, 0, -80, 0, 0, 0]]
            unit: "s, N, N*m"
            source: "..."
      contacts: [{type: sphere, ...}]   # core/plant/contact.py

The frame's existence is checked by the plant against its Pinocchio model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError

WRENCH_UNIT = "N, N*m"
TABLE_UNIT = "s, N, N*m"
AXES = ("world", "local")
# keys each source type reads, besides frame, axes and type
SOURCE_KEYS = {"constant": ("wrench",), "periodic": ("offset", "amplitude", "frequency", "phase"),
               "table": ("rows",)}


class WrenchSource(Protocol):
    """Anything giving the wrench at a time."""

    def wrench(self, t_s: float) -> np.ndarray:
        """The wrench (fx, fy, fz, mx, my, mz) [N, N*m] at ``t_s`` (a reused view)."""
        ...


def _six(values: np.ndarray, where: str, key: str) -> np.ndarray:
    """``values`` as a read-only float array of 6 finite numbers, or a ConfigError."""
    array = np.array(values, dtype=float)
    if array.shape != (6,) or not np.all(np.isfinite(array)):
        raise ConfigError(f"{where}.{key}: expected 6 finite values (fx, fy, fz, mx, my, mz), "
                          f"got {values!r}")
    array.flags.writeable = False
    return array


class ConstantWrench:
    """w(t) = w0."""

    def __init__(self, wrench: np.ndarray, *, where: str = "wrench") -> None:
        """Args:
            wrench: w0 [N, N*m], 6 values.
            where: Dotted path for error messages.
        """
        self.value = _six(wrench, where, "wrench")
        self._out = np.zeros(6)

    def wrench(self, t_s: float) -> np.ndarray:
        """w0 [N, N*m] (a view overwritten by the next call)."""
        self._out[:] = self.value
        return self._out


class PeriodicWrench:
    """w_i(t) = offset_i + amplitude_i sin(2 pi f_i t + phase_i)."""

    def __init__(self, offset: np.ndarray, amplitude: np.ndarray, frequency_hz: np.ndarray,
                 phase_rad: np.ndarray, *, where: str = "wrench") -> None:
        """Args:
            offset: Mean wrench [N, N*m], 6 values.
            amplitude: Amplitude per component [N, N*m], 6 values (signed).
            frequency_hz: f per component, >= 0 [Hz], 6 values.
            phase_rad: Phase per component [rad], 6 values.
            where: Dotted path for error messages.
        """
        self.offset = _six(offset, where, "offset")
        self.amplitude = _six(amplitude, where, "amplitude")
        self.frequency_hz = _six(frequency_hz, where, "frequency")
        self.phase_rad = _six(phase_rad, where, "phase")
        if np.any(self.frequency_hz < 0.0):
            raise ConfigError(f"{where}.frequency: values must be >= 0, got {frequency_hz}")
        self._omega = 2.0 * np.pi * self.frequency_hz  # [rad/s]
        self._out = np.zeros(6)

    def wrench(self, t_s: float) -> np.ndarray:
        """w(t_s) [N, N*m] (a view overwritten by the next call)."""
        out = self._out
        np.multiply(self._omega, t_s, out=out)
        out += self.phase_rad
        np.sin(out, out=out)
        out *= self.amplitude
        out += self.offset
        return out


class TableWrench:
    """Piecewise-linear w(t) through rows (t_k, w_k); end rows held outside the table."""

    def __init__(self, times_s: np.ndarray, rows: np.ndarray, *, where: str = "wrench") -> None:
        """Args:
            times_s: t_k, at least 2, finite and strictly increasing [s].
            rows: w_k [N, N*m], shape (len(times_s), 6).
            where: Dotted path for error messages.
        """
        times = np.array(times_s, dtype=float)
        values = np.array(rows, dtype=float)
        if times.ndim != 1 or times.size < 2 or values.shape != (times.size, 6):
            raise ConfigError(f"{where}.rows: expected at least 2 rows of [t, fx, fy, fz, mx, "
                              f"my, mz], got times {times.shape} and wrenches {values.shape}")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise ConfigError(f"{where}.rows: values must be finite")
        steps = np.diff(times)
        if np.any(steps <= 0.0):
            k = int(np.argmax(steps <= 0.0)) + 1
            raise ConfigError(f"{where}.rows: times must be strictly increasing, row {k} has "
                              f"t = {times[k]:g} s after {times[k - 1]:g} s")
        self.times_s, self.rows = times, values
        self._slopes = np.diff(values, axis=0) / steps[:, None]  # [N/s, N*m/s]
        for array in (self.times_s, self.rows, self._slopes):
            array.flags.writeable = False
        self._out = np.zeros(6)

    def wrench(self, t_s: float) -> np.ndarray:
        """w(t_s) [N, N*m] (a view overwritten by the next call)."""
        times, out = self.times_s, self._out
        if t_s <= times[0]:
            out[:] = self.rows[0]
        elif t_s >= times[-1]:
            out[:] = self.rows[-1]
        else:
            k = int(np.searchsorted(times, t_s, side="right")) - 1
            np.multiply(self._slopes[k], t_s - times[k], out=out)
            out += self.rows[k]
        return out


@dataclass(frozen=True)
class ExternalWrenchConfig:
    """One external wrench.

    Attributes:
        frame: Name of the Pinocchio frame at whose origin it acts.
        axes: ``world`` (components along the world axes) or ``local`` (the frame's axes).
        source: Gives w(t) [N, N*m].
    """

    frame: str
    axes: str
    source: WrenchSource


@dataclass(frozen=True)
class EnvironmentConfig:
    """Everything outside the robot acting on it.

    Attributes:
        wrenches: External wrenches, in YAML order.
        contacts: Contact objects (`pkm_ros.core.plant.contact.SphereContactConfig`).
    """

    wrenches: tuple[ExternalWrenchConfig, ...]
    contacts: tuple = ()


def _six_entry(data: dict[str, Any], key: str, where: str) -> np.ndarray:
    """A ``{value: [6 numbers], unit: "N, N*m", source}`` entry (no broadcast of one number)."""
    entry = data.get(key)
    if isinstance(entry, dict) and not (isinstance(entry.get("value"), list)
                                        and len(entry["value"]) == 6):
        raise ConfigError(f"{where}.{key}.value: expected 6 values (fx, fy, fz, mx, my, mz), "
                          f"got {entry.get('value')!r}")
    return physical_per_joint(data, key, WRENCH_UNIT, where, 6, minimum=None)


def _table(data: dict[str, Any], where: str) -> TableWrench:
    """The ``rows`` entry: ``{value: [[t, fx, fy, fz, mx, my, mz], ...], unit, source}``."""
    entry = data.get("rows")
    if not isinstance(entry, dict):
        raise ConfigError(f"{where}.rows: missing (expected {{value, unit, source}})")
    if entry.get("unit") != TABLE_UNIT:
        raise ConfigError(f"{where}.rows.unit: expected '{TABLE_UNIT}', got "
                          f"{entry.get('unit')!r}")
    if not str(entry.get("source", "")).strip():
        raise ConfigError(f"{where}.rows.source: every physical parameter needs a source")
    raw = entry.get("value")
    try:
        table = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}.rows.value: expected rows of 7 numbers "
                          "[t, fx, fy, fz, mx, my, mz]") from None
    if table.ndim != 2 or table.shape[1] != 7:
        raise ConfigError(f"{where}.rows.value: expected rows of 7 numbers "
                          f"[t, fx, fy, fz, mx, my, mz], got shape {table.shape}")
    return TableWrench(table[:, 0], table[:, 1:], where=where)


def _wrench(data: Any, where: str) -> ExternalWrenchConfig:
    """One entry of ``wrenches``."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping, got {data!r}")
    kind = data.get("type")
    if kind not in SOURCE_KEYS:
        raise ConfigError(f"{where}.type: expected one of {', '.join(SOURCE_KEYS)}, "
                          f"got {kind!r}")
    for key in data:
        if key not in ("frame", "axes", "type", *SOURCE_KEYS[kind]):
            raise ConfigError(f"{where}.{key}: unknown key for a {kind} wrench (known: frame, "
                              f"axes, type, {', '.join(SOURCE_KEYS[kind])})")
    frame = data.get("frame")
    if not isinstance(frame, str) or not frame.strip():
        raise ConfigError(f"{where}.frame: expected a frame name, got {frame!r}")
    axes = data.get("axes", "world")
    if axes not in AXES:
        raise ConfigError(f"{where}.axes: expected world or local, got {axes!r}")
    source: WrenchSource
    if kind == "constant":
        source = ConstantWrench(_six_entry(data, "wrench", where), where=where)
    elif kind == "periodic":
        source = PeriodicWrench(
            _six_entry(data, "offset", where), _six_entry(data, "amplitude", where),
            physical_per_joint(data, "frequency", "Hz", where, 6),
            physical_per_joint(data, "phase", "rad", where, 6, minimum=None), where=where)
    else:
        source = _table(data, where)
    return ExternalWrenchConfig(frame=frame, axes=axes, source=source)


def environment_from_mapping(data: dict[str, Any], where: str) -> EnvironmentConfig:
    """Read the ``environment`` mapping (keys in the module docstring).

    Args:
        data: The environment mapping; ``wrenches`` and ``contacts`` may be absent.
        where: Dotted path of ``data`` for error messages.

    Raises:
        ConfigError: Unknown key, source type or axes; a wrench of other than 6 values; table
            times not strictly increasing; a wrong unit or missing source; a contact of another
            type than sphere, or a malformed one.
    """
    for key in data:
        if key not in ("wrenches", "contacts"):
            raise ConfigError(f"{where}.{key}: unknown key (known: wrenches, contacts)")
    lists = {key: [] if data.get(key) is None else data[key] for key in ("wrenches", "contacts")}
    for key, value in lists.items():
        if not isinstance(value, list):
            raise ConfigError(f"{where}.{key}: expected a list, got {value!r}")
    from pkm_ros.core.plant.contact import contact_from_mapping

    contacts = []
    for i, contact in enumerate(lists["contacts"]):
        kind = contact.get("type") if isinstance(contact, dict) else contact
        if kind != "sphere":
            raise ConfigError(f"{where}.contacts[{i}].type: expected sphere, got {kind!r}")
        contacts.append(contact_from_mapping(contact, f"{where}.contacts[{i}]"))
    return EnvironmentConfig(wrenches=tuple(
        _wrench(entry, f"{where}.wrenches[{i}]") for i, entry in enumerate(lists["wrenches"])),
        contacts=tuple(contacts))
