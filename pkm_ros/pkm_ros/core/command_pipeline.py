"""What stands between a controller's command and the plant: validation, then delay.

Shared by the plant node and the pure-core loop so both apply commands identically.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class CommandPipeline:
    """Rejects malformed commands (holding the last safe one) and delays by n samples.

    Attributes:
        rejected: Number of commands rejected so far.
        last_rejection: Reason of the most recent rejection, or "".
    """

    def __init__(self, n_actuators: int, delay_steps: int = 0) -> None:
        if delay_steps < 0:
            raise ValueError(f"command delay must be >= 0 samples, got {delay_steps}")
        self.n_actuators = n_actuators
        self.delay_steps = delay_steps
        self._safe = np.zeros(n_actuators)
        self._queue: deque[np.ndarray] = deque()
        self.rejected = 0
        self.last_rejection = ""
        self.reset()

    def reset(self) -> None:
        """Zero command everywhere in the delay line."""
        self._safe = np.zeros(self.n_actuators)
        self._queue = deque(np.zeros(self.n_actuators) for _ in range(self.delay_steps))
        self.rejected = 0
        self.last_rejection = ""

    def push(self, u: np.ndarray | list[float]) -> np.ndarray:
        """Accept the command computed at step k; return the one applied at step k.

        A command of the wrong length or with NaN/inf is replaced by the last safe one.
        """
        candidate = np.asarray(u, dtype=float)
        if candidate.shape != (self.n_actuators,):
            self._reject(f"command has {candidate.size} values, expected {self.n_actuators}")
        elif not np.all(np.isfinite(candidate)):
            self._reject("command contains NaN or inf")
        else:
            self._safe = candidate.copy()
        self._queue.append(self._safe)
        return self._queue.popleft()

    def _reject(self, reason: str) -> None:
        self.rejected += 1
        self.last_rejection = reason
