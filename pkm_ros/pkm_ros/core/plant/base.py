"""Interface of a simulated plant."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np

from pkm_ros.core.errors import EndStopError
from pkm_ros.core.types import Measurement, Truth


class Plant(ABC):
    """A robot, its actuators and its sensors, integrated over one control period at a time.

    Attributes:
        n_actuators: Length of the command vector ``u``.
        command_kind: ``force`` [N], ``torque`` [N*m] or ``voltage`` [V].
    """

    n_actuators: int
    command_kind: str

    @abstractmethod
    def reset(self, X0: np.ndarray) -> None:
        """Place the robot at rest at task pose ``X0``."""

    @abstractmethod
    def step(self, u: np.ndarray, dt_s: float) -> None:
        """Integrate [t, t + dt_s) holding the command ``u`` (zero-order hold).

        Raises:
            EndStopError: An actuator reached an end stop; the state stays at the stop.
        """

    @abstractmethod
    def measure(self) -> Measurement:
        """Sensor readings at the current time (quantized, as the drives report them)."""

    @abstractmethod
    def truth(self) -> Truth:
        """Exact state for metrics only."""


def check_end_stops(names: Sequence[str], position: np.ndarray, lower: np.ndarray | float,
                    upper: np.ndarray | float, unit: str) -> None:
    """Raise EndStopError naming the first joint outside [lower, upper] (SI ``unit``)."""
    outside = (position < lower) | (position > upper)
    if outside.any():
        i = int(np.argmax(outside))
        low = float(np.broadcast_to(lower, position.shape)[i])
        high = float(np.broadcast_to(upper, position.shape)[i])
        raise EndStopError(f"{names[i]} hit its end stop at {position[i]:.6g} {unit} "
                           f"(range [{low:.6g}, {high:.6g}] {unit})")
