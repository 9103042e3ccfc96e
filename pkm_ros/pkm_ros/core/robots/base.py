"""Interface every robot model implements."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any

import numpy as np

from pkm_ros.core.mechanism import Mechanism

if TYPE_CHECKING:  # the plant package imports this module
    from pkm_ros.core.plant.safe_action import SafeActionConfig


class Robot(ABC):
    """Kinematics and the paper's dynamic model of one parallel manipulator.

    Attributes:
        name: Robot name (the YAML file stem).
        actuator_names: One name per actuated joint, in command order.
        task_names: Names of the task-space coordinates (x, y, z, roll, pitch, yaw / theta_z).
        command_kind: The command interface: ``effort`` [N on prismatic, N*m on revolute
            actuators] or ``voltage`` [V].
        actuator_units: Unit of each actuator coordinate (``m`` or ``rad``).
        command_units: Unit of each actuator's command (``N``, ``N*m`` or ``V``).
        actuator_lower: Lower actuator limits [m or rad].
        actuator_upper: Upper actuator limits [m or rad].
        plant_section: The robot YAML's ``plant`` mapping (the parts the plant assembles).
        safe_action: What the plant does once its command watchdog trips, from the robot
            YAML's ``safe_action`` section (`pkm_ros.core.plant.safe_action`); None without.
    """

    name: str
    actuator_names: tuple[str, ...]
    task_names: tuple[str, ...]
    command_kind: str
    actuator_units: tuple[str, ...]
    command_units: tuple[str, ...]
    actuator_lower: np.ndarray
    actuator_upper: np.ndarray
    plant_section: dict[str, Any]
    safe_action: SafeActionConfig | None = None

    @property
    def n_actuators(self) -> int:
        """Number of actuated joints."""
        return len(self.actuator_names)

    @abstractmethod
    def ik(self, X: np.ndarray) -> np.ndarray:
        """Actuator positions for the task pose ``X``; raises WorkspaceError outside it."""

    @abstractmethod
    def fk(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Task pose for the actuator positions ``q`` (closed form or Newton from ``guess``)."""

    @abstractmethod
    def inverse_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_m with q_dot = J_m X_dot at pose ``X`` (rows: actuators, columns: task)."""

    @abstractmethod
    def inverse_jacobian_dot(self, X: np.ndarray, X_dot: np.ndarray) -> np.ndarray:
        """Time derivative of J_m along X_dot, so q_ddot = J_m X_ddot + J_m_dot X_dot."""

    @abstractmethod
    def mechanism(self) -> Mechanism:
        """The full-fidelity Pinocchio closed chain the plant integrates
        (`pkm_ros.core.plant.assembly.build_plant` adds the parts of ``plant_section``)."""

    def check_workspace(self, X: np.ndarray) -> None:
        """Raise WorkspaceError if ``X`` is unreachable or needs an actuator past its stroke."""
        from pkm_ros.core.errors import WorkspaceError

        q = self.ik(X)
        outside = (q < self.actuator_lower) | (q > self.actuator_upper)
        if np.any(outside):
            i = int(np.argmax(outside))
            raise WorkspaceError(
                f"target {np.array2string(np.asarray(X), precision=6)} needs "
                f"{self.actuator_names[i]} = {q[i]:.6g}, outside "
                f"[{self.actuator_lower[i]:.6g}, {self.actuator_upper[i]:.6g}]"
            )

    def joint_reference(self, X: np.ndarray, X_dot: np.ndarray,
                        X_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Map a task-space reference to actuator position, velocity and acceleration."""
        J_m = self.inverse_jacobian(X)
        q = self.ik(X)
        q_dot = J_m @ X_dot
        q_ddot = J_m @ X_ddot + self.inverse_jacobian_dot(X, X_dot) @ X_dot
        return q, q_dot, q_ddot
