"""Sensor models: incremental encoders and a drive's velocity or current measurement.

Noise comes from a `numpy.random.Generator` (PCG64) owned by each sensor and seeded from its
configuration, so runs are reproducible; ``reset()`` reseeds. Give every sensor of a plant its
own seed: two sensors with one seed draw the same sequence.

Encoder YAML (``encoder_from_mapping``), one number or one per actuator; either the
resolution itself::

    resolution: {value: 3.0680e-7, unit: rad, source: "..."}      # [rad or m per count]

or the scale's periods and the interpolation factor of the drive (x4 for plain quadrature
decoding of square-wave signals, up to x4096 or more for interpolated sin/cos signals), from
which resolution = (2 pi rad or 1 m) / (periods * interpolation)::

    periods:       {value: 5000, unit: "1/rev", source: "..."}   # rotary: per rev; linear: "1/m"
    interpolation: {value: 4096, unit: "1",     source: "..."}   # counts per period

and, optionally::

    noise_counts:  {value: 0.5, unit: "1", source: "..."}   # RMS Gaussian noise [counts]; 0
    seed: 7                                                 # plain integer; default 0

Drive signal YAML (``drive_signal_from_mapping``), all keys optional, in the signal's unit::

    resolution: {value: 1.0e-3, unit: A, source: "..."}   # absent: not quantized
    noise:      {value: 2.0e-3, unit: A, source: "..."}   # RMS; absent: 0
    seed: 11
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError

# the scale's periods per revolution or per metre, and the unit of one of them
PERIOD_UNITS = {"rad": ("1/rev", 2.0 * math.pi), "m": ("1/m", 1.0)}


def _seed(data: dict[str, Any], where: str) -> int:
    """The plain integer ``seed`` (default 0), >= 0."""
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"{where}.seed: expected an integer >= 0, got {seed!r}")
    return seed


def _refuse_unknown(data: dict[str, Any], known: tuple[str, ...], where: str) -> None:
    for key in data:
        if key not in known:
            raise ConfigError(f"{where}.{key}: unknown key (known: {', '.join(known)})")


def _noise_generator(seed: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(seed))


def _per_signal(value: float | np.ndarray, what: str, *, zero: bool,
                n: int | None = None) -> np.ndarray:
    """``value`` as finite floats > 0 (>= 0 if ``zero``), broadcast to n values if n is
    given."""
    array = np.array(value, dtype=float)
    if n is not None:
        try:
            array = np.broadcast_to(array, (n,)).copy()
        except ValueError:
            raise ConfigError(f"{what}: expected 1 or {n} values, got {value!r}") from None
    if np.any(~np.isfinite(array)) or np.any(array < 0.0 if zero else array <= 0.0):
        raise ConfigError(f"{what} must be finite and {'>=' if zero else '>'} 0, got {value}")
    return array


@dataclass(frozen=True)
class EncoderConfig:
    """Encoder settings per actuator (built by `encoder_from_mapping`).

    Attributes:
        resolution: One count [rad or m], > 0.
        noise_counts: RMS Gaussian noise added before rounding [counts], >= 0.
        seed: Seed of the noise generator.
    """

    resolution: np.ndarray
    noise_counts: np.ndarray
    seed: int


def encoder_from_mapping(data: dict[str, Any], where: str, n: int,
                         position_unit: str) -> EncoderConfig:
    """Read and validate the encoders of ``n`` actuators.

    Args:
        data: The encoder mapping (keys in the module docstring).
        where: Dotted path of ``data`` for error messages.
        n: Number of actuators.
        position_unit: ``rad`` (rotary, periods per rev) or ``m`` (linear, periods per metre).

    Raises:
        ConfigError: Both or neither of ``resolution`` and ``periods``; ``periods`` without
            ``interpolation``; a value not finite and > 0 (noise: >= 0); a wrong unit, a
            missing source, an unknown key or a bad seed (naming ``where.key``).
    """
    if position_unit not in PERIOD_UNITS:
        raise ConfigError(f"{where}: position unit must be m or rad, got {position_unit!r}")
    _refuse_unknown(data, ("resolution", "periods", "interpolation", "noise_counts", "seed"),
                    where)
    if ("resolution" in data) == ("periods" in data):
        raise ConfigError(f"{where}: give either resolution or periods with interpolation")
    if "resolution" in data:
        if "interpolation" in data:
            raise ConfigError(f"{where}.interpolation: only with periods, not with resolution")
        resolution = physical_per_joint(data, "resolution", position_unit, where, n)
        if np.any(resolution <= 0.0):
            raise ConfigError(f"{where}.resolution: values must be > 0, got {resolution}")
    else:
        period_unit, per = PERIOD_UNITS[position_unit]
        factors = {key: physical_per_joint(data, key, unit, where, n)
                   for key, unit in (("periods", period_unit), ("interpolation", "1"))}
        for key, value in factors.items():
            if np.any(value <= 0.0):
                raise ConfigError(f"{where}.{key}: values must be > 0, got {value}")
        resolution = per / (factors["periods"] * factors["interpolation"])
    noise = physical_per_joint(data, "noise_counts", "1", where, n, default=0.0)
    return EncoderConfig(resolution=resolution, noise_counts=noise, seed=_seed(data, where))


class Encoder:
    """Incremental encoder: position rounded to whole counts of ``resolution``, optionally
    with Gaussian noise of ``noise_counts`` counts RMS added before rounding."""

    def __init__(self, resolution: np.ndarray, *, noise_counts: float | np.ndarray = 0.0,
                 seed: int = 0) -> None:
        """Args:
            resolution: One count per actuator [m/count or rad/count], > 0.
            noise_counts: RMS noise [counts], >= 0, one for all or one per actuator.
            seed: Seed of the encoder's own PCG64 generator.
        """
        resolution = np.asarray(resolution, dtype=float)
        if np.any(~np.isfinite(resolution)) or np.any(resolution <= 0.0):
            raise ConfigError(f"encoder resolution must be finite and > 0, got {resolution}")
        self.resolution = resolution
        self.noise_counts = _per_signal(noise_counts, "encoder noise_counts", zero=True,
                                        n=resolution.size)
        self.seed = seed
        self._noisy = bool(np.any(self.noise_counts > 0.0))
        self._rng = _noise_generator(seed)
        self._noise = np.zeros_like(resolution)
        self._reading = np.zeros_like(resolution)

    @classmethod
    def from_config(cls, config: EncoderConfig) -> Encoder:
        """The encoder of `encoder_from_mapping`'s settings."""
        return cls(config.resolution, noise_counts=config.noise_counts, seed=config.seed)

    def reset(self) -> None:
        """Reseed the noise generator (a new run reads the same noise again)."""
        self._rng = _noise_generator(self.seed)

    def read(self, position: np.ndarray) -> np.ndarray:
        """Quantize ``position`` into the preallocated reading and return it (a view
        overwritten by the next call) [m or rad]."""
        np.divide(position, self.resolution, out=self._reading)
        if self._noisy:
            self._rng.standard_normal(out=self._noise)
            self._noise *= self.noise_counts
            self._reading += self._noise
        np.rint(self._reading, out=self._reading)
        self._reading *= self.resolution
        return self._reading


