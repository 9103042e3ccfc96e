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

    @property
    def last_safe(self) -> np.ndarray:
        """The last command accepted (zero before the first), before the delay line."""
        return self._safe


class CommandAssembler:
    """One command vector per stamp from the messages of one or several controllers, each
    naming the actuators it sets, in any order.

    Each distinct list of names is one controller's claim; two claims that share an actuator
    are a conflict (`claim`), whatever order their messages come in. A message with an unknown
    name or not as many values as names is rejected as a whole: its known actuators keep
    ``fallback`` (the last safe command) so the step can go on, and the reason is returned.

    Attributes:
        values: The command being assembled (every actuator once `complete`).
        rejected: Messages rejected so far.
    """

    def __init__(self, actuator_names: tuple[str, ...]) -> None:
        self.actuator_names = actuator_names
        self._index = {name: i for i, name in enumerate(actuator_names)}
        self.values = np.zeros(len(actuator_names))
        self._set = np.zeros(len(actuator_names), dtype=bool)
        self._indices: dict[tuple[str, ...], np.ndarray] = {}
        self.rejected = 0

    def start(self) -> None:
        """Begin the command of a new stamp."""
        self._set[:] = False

    @property
    def complete(self) -> bool:
        """Every actuator has a value for this stamp."""
        return bool(self._set.all())

    def missing(self) -> list[str]:
        """The actuators no message of this stamp has set."""
        return [n for n, done in zip(self.actuator_names, self._set) if not done]

    def claim(self, names: tuple[str, ...]) -> str:
        """"" or the conflict of the claim ``names`` with one seen before: an actuator two
        controllers command. Names with an unknown or repeated actuator are no claim (`add`
        rejects that message): a controller's one bad message must not read as a second
        controller."""
        if names in self._indices or len(set(names)) != len(names) or \
                any(name not in self._index for name in names):
            return ""
        for other in self._indices:
            shared = [n for n in names if n in other]
            if shared:
                return (f"actuator {shared[0]} is claimed by two controllers (commands naming "
                        f"{list(other)} and {list(names)})")
        return ""

    def add(self, names: tuple[str, ...], values: np.ndarray, fallback: np.ndarray) -> str:
        """Take one message's values by name; return "" or why the message was rejected."""
        indices = self._indices.get(names)
        if indices is None:
            unknown = [n for n in names if n not in self._index]
            known = np.array([self._index[n] for n in names if n in self._index], dtype=int)
            if unknown or len(set(names)) != len(names):
                reason = (f"unknown actuator '{unknown[0]}' (expected "
                          f"{', '.join(self.actuator_names)})" if unknown else
                          f"an actuator named twice in {list(names)}")
                return self._reject(known, fallback, reason)
            indices = self._indices[names] = known
        if len(values) != len(names):
            return self._reject(indices, fallback,
                                f"{len(names)} names but {len(values)} values")
        if self._set[indices].all():
            return ""  # the same claim again: an answer to a re-published state
        self.values[indices] = values
        self._set[indices] = True
        return ""

    def indices(self, names: tuple[str, ...]) -> np.ndarray | None:
        """The actuator indices of a claim `add` has taken (None for one it has not)."""
        return self._indices.get(names)

    def _reject(self, indices: np.ndarray, fallback: np.ndarray, reason: str) -> str:
        self.rejected += 1
        free = indices[~self._set[indices]]
        self.values[free] = fallback[free]
        self._set[free] = True
        return reason
