"""A robot seen by a controller that owns some of its actuators only."""

from __future__ import annotations

from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot


class RobotSubset:
    """The actuators ``names`` of ``robot``: its actuator attributes restricted to them; any
    other attribute (kinematics, the paper model, task names) is the full robot's.

    Attributes:
        full: The whole robot.
        indices: Position of each owned actuator in the full command vector.
        actuator_names: The owned actuators, in the order given.
        actuator_lower: Their lower limits [m or rad].
        actuator_upper: Their upper limits [m or rad].
    """

    def __init__(self, robot: Robot, names: tuple[str, ...]) -> None:
        """Raises:
            ConfigError: A name that is not one of the robot's actuators.
        """
        for name in names:
            if name not in robot.actuator_names:
                raise ConfigError(f"actuator {name!r} is not one of {robot.name}'s "
                                  f"({', '.join(robot.actuator_names)})")
        self.full = robot
        self.indices = np.array([robot.actuator_names.index(n) for n in names], dtype=int)
        self.actuator_names = tuple(names)
        self.actuator_lower = robot.actuator_lower[self.indices]
        self.actuator_upper = robot.actuator_upper[self.indices]

    @property
    def n_actuators(self) -> int:
        """Number of owned actuators."""
        return len(self.actuator_names)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.full, name)
