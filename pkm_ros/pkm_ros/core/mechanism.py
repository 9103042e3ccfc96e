"""What a robot hands the plant: its Pinocchio closed chain and how to read it.

A robot module builds a `Mechanism` (the spanning tree, the loop closures, which joints the
actuators drive, and the maps between the tree state and the task pose); the generic
`pkm_ros.core.plant.closed_chain_plant.ClosedChainPlant` assembles it with the parts its YAML
``plant`` section declares. Neither imports the other: this module is the contract between
them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin

PRISMATIC_JOINTS = ("JointModelPX", "JointModelPY", "JointModelPZ",
                    "JointModelPrismaticUnaligned")
REVOLUTE_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ",
                   "JointModelRevoluteUnaligned")

StateMap = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass
class Mechanism:
    """A parallel robot as a Pinocchio tree plus loop closures.

    The actuator coordinate of actuator i is ``actuator_ratio[i] * (q_joint - joint_home[i])``
    (a ball screw's motor angle per metre of leg, or 1 for a direct drive), so encoders and
    controllers see the actuator's own unit while the tree integrates the joint's.

    Attributes:
        model: The spanning tree (gravity, masses, inertias, ``armature`` included).
        constraints: Loop closures (the plant sets their Baumgarte gains).
        actuator_names: One name per actuator, in command order.
        actuated_joints: Name of the 1-DOF Pinocchio joint each actuator drives.
        actuator_units: Unit of each actuator coordinate (``m`` or ``rad``).
        actuator_ratio: Actuator coordinate per joint coordinate [rad/m or 1].
        joint_home: Joint coordinate at which the actuator coordinate is zero [m or rad].
        joint_lower: End stops in joint coordinates [m or rad].
        joint_upper: End stops in joint coordinates [m or rad].
        task_names: Names of the task coordinates.
        state_from_task: (X, X_dot) -> (q, v) of the tree with every closure satisfied.
        task_from_state: (q, v) -> (X, X_dot).
        check_pose: Raises WorkspaceError for a start pose the robot cannot take.
    """

    model: pin.Model
    constraints: list[pin.RigidConstraintModel]
    actuator_names: tuple[str, ...]
    actuated_joints: tuple[str, ...]
    actuator_units: tuple[str, ...]
    actuator_ratio: np.ndarray
    joint_home: np.ndarray
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    task_names: tuple[str, ...]
    state_from_task: StateMap
    task_from_state: StateMap
    check_pose: Callable[[np.ndarray], None]

    def joint_ids(self) -> list[int]:
        """Pinocchio joint id of each actuated joint."""
        return [self.model.getJointId(name) for name in self.actuated_joints]

    def joint_kinds(self) -> tuple[str, ...]:
        """``prismatic`` or ``revolute`` for each actuated joint (what its effort unit is)."""
        kinds = []
        for joint_id, name in zip(self.joint_ids(), self.actuated_joints):
            shortname = self.model.joints[joint_id].shortname()
            if shortname in PRISMATIC_JOINTS:
                kinds.append("prismatic")
            elif shortname in REVOLUTE_JOINTS:
                kinds.append("revolute")
            else:
                raise ValueError(f"actuated joint {name} is a {shortname}, not a 1-DOF joint")
        return tuple(kinds)


class MechanismSource(Protocol):
    """What the plant assembly needs of a robot."""

    name: str
    plant_section: dict[str, Any]

    def mechanism(self) -> Mechanism:
        """The robot's Pinocchio closed chain."""
        ...