@dataclass(frozen=True)
class DriveSignalConfig:
    """Settings of a drive's measurement of n signals (built by `drive_signal_from_mapping`).

    Attributes:
        resolution: Quantum per actuator, > 0 [signal unit]; None: not quantized.
        noise: RMS Gaussian noise per actuator, >= 0 [signal unit].
        seed: Seed of the noise generator.
    """

    resolution: np.ndarray | None
    noise: np.ndarray
    seed: int


def drive_signal_from_mapping(data: dict[str, Any], where: str, n: int,
                              unit: str) -> DriveSignalConfig:
    """Read and validate a drive measurement of ``n`` signals in ``unit`` (e.g. ``A``,
    ``rad/s``, ``m/s``).

    Raises:
        ConfigError: A resolution not finite and > 0, a noise not finite and >= 0, a wrong
            unit, a missing source, an unknown key or a bad seed (naming ``where.key``).
    """
    _refuse_unknown(data, ("resolution", "noise", "seed"), where)
    resolution = None
    if "resolution" in data:
        resolution = physical_per_joint(data, "resolution", unit, where, n)
        if np.any(resolution <= 0.0):
            raise ConfigError(f"{where}.resolution: values must be > 0, got {resolution}")
    noise = physical_per_joint(data, "noise", unit, where, n, default=0.0)
    return DriveSignalConfig(resolution=resolution, noise=noise, seed=_seed(data, where))


class DriveSignal:
    """A drive's measurement of a velocity or current: exact, or with Gaussian noise of RMS
    ``noise`` added and then quantized to ``resolution``."""

    def __init__(self, resolution: float | np.ndarray | None = None,
                 noise: float | np.ndarray = 0.0, seed: int = 0, *,
                 n: int | None = None) -> None:
        """Args:
            resolution: Quantum [signal unit], > 0, one or one per signal; None: exact.
            noise: RMS noise [signal unit], >= 0, one or one per signal.
            seed: Seed of the signal's own PCG64 generator.
            n: Number of signals, to preallocate the buffers here; None: they are sized at
                the first `read` (its only allocation) and kept.
        """
        self.resolution = None if resolution is None else _per_signal(
            resolution, "drive signal resolution", zero=False, n=n)
        self.noise = _per_signal(noise, "drive signal noise", zero=True, n=n)
        self.seed = seed
        self._noisy = bool(np.any(self.noise > 0.0))
        self._rng = _noise_generator(seed)
        self._noise = self._reading = np.zeros(0)
        if n is not None:
            self._allocate(n)

    @classmethod
    def from_config(cls, config: DriveSignalConfig) -> DriveSignal:
        """The signal of `drive_signal_from_mapping`'s settings."""
        return cls(config.resolution, config.noise, config.seed, n=config.noise.size)

    def _allocate(self, n: int) -> None:
        for array, what in ((self.resolution, "resolution"), (self.noise, "noise")):
            if array is not None and array.size not in (1, n):
                raise ConfigError(f"drive signal {what}: {array.size} values for {n} signals")
        self._noise = np.zeros(n)
        self._reading = np.zeros(n)

    def reset(self) -> None:
        """Reseed the noise generator (a new run reads the same noise again)."""
        self._rng = _noise_generator(self.seed)

    def read(self, x: np.ndarray) -> np.ndarray:
        """Measure ``x`` into the preallocated reading and return it (a view overwritten by
        the next call) [signal unit]."""
        if self._reading.shape != x.shape:
            self._allocate(x.size)
        reading = self._reading
        reading[:] = x
        if self._noisy:
            self._rng.standard_normal(out=self._noise)
            self._noise *= self.noise
            reading += self._noise
        if self.resolution is not None:
            reading /= self.resolution
            np.rint(reading, out=reading)
            reading *= self.resolution
        return reading
