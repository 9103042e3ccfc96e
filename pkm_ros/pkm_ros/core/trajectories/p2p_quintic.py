"""Rest-to-rest quintic point-to-point motions through a list of task-space waypoints.

Each segment i runs from waypoint i to i+1 in ``segment_duration_s`` with the minimum-jerk
profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - t_i)/T, optionally followed by a
dwell. ``interpolation: joint`` applies s to the actuator positions IK(waypoints) (seed 001
section V: two 5th-order actuator profiles precomputed from the end-effector path);
``interpolation: task`` applies it to the pose and maps every sample through IK.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pkm_ros.core.config import number
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory
from pkm_ros.core.types import Reference


def quintic_blend(tau: float) -> tuple[float, float, float]:
    """s, ds/dtau, d2s/dtau2 of the rest-to-rest quintic, clamped to [0, 1]."""
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    t2, t3 = tau * tau, tau * tau * tau
    return (10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2,
            30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2,
            60.0 * tau - 180.0 * t2 + 120.0 * t3)


KEYS = ("waypoints", "segment_duration_s", "dwell_s", "start_time_s", "interpolation")


def from_config(data: dict[str, Any], robot: Robot, where: str) -> PointToPointQuintic:
    """Build from ``{waypoints, segment_duration_s, dwell_s, start_time_s, interpolation}``."""
    raw = data.get("waypoints")
    try:
        waypoints = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}.waypoints: expected a list of poses, got {raw!r}") from None
    n_task = len(robot.task_names)
    if waypoints.ndim != 2 or waypoints.shape[0] < 2 or waypoints.shape[1] != n_task:
        raise ConfigError(
            f"{where}.waypoints: expected >= 2 poses of {n_task} values "
            f"({', '.join(robot.task_names)}), got shape {waypoints.shape}")
    if not np.all(np.isfinite(waypoints)):
        raise ConfigError(f"{where}.waypoints: values must be finite")
    interpolation = data.get("interpolation", "joint")
    if interpolation not in ("joint", "task"):
        raise ConfigError(
            f"{where}.interpolation: expected 'joint' or 'task', got {interpolation!r}")
    return PointToPointQuintic(
        robot, waypoints,
        segment_duration_s=number(data, "segment_duration_s", where, positive=True),
        dwell_s=number(data, "dwell_s", where, default=0.0),
        start_time_s=number(data, "start_time_s", where, default=0.0),
        interpolation=interpolation,
    )


class PointToPointQuintic(ReferenceTrajectory):
    """Sequence of rest-to-rest quintic segments (task or joint interpolation)."""

    def __init__(self, robot: Robot, waypoints: np.ndarray, segment_duration_s: float,
                 dwell_s: float = 0.0, start_time_s: float = 0.0,
                 interpolation: str = "joint") -> None:
        if dwell_s < 0.0 or start_time_s < 0.0:
            raise ConfigError("trajectory dwell_s and start_time_s must be >= 0")
        for pose in waypoints:
            robot.check_workspace(pose)
        self.robot = robot
        self.waypoints = np.array(waypoints, dtype=float)
        self.joint_waypoints = np.array([robot.ik(pose) for pose in self.waypoints])
        self.segment_duration_s = segment_duration_s
        self.dwell_s = dwell_s
        self.start_time_s = start_time_s
        self.interpolation = interpolation
        n_segments = len(waypoints) - 1
        self.duration_s = start_time_s + n_segments * (segment_duration_s + dwell_s) - dwell_s

    def start_pose(self) -> np.ndarray:
        return self.waypoints[0].copy()

    def _segment(self, t: float) -> tuple[int, float]:
        period = self.segment_duration_s + self.dwell_s
        local = t - self.start_time_s
        if local <= 0.0:
            return 0, 0.0
        index = min(int(local // period), len(self.waypoints) - 2)
        return index, min((local - index * period) / self.segment_duration_s, 1.0)

    def sample(self, t: float) -> Reference:
        """Reference at t [s]; before the start and after the end the robot holds still."""
        index, tau = self._segment(t)
        s, ds, dds = quintic_blend(tau)
        T = self.segment_duration_s
        if self.interpolation == "joint":
            q0, q1 = self.joint_waypoints[index], self.joint_waypoints[index + 1]
            q = q0 + s * (q1 - q0)
            q_dot = ds / T * (q1 - q0)
            q_ddot = dds / (T * T) * (q1 - q0)
            X = self.robot.fk(q, self.waypoints[index])
            J_m = self.robot.inverse_jacobian(X)
            X_dot = _solve(J_m, q_dot)
            X_ddot = _solve(J_m, q_ddot - self.robot.inverse_jacobian_dot(X, X_dot) @ X_dot)
        else:
            X0, X1 = self.waypoints[index], self.waypoints[index + 1]
            X = X0 + s * (X1 - X0)
            X_dot = ds / T * (X1 - X0)
            X_ddot = dds / (T * T) * (X1 - X0)
            q, q_dot, q_ddot = self.robot.joint_reference(X, X_dot, X_ddot)
        return Reference(position=q, velocity=q_dot, acceleration=q_ddot,
                         task_position=X, task_velocity=X_dot, task_acceleration=X_ddot)


def _solve(J_m: np.ndarray, b: np.ndarray) -> np.ndarray:
    """X_dot from q_dot = J_m X_dot (least squares when J_m is tall: redundant actuation)."""
    if J_m.shape[0] == J_m.shape[1]:
        return np.linalg.solve(J_m, b)
    return np.linalg.lstsq(J_m, b, rcond=None)[0]
