"""Per-DOF sinusoids in task space (seed 000 eq 51), optionally faded in.

    X_j(t) = c_j + w(t) A_j sin(2 pi f_j t + phi_j)                 for 0 <= t <= duration_s
with amplitude A_j, frequency f_j [Hz], phase phi_j [rad], offset c_j (task units: m / rad),
and the ramp-in envelope w(t) = quintic blend s(t / T_r) (s = 10 tau^3 - 15 tau^4 + 6 tau^5,
w = 1 when T_r = ``ramp_in_s`` = 0). X_dot, X_ddot are analytic (product rule on w and the
sine); the joint reference is mapped through ``robot.joint_reference``. After ``duration_s``
the pose X(duration_s) is held at rest.

Start transient: the plant starts at rest at X(0) = c + A sin(phi) (``start_pose``). Without a
ramp-in the reference starts with the full velocity A 2 pi f cos(phi), a velocity step the
loops must catch up with; with T_r > 0 the reference starts at rest at c and reaches the
steady sinusoid at T_r (metrics should skip at least T_r).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pkm_ros.core.config import number, per_joint
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory
from pkm_ros.core.trajectories.p2p_quintic import quintic_blend
from pkm_ros.core.types import Reference

KEYS = ("amplitude", "frequency_hz", "phase_rad", "offset", "duration_s", "ramp_in_s")


def from_config(data: dict[str, Any], robot: Robot, where: str) -> Sinusoid:
    """Build from ``{amplitude, frequency_hz, phase_rad, offset, duration_s, ramp_in_s}``."""
    n = len(robot.task_names)
    amplitude = per_joint(data, "amplitude", where, n, minimum=None)
    frequency = per_joint(data, "frequency_hz", where, n, minimum=None)
    if np.any(amplitude < 0.0):
        raise ConfigError(f"{where}.amplitude: must be >= 0 (use phase_rad for the sign)")
    if np.any(frequency < 0.0):
        raise ConfigError(f"{where}.frequency_hz: must be >= 0")
    return Sinusoid(
        robot, amplitude, frequency,
        phase_rad=per_joint(data, "phase_rad", where, n, minimum=None, default=0.0),
        offset=per_joint(data, "offset", where, n, minimum=None, default=0.0),
        duration_s=number(data, "duration_s", where, positive=True),
        ramp_in_s=number(data, "ramp_in_s", where, default=0.0),
    )


class Sinusoid(ReferenceTrajectory):
    """Task-space sinusoid per DOF with analytic derivatives and an optional ramp-in."""

    def __init__(self, robot: Robot, amplitude: np.ndarray, frequency_hz: np.ndarray,
                 phase_rad: np.ndarray | None = None, offset: np.ndarray | None = None,
                 duration_s: float = 1.0, ramp_in_s: float = 0.0) -> None:
        n = len(robot.task_names)
        self.robot = robot
        self.amplitude = np.array(amplitude, dtype=float).reshape(n)
        self.frequency_hz = np.array(frequency_hz, dtype=float).reshape(n)
        self.phase_rad = np.zeros(n) if phase_rad is None else \
            np.array(phase_rad, dtype=float).reshape(n)
        self.offset = np.zeros(n) if offset is None else np.array(offset, dtype=float).reshape(n)
        if not (math.isfinite(duration_s) and duration_s > 0.0):
            raise ConfigError(f"trajectory.duration_s: must be > 0, got {duration_s}")
        if not (math.isfinite(ramp_in_s) and 0.0 <= ramp_in_s <= duration_s):
            raise ConfigError(f"trajectory.ramp_in_s: must be in [0, duration_s], got {ramp_in_s}")
        self.duration_s = float(duration_s)
        self.ramp_in_s = float(ramp_in_s)
        self._omega = 2.0 * math.pi * self.frequency_hz
        limits = getattr(robot, "workspace_limits", None)
        if limits is not None:
            reach = np.abs(self.offset) + self.amplitude
            outside = reach > np.asarray(limits) * (1.0 + 1e-12)
            if np.any(outside):
                j = int(np.argmax(outside))
                raise WorkspaceError(
                    f"trajectory: {robot.task_names[j]} reaches |offset| + amplitude = "
                    f"{reach[j]:.6g}, outside the workspace limit {limits[j]:.6g}")

    def task_sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """X, X_dot, X_ddot at t [s] (task units)."""
        if t > self.duration_s:
            X = self._sample(self.duration_s)[0]
            return X, np.zeros_like(X), np.zeros_like(X)
        return self._sample(max(t, 0.0))

    def _sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        angle = self._omega * t + self.phase_rad
        sine, cosine = np.sin(angle), np.cos(angle)
        a, w = self.amplitude, self._omega
        wave = a * sine
        wave_dot = a * w * cosine
        wave_ddot = -w * w * wave
        if self.ramp_in_s > 0.0 and t < self.ramp_in_s:
            T = self.ramp_in_s
            s, ds, dds = quintic_blend(t / T)
            ds /= T
            dds /= T * T
            return (self.offset + s * wave, ds * wave + s * wave_dot,
                    dds * wave + 2.0 * ds * wave_dot + s * wave_ddot)
        return self.offset + wave, wave_dot, wave_ddot

    def start_pose(self) -> np.ndarray:
        """X(0): c + A sin(phi), or c with a ramp-in."""
        return self.task_sample(0.0)[0].copy()

    def sample(self, t: float) -> Reference:
        """Task reference and its joint image at t [s] (a new object)."""
        X, X_dot, X_ddot = self.task_sample(t)
        q, q_dot, q_ddot = self.robot.joint_reference(X, X_dot, X_ddot)
        return Reference(position=q, velocity=q_dot, acceleration=q_ddot,
                         task_position=X, task_velocity=X_dot, task_acceleration=X_ddot)
