"""Six-axis force/torque sensors: the wrench transmitted across a named joint.

A sensor mounted in a joint (between a body and its parent) measures what the parent exerts
on everything distal of it: the distal bodies' inertia and weight, minus every force applied
to them from outside the subtree. Pinocchio's recursive Newton-Euler pass gives exactly this
as ``data.f[joint]`` (in the joint's frame) once it is fed the acceleration and the external
forces of the closed chain: the loop-closure forces lambda (on the closure's joint-1 body at
its point, in its frame, and the opposite on joint 2: the sign checked by `rnea` returning the
applied joint torques) and the environment's wrenches. Without any external force on the
subtree, a static payload of mass m reads m g.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from pkm_ros.core.errors import ConfigError

WRENCH_AXES = ("fx", "fy", "fz", "mx", "my", "mz")


class JointWrenchSensors:
    """Every force/torque sensor of a plant, evaluated in one Newton-Euler pass.

    Attributes:
        names: Sensor names.
        reading: (fx, fy, fz, mx, my, mz) per sensor in its joint frame [N, N*m] (a view
            overwritten by `read`).
    """

    def __init__(self, model: pin.Model, sensors: Sequence[tuple[str, str]],
                 constraints: Sequence[pin.RigidConstraintModel]) -> None:
        """Args:
            model: The plant's Pinocchio model.
            sensors: (sensor name, joint name) pairs.
            constraints: The loop closures whose forces act on the bodies.

        Raises:
            ConfigError: A joint that the model does not have.
        """
        self.model = model
        self.names = tuple(name for name, _ in sensors)
        self.joint_ids = []
        for name, joint in sensors:
            if not model.existJointName(joint):
                known = ", ".join(n for n in model.names[1:])
                raise ConfigError(f"plant.sensors.force_torque.{name}.joint: the model has no "
                                  f"joint {joint!r} (joints: {known})")
            self.joint_ids.append(model.getJointId(joint))
        self.constraints = list(constraints)
        self.data = model.createData()
        self.fext = pin.StdVec_Force([pin.Force.Zero() for _ in range(model.njoints)])
        self.reading = np.zeros(6 * len(self.names))

    def read(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, constraint_force: np.ndarray,
             external: Sequence[tuple[int, pin.Force]] = ()) -> np.ndarray:
        """Wrenches across the sensor joints at (q, v, a).

        Args:
            q: Configuration.
            v: Velocity.
            a: Constrained acceleration at (q, v).
            constraint_force: Stacked loop-closure forces at (q, v) [N].
            external: (joint id, force in that joint's frame) of the environment's wrenches.
        """
        data, fext = self.data, self.fext
        pin.forwardKinematics(self.model, data, q)
        for force in fext:
            force.setZero()
        row = 0
        for c in self.constraints:
            size = c.residualSize()  # 3: a point contact (force); 6: a weld (and torque)
            part = constraint_force[row:row + size]
            f = pin.Force(part[:3], part[3:] if size == 6 else np.zeros(3))
            row += size
            fext[c.joint1_id] += c.joint1_placement.act(f)
            oM1 = data.oMi[c.joint1_id] * c.joint1_placement
            oM2 = data.oMi[c.joint2_id] * c.joint2_placement
            fext[c.joint2_id] -= c.joint2_placement.act((oM2.inverse() * oM1).act(f))
        for joint_id, force in external:
            fext[joint_id] += force
        pin.rnea(self.model, data, q, v, a, fext)
        for i, joint_id in enumerate(self.joint_ids):
            self.reading[6 * i:6 * i + 6] = data.f[joint_id].vector
        return self.reading
