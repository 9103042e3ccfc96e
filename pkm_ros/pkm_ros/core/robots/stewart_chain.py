"""Full-fidelity plant of the seed 000 Stewart platform: Pinocchio closed chain + DC motors.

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

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pkm_ros.core.plant.base import Plant, check_end_stops
from pkm_ros.core.plant.closed_chain import ClosedChain
from pkm_ros.core.plant.dc_motor import DcMotorBallScrew
from pkm_ros.core.plant.sensors import Encoder
from pkm_ros.core.robots.stewart import euler_zyx
from pkm_ros.core.types import Measurement, Truth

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
        from pkm_ros.core.robots.stewart import universal_axes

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
        from pkm_ros.core.robots.stewart import leg_axes, rotation_zyx, universal_angles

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


class StewartPlant(Plant):
    """The platform as the truth: closed-chain dynamics, DC motors with drives, encoders.

    ``measure()`` gives what the drives have: quantized motor angles [rad] (4096 counts/rev,
    zero at home) and the motor currents [A] at the sample instant (exact: no current-sensor
    noise modelled); no velocity (the controller differentiates the encoder).
    End stops: a leg leaving its stroke raises EndStopError.
    """

    command_kind = "voltage"

    def __init__(self, robot: Stewart) -> None:
        p = robot.params
        self.robot = robot
        self.n_actuators = 6
        self.structure = StewartModel(robot)
        self.chain = ClosedChain(self.structure.model, self.structure.constraints,
                                 self.structure.leg_v, robot.integrator)
        self.motors = DcMotorBallScrew(
            6, resistance_ohm=p.resistance_ohm, inductance_h=p.inductance_h,
            torque_constant_n_m_per_a=p.torque_constant_n_m_per_a,
            back_emf_constant_v_s_per_rad=p.back_emf_constant_v_s_per_rad,
            transmission_rad_per_m=p.transmission_rad_per_m,
            current_limit_a=p.current_limit_a, supply_voltage_v=p.supply_voltage_v)
        self.encoders = Encoder(np.full(6, 2.0 * math.pi / p.encoder_counts_per_rev))
        self._measurement = Measurement(position=np.zeros(6), current=np.zeros(6))
        self._leg_q = np.zeros(6)
        self._leg_names = tuple(f"leg {i}" for i in range(6))
        self._leg_v = np.zeros(6)
        self._motor_angle = np.zeros(6)
        self._k = robot.k_rad_per_m
        self._universal_q2 = self.structure.universal_q + 1
        self._base_cols = np.ascontiguousarray(robot.base_points.T)
        self._platform_cols = np.ascontiguousarray(robot.platform_points.T)

    def reset(self, X0: np.ndarray) -> None:
        """Rest at pose ``X0``, zero currents; WorkspaceError outside the workspace."""
        self.robot.check_workspace(X0)
        Q, V = self.structure.state(X0)
        self.chain.set_state(Q, V)
        self.motors.reset()
        self._sync()

    def step(self, u: np.ndarray, dt_s: float) -> None:
        """Integrate one control period with the motor voltages ``u`` [V] held."""
        n, h = self.chain.substeps(dt_s)
        for _ in range(n):
            force = self.motors.substep(u, self._leg_q, self._leg_v, h)
            self.chain.advance(force, h)
            self._sync()
        check_end_stops(self._leg_names, self._leg_q, self.robot.leg_lower_m,
                        self.robot.leg_upper_m, "m")

    def _sync(self) -> None:
        np.take(self.chain.q, self.structure.leg_q, out=self._leg_q)
        np.take(self.chain.v, self.structure.leg_v, out=self._leg_v)

    def measure(self) -> Measurement:
        """Encoder motor angles [rad] and drive currents [A] (arrays reused every call)."""
        np.subtract(self._leg_q, self.robot.l_home_m, out=self._motor_angle)
        self._motor_angle *= self._k
        self._measurement.position = self.encoders.read(self._motor_angle)
        self._measurement.current[:] = self.motors.current
        return self._measurement

    def truth(self) -> Truth:
        """Platform pose (task coordinates) and Euler-rate velocity, motor angles and rates,
        leg forces [N] (means over the last substep) and the loop-closure gap [m]."""
        q, v = self.chain.q, self.chain.v
        X, R = platform_pose(q, self.robot.params.height_m)
        p_dot = R @ v[0:3]
        omega = R @ v[3:6]
        # Euler rates from omega = E [roll, pitch, yaw]_dot (ZYX)
        cp, sp = math.cos(X[4]), math.sin(X[4])
        cy, sy = math.cos(X[5]), math.sin(X[5])
        roll_dot = (cy * omega[0] + sy * omega[1]) / cp
        pitch_dot = -sy * omega[0] + cy * omega[1]
        yaw_dot = omega[2] + sp * roll_dot
        return Truth(
            task_position=X,
            task_velocity=np.array([p_dot[0], p_dot[1], p_dot[2], roll_dot, pitch_dot,
                                    yaw_dot]),
            actuator_position=self._k * (self._leg_q - self.robot.l_home_m),
            actuator_velocity=self._k * self._leg_v,
            actuator_effort=self.motors.effort.copy(),
            loop_closure_gap_m=self.loop_closure_gap(R),
        )

    def loop_closure_gap(self, R: np.ndarray | None = None) -> float:
        """Largest distance between a piston tip and its platform joint [m].

        The same quantity as `ClosedChain.loop_closure_gap`, vectorised over the legs
        (2x cheaper than six SE3 products); ``R`` is the platform rotation if known.
        """
        q = self.chain.q
        if R is None:
            R = platform_pose(q, self.robot.params.height_m)[1]
        q1 = q[self.structure.universal_q]
        q2 = q[self._universal_q2]
        c2 = np.cos(q2)
        local = np.array([np.sin(q2), -np.sin(q1) * c2, np.cos(q1) * c2])
        tips = np.einsum("ijk,ki->ji", self.structure.frames, local)
        tips *= self._leg_q
        tips += self._base_cols
        tips -= R @ self._platform_cols
        tips -= q[0:3, None]
        return float(np.sqrt(np.max(np.einsum("ij,ij->j", tips, tips))))
