"""Small value types exchanged between plant, trajectory and controllers.

Arrays are preallocated by their producer and overwritten in place every step; a consumer
that keeps a value across steps must copy it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _empty() -> np.ndarray:
    return np.zeros(0)


@dataclass
class Measurement:
    """What the sensors of the drives give at one sample.

    Attributes:
        position: Quantized actuator positions [m or rad], one per actuator.
        velocity: Actuator velocities [m/s or rad/s] if a drive measures them, else None.
        current: Motor currents [A] if the drive measures them, else None.
        wrench: Force/torque sensor readings (fx, fy, fz, mx, my, mz per sensor, in the
            sensor's frame) [N, N*m] if the robot has one, else None.
    """

    position: np.ndarray
    velocity: np.ndarray | None = None
    current: np.ndarray | None = None
    wrench: np.ndarray | None = None


@dataclass
class Reference:
    """Joint-space reference at one sample, with the task-space pose it came from.

    Attributes:
        position: Actuator positions [m or rad].
        velocity: Actuator velocities [m/s or rad/s].
        acceleration: Actuator accelerations [m/s^2 or rad/s^2].
        task_position: Task-space pose (robot's task names and units).
        task_velocity: Task-space velocity.
        task_acceleration: Task-space acceleration.
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    task_position: np.ndarray = field(default_factory=_empty)
    task_velocity: np.ndarray = field(default_factory=_empty)
    task_acceleration: np.ndarray = field(default_factory=_empty)


@dataclass
class Truth:
    """The plant's exact state, for metrics and visualisation only (never for control).

    Attributes:
        task_position: Platform pose in the robot's task coordinates.
        task_velocity: Platform velocity in the robot's task coordinates.
        actuator_position: Exact actuator positions [m or rad].
        actuator_velocity: Exact actuator velocities [m/s or rad/s].
        actuator_effort: Effort the actuators applied at their joints over the last substep,
            after saturation [N or N*m].
        loop_closure_gap_m: Largest loop-closure position error of the samples before this one
            [m] (`Plant.max_loop_closure_gap_m` includes the present sample).
        motor_current: Motor currents [A] where the actuators have electrics, else empty.
        internal_force: Loop-closure (constraint) forces, three per closure [N], in each
            closure's joint-1 frame (`Plant.internal_force_names`).
        environment_wrench: Wrench each environment source applied [N, N*m], six per source.
        sensor_wrench: Exact wrench across each force/torque sensor's joint [N, N*m].
    """

    task_position: np.ndarray
    task_velocity: np.ndarray
    actuator_position: np.ndarray
    actuator_velocity: np.ndarray
    actuator_effort: np.ndarray
    loop_closure_gap_m: float = 0.0
    motor_current: np.ndarray = field(default_factory=_empty)
    internal_force: np.ndarray = field(default_factory=_empty)
    environment_wrench: np.ndarray = field(default_factory=_empty)
    sensor_wrench: np.ndarray = field(default_factory=_empty)
