"""A controller in its place in the robot's command vector.

An experiment may split the actuators among several controllers (ARROW: the parallel module
and the turntable). A controller that owns a subset is built on a `RobotSubset` and sees the
measurement and the joint reference of its own actuators only (the task reference stays
whole); its command fills its actuators' entries of the full command.
"""

from __future__ import annotations

import numpy as np

from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.controllers.switching import SwitchingController
from pkm_ros.core.types import Measurement, Reference


class ControllerSlot:
    """One controller and the actuators it owns.

    Attributes:
        name: Its node name.
        controller: The control law.
        indices: Position of each owned actuator in the full command vector.
        actuator_names: The owned actuators (the names its commands carry).
        whole: It owns every actuator, in the robot's order (inputs pass through unchanged).
    """

    def __init__(self, name: str, controller: Controller | SwitchingController,
                 indices: np.ndarray,
                 actuator_names: tuple[str, ...], n_actuators: int) -> None:
        self.name = name
        self.controller = controller
        self.indices = np.asarray(indices, dtype=int)
        self.actuator_names = actuator_names
        self.whole = np.array_equal(self.indices, np.arange(n_actuators))
        n = self.indices.size
        self._measurement = Measurement(position=np.zeros(n))
        self._reference = Reference(position=np.zeros(n), velocity=np.zeros(n),
                                    acceleration=np.zeros(n))

    def restrict(self, measurement: Measurement, reference: Reference
                 ) -> tuple[Measurement, Reference]:
        """The measurement and reference of the owned actuators (the same objects when the
        controller owns them all; preallocated views otherwise)."""
        if self.whole:
            return measurement, reference
        i, m, r = self.indices, self._measurement, self._reference
        m.position = measurement.position[i]
        m.velocity = None if measurement.velocity is None else measurement.velocity[i]
        m.current = None if measurement.current is None else measurement.current[i]
        m.wrench = measurement.wrench
        r.position = reference.position[i]
        r.velocity = reference.velocity[i]
        r.acceleration = reference.acceleration[i]
        r.task_position = reference.task_position
        r.task_velocity = reference.task_velocity
        r.task_acceleration = reference.task_acceleration
        return m, r

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """The owned actuators' command at ``t`` from the full measurement and reference."""
        m, r = self.restrict(measurement, reference)
        return self.controller.update(t, m, r)
