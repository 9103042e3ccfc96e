"""2-DOF planar parallel stage of seed 001 (Cheung & Hung, AIM 2005): two linear motors on
one rail (d1 < d3) drive two links of equal length l that meet at an outer joint; a belt keeps
the end-effector platform from rotating.

Kinematics (l2 = l4 = l; the extracted seed lacks eq 1-2 and 6, reconstructed so that the
seed's start and end points come out exactly):
    s = (d3 - d1)/2,  h = sqrt(l^2 - s^2)
    FK:  x = (d1 + d3)/2,  y = dy + h
    IK:  d1 = x - sqrt(l^2 - (y - dy)^2),  d3 = x + sqrt(l^2 - (y - dy)^2)
    passive angles (eq 6): theta2 = atan2(h, s), theta4 = pi - theta2

Dynamics F_p = M_p(q) q_ddot + C_p(q, q_dot) (eq 3-14): the mechanism lies in a horizontal
plane, so there is no gravity. With the positions of the link centres of mass
rc2 = (d1 + r2 cos theta2, r2 sin theta2), rc4 = (d3 + r4 cos theta4, r4 sin theta4) and the
outer joint P = (x, h), each written r_i = f_i(q) with Jacobian J_i:
    M_p = m1 e1 e1^T + m3 e3 e3^T + sum_i m_i J_i^T J_i + I2 g2^T g2 + I4 g4^T g4
    C_p = sum_i m_i J_i^T (J_i_dot q_dot) + I2 g2^T (g2_dot q_dot) + I4 g4^T (g4_dot q_dot)
with g2 = d theta2 / dq, g4 = -g2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from pkm_ros.core.config import check_keys, physical, section
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.robots.base import Robot


@dataclass(frozen=True)
class Planar2DofParameters:
    """Geometry, inertia, actuators and sensors of the stage (all SI)."""

    l_m: float  # link length l2 = l4 [m]
    r2_m: float  # COM of link 2 from the slider-side joint [m]
    r4_m: float  # COM of link 4 from the slider-side joint [m]
    dy_m: float  # offset of G above the outer joint [m]
    m1_kg: float  # slider 1 (forcer + carriage) [kg]
    m3_kg: float  # slider 3 [kg]
    m2_kg: float  # link 2 [kg]
    m4_kg: float  # link 4 [kg]
    mp_kg: float  # end-effector platform [kg]
    I2_kg_m2: float  # link 2 about its COM [kg*m^2]
    I4_kg_m2: float  # link 4 about its COM [kg*m^2]
    d1_min_m: float
    d1_max_m: float
    d3_min_m: float
    d3_max_m: float


# every key of the robot YAML's ``parameters`` (from_config reads each one)
PARAMETER_KEYS = ("l", "r2", "r4", "dy", "m1", "m3", "m2", "m4", "mp", "I2", "I4", "d1_min",
                  "d1_max", "d3_min", "d3_max")


def from_config(data: dict[str, Any], where: str = "planar2dof") -> Planar2Dof:
    """Build the robot from its YAML mapping (``config/robots/planar2dof.yaml``)."""
    p = section(data, "parameters", where)
    w = f"{where}.parameters"
    check_keys(p, PARAMETER_KEYS, w)
    params = Planar2DofParameters(
        l_m=physical(p, "l", "m", w, positive=True),
        r2_m=physical(p, "r2", "m", w, positive=True),
        r4_m=physical(p, "r4", "m", w, positive=True),
        dy_m=physical(p, "dy", "m", w),
        m1_kg=physical(p, "m1", "kg", w, positive=True),
        m3_kg=physical(p, "m3", "kg", w, positive=True),
        m2_kg=physical(p, "m2", "kg", w, positive=True),
        m4_kg=physical(p, "m4", "kg", w, positive=True),
        mp_kg=physical(p, "mp", "kg", w, positive=True),
        I2_kg_m2=physical(p, "I2", "kg*m^2", w, positive=True),
        I4_kg_m2=physical(p, "I4", "kg*m^2", w, positive=True),
        d1_min_m=physical(p, "d1_min", "m", w),
        d1_max_m=physical(p, "d1_max", "m", w),
        d3_min_m=physical(p, "d3_min", "m", w),
        d3_max_m=physical(p, "d3_max", "m", w),
    )
    if not params.d1_min_m < params.d1_max_m < params.d3_min_m < params.d3_max_m:
        raise ConfigError(f"{w}: need d1_min < d1_max < d3_min < d3_max (seed 001 eq before 1)")
    if max(params.r2_m, params.r4_m) > params.l_m:
        raise ConfigError(f"{w}: r2 and r4 must not exceed l")
    return Planar2Dof(str(data.get("name", where)), params, data.get("plant") or {})


class Planar2Dof(Robot):
    """Kinematics and the paper's dynamic model of the seed 001 stage."""

    task_names = ("x", "y")
    command_kind = "effort"
    actuator_units = ("m", "m")
    command_units = ("N", "N")

    def __init__(self, name: str, params: Planar2DofParameters,
                 plant_section: dict[str, Any] | None = None) -> None:
        self.name = name
        self.params = params
        self.plant_section = plant_section or {}
        self.actuator_names = ("d1", "d3")
        self.actuator_lower = np.array([params.d1_min_m, params.d3_min_m])
        self.actuator_upper = np.array([params.d1_max_m, params.d3_max_m])

    # -- kinematics -------------------------------------------------------------------------
    def ik(self, X: np.ndarray) -> np.ndarray:
        """Actuator positions [m] for G = (x, y) [m]; the elbow-up branch with d1 < d3."""
        x, y = float(X[0]), float(X[1])
        height = y - self.params.dy_m
        half_span_sq = self.params.l_m ** 2 - height ** 2
        if not (np.isfinite(x) and np.isfinite(y)) or height <= 0.0 or half_span_sq <= 0.0:
            raise WorkspaceError(
                f"target (x, y) = ({x:.6g}, {y:.6g}) m is unreachable: need "
                f"0 < y - dy < l = {self.params.l_m:g} m")
        half_span = np.sqrt(half_span_sq)
        return np.array([x - half_span, x + half_span])

    def fk(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """G = (x, y) [m] for actuator positions (d1, d3) [m] (closed form; guess unused)."""
        _s, h = self._half_span_and_height(q)
        return np.array([0.5 * (q[0] + q[1]), self.params.dy_m + h])

    def passive_angles(self, q: np.ndarray) -> tuple[float, float]:
        """Passive link angles (theta2, theta4) [rad] from the rail direction (eq 6)."""
        s, h = self._half_span_and_height(q)
        theta2 = float(np.arctan2(h, s))
        return theta2, float(np.pi - theta2)

    def inverse_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_m = d(d1, d3)/d(x, y); singular when the links are collinear with the rail."""
        height, half_span = self._height_and_half_span(X)
        c = height / half_span
        return np.array([[1.0, c], [1.0, -c]])

    def inverse_jacobian_dot(self, X: np.ndarray, X_dot: np.ndarray) -> np.ndarray:
        """dJ_m/dt along X_dot: d(h/w)/dy = l^2 / w^3 with w = sqrt(l^2 - h^2)."""
        _, half_span = self._height_and_half_span(X)
        rate = self.params.l_m ** 2 / half_span ** 3 * float(X_dot[1])
        return np.array([[0.0, rate], [0.0, -rate]])

    def _height_and_half_span(self, X: np.ndarray) -> tuple[float, float]:
        height = float(X[1]) - self.params.dy_m
        half_span_sq = self.params.l_m ** 2 - height ** 2
        if half_span_sq <= 0.0:
            raise WorkspaceError(f"pose y = {float(X[1]):.6g} m is at or past the workspace edge")
        return height, float(np.sqrt(half_span_sq))

    def _half_span_and_height(self, q: np.ndarray) -> tuple[float, float]:
        s = 0.5 * (float(q[1]) - float(q[0]))
        height_sq = self.params.l_m ** 2 - s * s
        if s <= 0.0 or height_sq <= 0.0:
            raise WorkspaceError(
                f"actuators (d1, d3) = ({float(q[0]):.6g}, {float(q[1]):.6g}) m give no assembly:"
                f" need 0 < d3 - d1 < 2 l")
        return s, float(np.sqrt(height_sq))

    # -- the paper's dynamic model (eq 3-14) ---------------------------------------------------
    def _coupling_terms(self, q: np.ndarray
                        ) -> tuple[float, float, list[tuple[float, float, float, float]], float]:
        """s, h and, per moving point, (mass, x-row of J, y-row slope) of the model.

        With ds/dq = (-1/2, 1/2): the y-row of every point Jacobian is slope * (1, -1) and
        g2 = d theta2/dq = (1, -1) / (2 h). Scalars, because 2x2 numpy calls cost more than the
        arithmetic.
        """
        p = self.params
        s, h = self._half_span_and_height(q)
        k2, k4 = p.r2_m / (2.0 * p.l_m), p.r4_m / (2.0 * p.l_m)
        slope = s / (2.0 * h)
        points = [
            (p.m2_kg, 1.0 - k2, k2, 2.0 * k2 * slope),   # rc2: x-row (1 - k2, k2)
            (p.m4_kg, k4, 1.0 - k4, 2.0 * k4 * slope),   # rc4: x-row (k4, 1 - k4)
            (p.mp_kg, 0.5, 0.5, slope),                  # P:   x-row (1/2, 1/2)
        ]
        return s, h, points, 1.0 / (2.0 * h)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M_p(q) [kg] in actuator space (eq 3)."""
        p = self.params
        _, _, points, g2 = self._coupling_terms(q)
        rotary = (p.I2_kg_m2 + p.I4_kg_m2) * g2 * g2
        m11, m13, m33 = p.m1_kg + rotary, -rotary, p.m3_kg + rotary
        for mass, jx1, jx3, jy in points:
            m11 += mass * (jx1 * jx1 + jy * jy)
            m13 += mass * (jx1 * jx3 - jy * jy)
            m33 += mass * (jx3 * jx3 + jy * jy)
        return np.array([[m11, m13], [m13, m33]])

    def velocity_coupling(self, q: np.ndarray, q_dot: np.ndarray) -> np.ndarray:
        """C_p(q, q_dot) [N]: the velocity-dependent actuator forces (eq 3).

        Every point accelerates only along y when q_ddot = 0, with h_ddot = -s_dot^2 l^2/h^3
        (scaled by r/l for the link COMs); theta2_ddot = -s s_dot^2 / h^3 and link 4 turns
        with -theta2, so both links contribute (I2 + I4) g2 theta2_ddot.
        """
        p = self.params
        s, h, points, g2 = self._coupling_terms(q)
        s_dot = 0.5 * (float(q_dot[1]) - float(q_dot[0]))
        h_ddot = -(s_dot * s_dot) * p.l_m * p.l_m / (h * h * h)
        scale = (p.r2_m / p.l_m, p.r4_m / p.l_m, 1.0)
        c = (p.I2_kg_m2 + p.I4_kg_m2) * g2 * (-s * s_dot * s_dot / (h * h * h))
        for (mass, _, _, jy), a in zip(points, scale):
            c += mass * jy * a * h_ddot
        return np.array([c, -c])

    def inverse_dynamics(self, q: np.ndarray, q_dot: np.ndarray, q_ddot: np.ndarray) -> np.ndarray:
        """F_p = M_p(q) q_ddot + C_p(q, q_dot) [N] (eq 3)."""
        return self.mass_matrix(q) @ q_ddot + self.velocity_coupling(q, q_dot)

    # -- full chain state and plant -----------------------------------------------------------
    def chain_state(self, q: np.ndarray, q_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio (Q, V) of the tree [d1, theta2, d3, theta4, Px, Py] from actuator state."""
        s, h = self._half_span_and_height(q)
        theta2, theta4 = self.passive_angles(q)
        s_dot = 0.5 * (float(q_dot[1]) - float(q_dot[0]))
        theta2_dot = -s_dot / h
        Q = np.array([q[0], theta2, q[1], theta4, 0.5 * (q[0] + q[1]), h])
        V = np.array([q_dot[0], theta2_dot, q_dot[1], -theta2_dot,
                      0.5 * (q_dot[0] + q_dot[1]), -s * s_dot / h])
        return Q, V

    def build_pinocchio(self) -> tuple[pin.Model, list[pin.RigidConstraintModel]]:
        """Spanning tree (two slider-link chains + a translating platform) and loop closures.

        The platform hangs from the world on two prismatic joints (the belt constraint: it
        translates only); each link tip is closed onto the platform's joint point by a 3D
        point contact, whose z rows are structurally zero in this planar mechanism.
        """
        p = self.params
        model = pin.Model()
        model.name = self.name
        tiny = pin.Inertia(1e-9, np.zeros(3), 1e-12 * np.eye(3))

        def point_body(mass: float) -> pin.Inertia:
            return pin.Inertia(mass, np.zeros(3), 1e-9 * np.eye(3))

        def link(mass: float, com: float, inertia: float) -> pin.Inertia:
            return pin.Inertia(mass, np.array([com, 0.0, 0.0]), inertia * np.eye(3))

        identity = pin.SE3.Identity()
        d1 = model.addJoint(0, pin.JointModelPX(), identity, "d1")
        model.appendBodyToJoint(d1, point_body(p.m1_kg), identity)
        theta2 = model.addJoint(d1, pin.JointModelRZ(), identity, "theta2")
        model.appendBodyToJoint(theta2, link(p.m2_kg, p.r2_m, p.I2_kg_m2), identity)
        d3 = model.addJoint(0, pin.JointModelPX(), identity, "d3")
        model.appendBodyToJoint(d3, point_body(p.m3_kg), identity)
        theta4 = model.addJoint(d3, pin.JointModelRZ(), identity, "theta4")
        model.appendBodyToJoint(theta4, link(p.m4_kg, p.r4_m, p.I4_kg_m2), identity)
        px = model.addJoint(0, pin.JointModelPX(), identity, "platform_x")
        model.appendBodyToJoint(px, tiny, identity)
        py = model.addJoint(px, pin.JointModelPY(), identity, "platform_y")
        model.appendBodyToJoint(py, point_body(p.mp_kg), identity)
        tip = pin.SE3(np.eye(3), np.array([p.l_m, 0.0, 0.0]))
        constraints = [
            pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, link_joint, tip, py,
                                     identity, pin.ReferenceFrame.LOCAL)
            for link_joint in (theta2, theta4)
        ]
        return model, constraints

    def mechanism(self) -> Mechanism:
        """The closed chain for the plant: sliders d1, d3 driven, the platform point G as the
        ``platform`` frame (task pose G = platform + (0, dy))."""
        model, constraints = self.build_pinocchio()
        py = model.getJointId("platform_y")
        model.addFrame(pin.Frame("platform", py, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        dy = self.params.dy_m

        def state_from_task(X: np.ndarray, X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return self.chain_state(self.ik(X), self.inverse_jacobian(X) @ X_dot)

        def task_from_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return np.array([q[4], q[5] + dy]), np.array([v[4], v[5]])

        return Mechanism(
            model=model, constraints=constraints, actuator_names=self.actuator_names,
            actuated_joints=("d1", "d3"), actuator_units=self.actuator_units,
            actuator_ratio=np.ones(2), joint_home=np.zeros(2),
            joint_lower=self.actuator_lower.copy(), joint_upper=self.actuator_upper.copy(),
            task_names=self.task_names, state_from_task=state_from_task,
            task_from_state=task_from_state, check_pose=self.check_workspace)
