"""Velocity estimation from encoder positions (what a drive without a tachometer does)."""

from __future__ import annotations

import numpy as np


class BackwardDifference:
    """v_k = (q_k - q_{k-1}) / dt; zero on the first sample."""

    def __init__(self, n: int) -> None:
        self._previous = np.zeros(n)
        self._velocity = np.zeros(n)
        self._primed = False

    def reset(self) -> None:
        """Forget the previous sample."""
        self._primed = False
        self._velocity[:] = 0.0

    def update(self, position: np.ndarray, dt_s: float) -> np.ndarray:
        """Return the velocity estimate (a view reused every call)."""
        if self._primed:
            np.subtract(position, self._previous, out=self._velocity)
            self._velocity /= dt_s
        else:
            self._velocity[:] = 0.0
            self._primed = True
        self._previous[:] = position
        return self._velocity
