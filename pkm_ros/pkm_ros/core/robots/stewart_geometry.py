"""Rotation, Euler-rate and universal-joint geometry of the Stewart platform (seed 000), shared
by the robot's kinematics and its Pinocchio closed chain."""

from __future__ import annotations

import math

import numpy as np


def rotation_zyx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (scalar math: faster than composing 3x3 products)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def euler_rate_matrix(pitch: float, yaw: float) -> np.ndarray:
    """E with omega_world = E [roll_dot, pitch_dot, yaw_dot] for ZYX Euler angles."""
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def euler_rate_matrix_dot(pitch: float, yaw: float, pitch_dot: float,
                          yaw_dot: float) -> np.ndarray:
    """dE/dt along the Euler rates."""
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [-sy * yaw_dot * cp - cy * sp * pitch_dot, -cy * yaw_dot, 0.0],
        [cy * yaw_dot * cp - sy * sp * pitch_dot, -sy * yaw_dot, 0.0],
        [-cp * pitch_dot, 0.0, 0.0],
    ])


def euler_zyx(R: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), |pitch| < 90 deg."""
    return (math.atan2(R[2, 1], R[2, 2]), math.asin(max(-1.0, min(1.0, -R[2, 0]))),
            math.atan2(R[1, 0], R[0, 0]))


_NEXT = np.array([1, 2, 0])
_PREVIOUS = np.array([2, 0, 1])


def cross_cols(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Column-wise cross products of (3, n) arrays (4x cheaper than np.cross here)."""
    return a[_NEXT] * b[_PREVIOUS] - a[_PREVIOUS] * b[_NEXT]


def skew(w: np.ndarray) -> np.ndarray:
    """[w]x with [w]x v = w x v."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def universal_axes(base_points: np.ndarray, platform_points: np.ndarray,
                   home_position: np.ndarray) -> np.ndarray:
    """Orientation R0_i (6, 3, 3) of each universal joint: z along the home leg.

    Columns: x = first joint axis (horizontal, perpendicular to the home leg), y = second
    axis at zero angles, z = home leg direction. The joint is singular 90 deg away from home.
    """
    frames = np.zeros((6, 3, 3))
    for i in range(6):
        z = home_position + platform_points[i] - base_points[i]
        z /= np.linalg.norm(z)
        x = np.cross(np.array([0.0, 0.0, 1.0]), z)
        x /= np.linalg.norm(x)
        frames[i] = np.column_stack((x, np.cross(z, x), z))
    return frames


def universal_angles(frame: np.ndarray, u: np.ndarray) -> tuple[float, float]:
    """Angles (q1, q2) of a universal joint with orientation ``frame`` aligned with u.

    The leg direction is frame Rx(q1) Ry(q2) e_z = frame (sin q2, -sin q1 cos q2,
    cos q1 cos q2).
    """
    d = frame.T @ u
    return math.atan2(-d[1], d[2]), math.asin(max(-1.0, min(1.0, d[0])))


def leg_axes(frame: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World axes a1 (fixed) and a2 (after the first rotation) of the universal joint."""
    q1, _ = universal_angles(frame, u)
    a1 = frame[:, 0]
    a2 = frame @ np.array([0.0, math.cos(q1), math.sin(q1)])
    return a1, a2


def euler_rates(pitch: float, yaw: float, omega: np.ndarray) -> np.ndarray:
    """[roll, pitch, yaw]_dot from the world angular velocity: E^-1 omega in closed form
    (|pitch| < 90 deg)."""
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    roll_dot = (cy * omega[0] + sy * omega[1]) / cp
    return np.array([roll_dot, -sy * omega[0] + cy * omega[1], omega[2] + sp * roll_dot])
