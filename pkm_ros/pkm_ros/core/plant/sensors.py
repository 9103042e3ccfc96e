"""Sensor models."""

from __future__ import annotations

import numpy as np

from pkm_ros.core.errors import ConfigError


class Encoder:
    """Incremental encoder: position rounded to whole counts of ``resolution``."""

    def __init__(self, resolution: np.ndarray) -> None:
        """Args:
            resolution: One count per actuator [m/count or rad/count], > 0.
        """
        resolution = np.asarray(resolution, dtype=float)
        if np.any(~np.isfinite(resolution)) or np.any(resolution <= 0.0):
            raise ConfigError(f"encoder resolution must be finite and > 0, got {resolution}")
        self.resolution = resolution
        self._reading = np.zeros_like(resolution)

    def read(self, position: np.ndarray) -> np.ndarray:
        """Quantize ``position`` into the preallocated reading and return it."""
        np.divide(position, self.resolution, out=self._reading)
        np.rint(self._reading, out=self._reading)
        self._reading *= self.resolution
        return self._reading
