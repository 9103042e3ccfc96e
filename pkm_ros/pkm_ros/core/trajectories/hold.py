"""A constant task pose held from t = 0: the plant starts at rest there and the reference
stays there, with zero velocity and acceleration.

For runs whose controller does not track a motion, such as open-loop identification
(``controllers/open_loop.py``): the pose sets the start and gives every reference-reading
node a valid reference. The joint reference is ``robot.joint_reference(pose, 0, 0)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory
from pkm_ros.core.types import Reference

KEYS = ("pose",)


def from_config(data: dict[str, Any], robot: Robot, where: str) -> Hold:
    """Build from ``{pose}`` (task coordinates: the robot's task names and units)."""
    raw = data.get("pose")
    try:
        pose = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}.pose: expected a pose, got {raw!r}") from None
    n_task = len(robot.task_names)
    if pose.shape != (n_task,):
        raise ConfigError(f"{where}.pose: expected {n_task} values "
                          f"({', '.join(robot.task_names)}), got {raw!r}")
    if not np.all(np.isfinite(pose)):
        raise ConfigError(f"{where}.pose: values must be finite, got {raw!r}")
    return Hold(robot, pose)


class Hold(ReferenceTrajectory):
    """The pose ``pose`` at rest for all t (no motion: ``duration_s`` = 0)."""

    def __init__(self, robot: Robot, pose: np.ndarray) -> None:
        robot.check_workspace(pose)
        self.robot = robot
        self.pose = np.array(pose, dtype=float)
        self.duration_s = 0.0
        zero = np.zeros_like(self.pose)
        self._joint = robot.joint_reference(self.pose, zero, zero)

    def start_pose(self) -> np.ndarray:
        return self.pose.copy()

    def sample(self, t: float) -> Reference:
        """The held pose and its actuator positions, at rest (a new object; t is unused)."""
        q, q_dot, q_ddot = self._joint
        zero = np.zeros_like(self.pose)
        return Reference(position=q.copy(), velocity=q_dot.copy(), acceleration=q_ddot.copy(),
                         task_position=self.pose.copy(), task_velocity=zero,
                         task_acceleration=zero.copy())
