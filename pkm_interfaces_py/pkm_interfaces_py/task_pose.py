"""Task coordinates <-> position + quaternion, with no ROS import (bags are read without ROS).

Task names: x, y, z [m]; roll, pitch, yaw [rad] (ZYX Euler: R = Rz(yaw) Ry(pitch) Rx(roll));
theta_z is a rotation about z, stored as yaw. Other coordinates (H-4's table angle alpha)
have no place in a pose: writers leave them out, readers give NaN.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

LINEAR = ("x", "y", "z")


Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]


SLOTS = (*LINEAR, "roll", "pitch", "yaw")
"""Where task coordinates go in a pose or twist: position x y z, then roll pitch yaw."""


def slot_indices(names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """(task index, slot index) of each task coordinate found in SLOTS (theta_z is yaw)."""
    slots = ["yaw" if name == "theta_z" else name for name in names]
    pairs = [(i, SLOTS.index(slot)) for i, slot in enumerate(slots) if slot in SLOTS]
    task, slot = zip(*pairs) if pairs else ((), ())
    return np.array(task, dtype=int), np.array(slot, dtype=int)


def pose_holds(names: Sequence[str]) -> bool:
    """Whether a pose (and twist) holds every task coordinate in ``names``."""
    return len(slot_indices(names)[0]) == len(names)


def zyx_quaternion(roll: float, pitch: float, yaw: float) -> Quaternion:
    """(qx, qy, qz, qw) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def task_to_position_quaternion(names: Sequence[str],
                                X: Sequence[float]) -> tuple[Vector3, Quaternion]:
    """((x, y, z), (qx, qy, qz, qw)) of a task pose; absent coordinates are zero."""
    values = [0.0] * len(SLOTS)
    task, slot = slot_indices(names)
    for i, j in zip(task.tolist(), slot.tolist()):
        values[j] = float(X[i])
    return (values[0], values[1], values[2]), zyx_quaternion(*values[3:])


def position_quaternion_to_task(names: Sequence[str], position: Sequence[float],
                                quaternion: Sequence[float]) -> np.ndarray:
    """Inverse of task_to_position_quaternion for the given task names; a coordinate a pose
    cannot carry (H-4's table angle ``alpha``) is NaN (it travels as an actuator)."""
    qx, qy, qz, qw = quaternion
    roll = math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (qw * qy - qz * qx))))
    yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    values = {"x": position[0], "y": position[1], "z": position[2], "roll": roll,
              "pitch": pitch, "yaw": yaw, "theta_z": yaw}
    return np.array([values.get(name, math.nan) for name in names])
