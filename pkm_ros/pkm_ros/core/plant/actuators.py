"""Actuator models: map a command to the joint effort, substep by substep."""

from __future__ import annotations

import numpy as np

from pkm_ros.core.errors import ConfigError


class ForceSource:
    """Ideal force (or torque) source with a symmetric saturation, e.g. a linear motor.

    The drive's current loop is taken as infinitely fast: effort = clip(u, -limit, limit).
    """

    command_kind = "force"
    stateless = True  # effort depends on u only: the plant evaluates it once per period

    def __init__(self, limit: np.ndarray, command_kind: str = "force") -> None:
        """Args:
            limit: Peak effort per actuator [N or N*m], > 0.
            command_kind: ``force`` or ``torque`` (only names the command topic).
        """
        limit = np.asarray(limit, dtype=float)
        if np.any(~np.isfinite(limit)) or np.any(limit <= 0.0):
            raise ConfigError(f"actuator effort limit must be finite and > 0, got {limit}")
        self.limit = limit
        self.command_kind = command_kind
        self._effort = np.zeros_like(limit)

    def reset(self) -> None:
        """Forget the last applied effort."""
        self._effort[:] = 0.0

    def substep(self, u: np.ndarray, position: np.ndarray, velocity: np.ndarray,
                dt_s: float) -> np.ndarray:
        """Return the saturated effort for this substep (a view reused every call)."""
        np.clip(u, -self.limit, self.limit, out=self._effort)
        return self._effort
