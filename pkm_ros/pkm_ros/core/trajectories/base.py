"""Interface of a reference trajectory."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from pkm_ros.core.errors import WorkspaceError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Reference


class ReferenceTrajectory(ABC):
    """Joint and task reference as a function of time; constant after ``duration_s``.

    Attributes:
        robot: The robot whose IK maps task to joint space.
        duration_s: Time of the last motion's end [s].
    """

    robot: Robot
    duration_s: float

    @abstractmethod
    def start_pose(self) -> np.ndarray:
        """Task pose at t = 0 (the plant starts there, at rest)."""

    @abstractmethod
    def sample(self, t: float) -> Reference:
        """Reference at time t [s] (a new object)."""

    def validate(self, period_s: float, until_s: float, check_period_s: float = 1e-3) -> None:
        """Sample the run at control instants every ``check_period_s`` (and its last instant);
        raise WorkspaceError before it starts. References are smooth at the millisecond
        scale, so checking every sample at 10 kHz would only cost seconds per run."""
        last = round(until_s / period_s)
        stride = max(1, round(check_period_s / period_s))
        for k in [*range(0, last, stride), last]:
            t = k * period_s
            try:
                reference = self.sample(t)
            except WorkspaceError as error:
                raise WorkspaceError(f"{self.describe_time(t)}: {error}") from None
            self.check_reference(t, reference)

    def describe_time(self, t: float) -> str:
        """How an error at time ``t`` names its place in the trajectory."""
        return f"reference at t = {t:.6f} s"

    def check_reference(self, t: float, reference: Reference) -> None:
        """Raise WorkspaceError if ``reference`` needs an actuator past its stroke."""
        robot = self.robot
        q = reference.position
        outside = (q < robot.actuator_lower) | (q > robot.actuator_upper)
        if np.any(outside) or not np.all(np.isfinite(q)):
            i = int(np.argmax(outside))
            raise WorkspaceError(
                f"{self.describe_time(t)} needs {robot.actuator_names[i]} = {q[i]:.6g},"
                f" outside [{robot.actuator_lower[i]:.6g}, {robot.actuator_upper[i]:.6g}]")
