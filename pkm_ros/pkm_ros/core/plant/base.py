"""Interface of a simulated plant."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np

from pkm_ros.core.errors import EndStopError
from pkm_ros.core.plant.view import MechanismView
from pkm_ros.core.types import Measurement, Truth


class Plant(ABC):
    """A robot, its actuators and its sensors, integrated over one control period at a time.

    Attributes:
        n_actuators: Length of the command vector ``u``.
        command_kind: ``effort`` [N or N*m] or ``voltage`` [V].
        motor_current_names: Names of ``Truth.motor_current``'s entries (none without
            electrics).
        internal_force_names: Names of ``Truth.internal_force``'s entries.
        environment_wrench_names: Names of ``Truth.environment_wrench``'s entries.
        sensor_wrench_names: Names of ``Truth.sensor_wrench``'s (and the measured) entries.
    """

    n_actuators: int
    command_kind: str
    motor_current_names: tuple[str, ...] = ()
    internal_force_names: tuple[str, ...] = ()
    environment_wrench_names: tuple[str, ...] = ()
    sensor_wrench_names: tuple[str, ...] = ()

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

    @property
    @abstractmethod
    def joint_coordinate_names(self) -> tuple[str, ...]:
        """Names of every joint coordinate, active and passive (`joint_coordinates`)."""

    @abstractmethod
    def joint_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact position and velocity of every joint coordinate, for display only."""

    def mechanism_view(self) -> MechanismView | None:
        """Links, frames and obstacles at the present exact state for a viewer (None: this
        plant has no geometry to show)."""
        return None

    @property
    def max_loop_closure_gap_m(self) -> float:
        """Largest loop-closure gap over every sample so far [m]."""
        return 0.0

    def summary(self) -> dict[str, str]:
        """End-of-run figures beyond the record (e.g. rating violations), as strings."""
        return {}

    def pop_events(self) -> list[str]:
        """One-line warnings raised since the last call (e.g. a rating first exceeded)."""
        return []


def check_end_stops(names: Sequence[str], position: np.ndarray, lower: Sequence[float],
                    upper: Sequence[float], units: Sequence[str]) -> None:
    """Raise EndStopError naming the first joint outside [lower, upper] (SI ``units``).

    Scalar comparisons over ``position.tolist()``: for the few joints of a robot, three
    times cheaper than the vectorised test (it runs every control step)."""
    for i, (x, low, high) in enumerate(zip(position.tolist(), lower, upper)):
        if not low <= x <= high:
            unit = units[i]
            raise EndStopError(f"{names[i]} hit its end stop at {x:.6g} {unit} "
                               f"(range [{low:.6g}, {high:.6g}] {unit})")
