"""Task coordinates <-> position + quaternion, with no ROS import (bags are read without ROS).

Task names: x, y, z [m]; roll, pitch, yaw [rad] (ZYX Euler: R = Rz(yaw) Ry(pitch) Rx(roll));
theta_z is a rotation about z, stored as yaw.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

LINEAR = ("x", "y", "z")


Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]


def task_to_position_quaternion(names: Sequence[str],
                                X: Sequence[float]) -> tuple[Vector3, Quaternion]:
    """((x, y, z), (qx, qy, qz, qw)) of a task pose; absent coordinates are zero."""
    values = dict(zip(names, (float(v) for v in X)))
    position = tuple(values.get(axis, 0.0) for axis in LINEAR)
    roll, pitch = values.get("roll", 0.0), values.get("pitch", 0.0)
    yaw = values.get("yaw", values.get("theta_z", 0.0))
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    quaternion = (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                  cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
    return position, quaternion  # type: ignore[return-value]


def position_quaternion_to_task(names: Sequence[str], position: Sequence[float],
                                quaternion: Sequence[float]) -> np.ndarray:
    """Inverse of task_to_position_quaternion for the given task names."""
    qx, qy, qz, qw = quaternion
    roll = math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (qw * qy - qz * qx))))
    yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    values = {"x": position[0], "y": position[1], "z": position[2], "roll": roll,
              "pitch": pitch, "yaw": yaw, "theta_z": yaw}
    return np.array([values[name] for name in names])
