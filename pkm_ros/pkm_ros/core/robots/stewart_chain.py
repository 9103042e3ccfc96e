"""Pinocchio closed chain of the seed 000 Stewart platform (the plant's full-fidelity model).

Spanning tree (nq = 25, nv = 24): the platform is a free flyer on the universe (mass mp, disc
inertia, COM at the platform joint plane); each leg is its own chain from the base, a
universal joint at b_i (axes: horizontal x_i perpendicular to the home leg, then y_i; z_i
along the home leg) carrying the cylinder (mb, ib, COM lio/2 above the base joint), then a
prismatic joint along the leg (coordinate = joint-to-joint length l_i) carrying the piston
(ma, ia, COM lio/2 below the platform joint). The spherical joint at the platform is a
loop closure: a 3D point contact (`pin.ContactType.CONTACT_3D`) between the piston's tip and
s_i on the platform, 18 constraint rows in all, 6 degrees of freedom.

Motor rotor and ball screw inertia enter as ``model.armature`` on each prismatic joint:
m_r = k^2 J_rotor + (2 pi / Lbs)^2 J_screw = 470.6 kg of reflected mass per leg; it dwarfs
the leg and platform masses (the motors see an almost constant, decoupled load).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pkm_ros.core.robots.stewart_geometry import (
    euler_zyx,
    leg_axes,
    rotation_zyx,
    universal_angles,
    universal_axes,
)

if TYPE_CHECKING:
    from pkm_ros.core.robots.stewart import Stewart


class StewartModel:
    """Pinocchio tree, loop closures and the index map of the Stewart platform.

    Attributes:
        model: The Pinocchio model.
        constraints: Six CONTACT_3D loop closures (piston tip to platform joint).
        frames: Universal-joint orientations R0_i (6, 3, 3).
        leg_q: Configuration index of each prismatic (leg-length) joint.
        leg_v: Velocity index of each prismatic joint (the actuated ones).
        universal_q: Configuration index of each universal joint's first angle.
        universal_v: Velocity index of each universal joint's first rate.
    """

    def __init__(self, robot: Stewart, include_motor_inertia: bool = True) -> None:
        p = robot.params
        model = pin.Model()
        model.name = robot.name
        model.gravity.linear = np.array([0.0, 0.0, -9.81])
        platform = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "platform")
        model.appendBodyToJoint(platform, pin.Inertia(
            p.platform_mass_kg, np.zeros(3),
            np.diag([p.platform_ixx_kg_m2, p.platform_ixx_kg_m2, p.platform_izz_kg_m2])),
            pin.SE3.Identity())
        self.frames = universal_axes(robot.base_points, robot.platform_points,
                                     robot.home_position)
        half_body = 0.5 * p.actuator_body_length_m
        cylinder = pin.Inertia(p.rotating_mass_kg, np.array([0.0, 0.0, half_body]), np.diag(
            [p.rotating_inertia_kg_m2, p.rotating_inertia_kg_m2, p.rotating_axial_inertia_kg_m2]))
        piston = pin.Inertia(p.actuating_mass_kg, np.array([0.0, 0.0, -half_body]), np.diag(
            [p.actuating_inertia_kg_m2, p.actuating_inertia_kg_m2,
             p.actuating_axial_inertia_kg_m2]))
        constraints = []
        leg_q, leg_v, universal_q, universal_v = [], [], [], []
        for i in range(6):
            placement = pin.SE3(self.frames[i], robot.base_points[i])
            universal = model.addJoint(0, pin.JointModelUniversal(np.array([1.0, 0.0, 0.0]),
                                                                  np.array([0.0, 1.0, 0.0])),
                                       placement, f"universal{i}")
            model.appendBodyToJoint(universal, cylinder, pin.SE3.Identity())
            leg = model.addJoint(universal, pin.JointModelPZ(), pin.SE3.Identity(), f"leg{i}")
            model.appendBodyToJoint(leg, piston, pin.SE3.Identity())
            universal_q.append(model.joints[universal].idx_q)
            universal_v.append(model.joints[universal].idx_v)
            leg_q.append(model.joints[leg].idx_q)
            leg_v.append(model.joints[leg].idx_v)
            if include_motor_inertia:
                model.armature[model.joints[leg].idx_v] = p.reflected_leg_mass_kg
            constraints.append(pin.RigidConstraintModel(
                pin.ContactType.CONTACT_3D, model, leg, pin.SE3.Identity(), platform,
                pin.SE3(np.eye(3), robot.platform_points[i]), pin.ReferenceFrame.LOCAL))
        self.model = model
        self.constraints = constraints
        self.leg_q = np.array(leg_q)
        self.leg_v = np.array(leg_v)
        self.universal_q = np.array(universal_q)
        self.universal_v = np.array(universal_v)
        self.robot = robot

    def state(self, X: np.ndarray, twist: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """Tree configuration and velocity (Q, V) of pose X with platform twist ``twist``.

        Args:
            X: Task pose (x, y, z, roll, pitch, yaw).
            twist: (p_dot [m/s], omega [rad/s]) in the world frame; None for rest.
        """
        robot = self.robot
        R = rotation_zyx(float(X[3]), float(X[4]), float(X[5]))
        position = robot.home_position + np.asarray(X[:3], dtype=float)
        twist = np.zeros(6) if twist is None else np.asarray(twist, dtype=float)
        Q = np.zeros(self.model.nq)
        V = np.zeros(self.model.nv)
        Q[0:3] = position
        Q[3:7] = pin.Quaternion(R).coeffs()
        V[0:3] = R.T @ twist[:3]
        V[3:6] = R.T @ twist[3:]
        for i in range(6):
            r = R @ robot.platform_points[i]
            leg = position + r - robot.base_points[i]
            length = float(np.linalg.norm(leg))
            u = leg / length
            q1, q2 = universal_angles(self.frames[i], u)
            Q[self.universal_q[i]:self.universal_q[i] + 2] = (q1, q2)
            Q[self.leg_q[i]] = length
            a1, a2 = leg_axes(self.frames[i], u)
            A = np.column_stack((length * np.cross(a1, u), length * np.cross(a2, u), u))
            rates = np.linalg.solve(A, twist[:3] + np.cross(twist[3:], r))
            V[self.universal_v[i]:self.universal_v[i] + 2] = rates[:2]
            V[self.leg_v[i]] = rates[2]
        return Q, V


def platform_pose(q: np.ndarray, height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Task pose X and rotation R from the free-flyer configuration q[0:7] (scalar math)."""
    x, y, z, w = float(q[3]), float(q[4]), float(q[5]), float(q[6])
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    r10 = 2.0 * (x * y + w * z)
    r00 = 1.0 - 2.0 * (y * y + z * z)
    R = np.array([
        [r00, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [r10, 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [r20, r21, r22],
    ])
    X = np.array([q[0], q[1], q[2] - height_m, *euler_zyx(R)])
    return X, R
