"""H-4 5-axis hybrid of seed 003: a Pierrot/Company H4 (four rotary motors, rear arms,
forearm parallelograms, articulated travelling plate) plus a tilting rotary table.

The seed gives no geometry or masses; the values are the set proposed in shared notes
pkm-parameters.md section 4.3, every one stated in ``config/robots/h4.yaml`` with its reason.

Frames (world W: z up, gravity along -z). The H4 is wall-mounted so that its rotation axis
e = +y_W is horizontal (notes 4.3: "the H4 rotation theta is used as a tool tilt"): its four
motors lie in the plane y = base_y, the travelling plate hangs in front of them (y < base_y).
Task coordinates X = (x, y, z, pitch, alpha) [m, m, m, rad, rad]: the tool-tip position in W,
the tool tilt theta about +y_W (the tool axis is d(theta) = (-sin theta, 0, -cos theta), i.e.
R_tool = Ry(theta), so theta is the ZYX pitch), and the table angle alpha about +x_W.

Chain i (i = 1..4 at the corners of the motor square, azimuth a_i = 45, 135, 225, 315 deg in
the wall plane):
    u_i = (cos a_i, 0, sin a_i), w_i = e x u_i = (sin a_i, 0, -cos a_i)   radial, motor axis
    A_i = o + R_m u_i                                    motor axis point (o: square centre)
    C_i = A_i + L (cos q_i u_i - sin q_i e)              elbow (q_i away from the wall)
    |B_i - C_i| = l                                      parallelogram centre line
Travelling plate (notes 4.3, Pierrot & Company 1999): two side bars, each held by two chains
(chains 2, 3 the left bar P1, chains 1, 4 the right bar P2) and kept from rotating by their
two parallelograms of perpendicular motor axes, joined by the central bar of length c through
two revolute joints of axis e. The central bar (carrying the tool) turns by theta; the side
bars' relative displacement across it is c sin theta (theta = asin(Delta / c)). With
b(theta) = Ry(theta) x_W = (cos theta, 0, -sin theta) and p the central bar's centre:
    X_tip = p + l_t d(theta),  P_1,2 = p -+ (c/2) b(theta),  B_i = P_side(i) + s_i
with s_i = (0, 0, +-h_s) the attachment offsets along the side bar (h_s = half its length).
So B_i = X_tip + r_i(theta) + s_i, r_i = sigma_i (c/2) b - l_t d, dB_i/dtheta = k_i = e x r_i.

Kinematics (as VELOCE's, eq 4-5 of seed 003):
    IK per chain: E cos q + F sin q + G = 0, (rho, tau, zeta) = B_i - A_i in (u_i, w_i, e),
        E = -2 L rho, F = 2 L zeta, G = rho^2 + tau^2 + zeta^2 + L^2 - l^2,
        q = atan2(F, E) + acos(-G / hypot(E, F))            (elbow away from the plate)
    Equiprojectivity on each forearm: q_dot = J_m X_dot with rows A_i / D_i,
        A_i = [s_i^T, s_i . k_i],  s_i = B_i - C_i,  D_i = s_i . g_i,  g_i = dC_i/dq_i
    q_ddot_i = (s_i . B_ddot_i + |s_dot_i|^2 - (s_i . h_i) q_dot_i^2) / D_i,  h_i = dg_i/dq_i,
        B_ddot_i = X_ddot_tip + k_i theta_ddot - r_i theta_dot^2
    FK: Newton on the inverse Jacobian, X += J_m^-1 (q - IK(X)).
    The table is its own joint: its motor angle is alpha (ratio 1, J_m row 5 = e_5).

Paper model (eq 1, the seed's Lagrangian simplifications as for seed 004: half of each
forearm at its elbow, half at its plate attachment, forearm inertia neglected). Operational
space of the H4, X_h = (x, y, z, theta):
    tau_h = Ia q_ddot + G_a(q) + F q_dot + J_m^-T (M_x X_ddot + n_x + G_x)
    M_x = sum_b m_b [[I3, k_b], [k_b^T, k_b . k_b]] + I_rot e_4 e_4^T
    n_x = theta_dot^2 sum_b m_b [kappa_b; k_b . kappa_b],  G_x = -sum_b m_b [g; k_b . g]
    G_a,i = ma_ra (sin q_i g . u_i + cos q_i g . e)
over the point masses b of the plate: the side bars with their half forearms (translating,
k = e x r_i, kappa = -r_i) and the central bar and tool (rotating with theta, k = e x r,
kappa = -r); I_rot is their inertia about e. In joint space B = Ia I + J_m^-T M_x J_m^-1,
and the task-space inertia of eq 10 is Lambda = M_d = J_m^T B J_m = Ia J_m^T J_m + M_x.
The table has no model: seed 003 drives it with a PD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import check_keys, physical, physical_per_joint, section
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.robots.base import Robot

AZIMUTHS_RAD = np.deg2rad([45.0, 135.0, 225.0, 315.0])  # motor square corners (notes 4.3)
SIDE = np.array([1.0, -1.0, -1.0, 1.0])  # sigma_i: chains 1, 4 hold P2 (+), chains 2, 3 P1 (-)
AXIS = np.array([0.0, 1.0, 0.0])  # e: the H4 rotation axis in the world
TABLE_AXIS = np.array([1.0, 0.0, 0.0])  # the table's tilt axis in the world
TASK_NAMES = ("x", "y", "z", "pitch", "alpha")


@dataclass(frozen=True)
class H4Parameters:
    """Geometry, bodies and strokes of the H-4 and its table (all SI)."""

    base_origin_m: np.ndarray  # o: centre of the motor square in W [m] (3)
    motor_half_side_m: float  # half the side of the motor square [m]
    rear_arm_length_m: float  # L [m]
    forearm_length_m: float  # l: parallelogram centre-line length [m]
    side_bar_length_m: float  # 2 h_s: attachment spacing along a side bar [m]
    central_bar_length_m: float  # c: distance of the central bar's two revolute axes [m]
    tool_length_m: float  # l_t: tool tip from the central bar's centre [m]
    q_min_rad: float  # H4 motor end stop [rad]
    q_max_rad: float  # [rad]
    pitch_limit_rad: float  # |theta| stroke of the central bar's revolute joints [rad]
    table_pivot_m: np.ndarray  # a point of the table axis in W [m] (3)
    alpha_limit_rad: float  # |alpha| stroke of the table [rad]
    home_pose: np.ndarray  # FK start (x, y, z, pitch, alpha) [m, rad] (5)
    gravity_m_s2: float  # along -z_W [m/s^2]
    rear_arm_mass_kg: float
    rear_arm_com_m: float  # from the motor axis [m]
    rear_arm_inertia_kg_m2: float  # about the motor axis [kg*m^2]
    rotor_inertia_kg_m2: float  # motor + gearhead reflected to the arm [kg*m^2]
    forearm_mass_kg: float  # one parallelogram [kg]
    forearm_inertia_kg_m2: float  # one parallelogram about its centre, across [kg*m^2]
    side_bar_mass_kg: float  # each [kg]
    central_bar_mass_kg: float
    central_bar_inertia_kg_m2: float  # about its centre, axis e [kg*m^2]
    tool_mass_kg: float
    tool_com_m: float  # from the central bar's centre along d [m]
    tool_inertia_kg_m2: float  # about its centre of mass, axis e [kg*m^2]
    viscous_friction_n_m_s: np.ndarray  # F of eq 1 per H4 motor [N*m*s/rad] (4)
    table_inertia_kg_m2: float  # table + rotor about the table axis [kg*m^2]
    table_mass_kg: float  # table (centre of mass on the axis) [kg]
    workpiece_mass_kg: float
    workpiece_com_m: np.ndarray  # in the table frame [m] (3)
    workpiece_inertia_kg_m2: float  # about its centre of mass (each axis) [kg*m^2]

    @property
    def motor_radius_m(self) -> float:
        """R_m: motor axis points from the square's centre [m]."""
        return self.motor_half_side_m * math.sqrt(2.0)


# every key of the robot YAML's ``parameters`` (from_config reads each one)
PARAMETER_KEYS = ("base_origin", "motor_half_side", "rear_arm_length", "forearm_length",
                  "side_bar_length", "central_bar_length", "tool_length", "q_min", "q_max",
                  "pitch_limit", "table_pivot", "alpha_limit", "home_pose", "gravity",
                  "rear_arm_mass", "rear_arm_com", "rear_arm_inertia", "rotor_inertia",
                  "forearm_mass", "forearm_inertia", "side_bar_mass", "central_bar_mass",
                  "central_bar_inertia", "tool_mass", "tool_com", "tool_inertia",
                  "viscous_friction", "table_inertia", "table_mass", "workpiece_mass",
                  "workpiece_com", "workpiece_inertia")


def from_config(data: dict[str, Any], where: str = "h4") -> H4:
    """Build the robot from its YAML mapping (``config/robots/h4.yaml``)."""
    p = section(data, "parameters", where)
    w = f"{where}.parameters"
    check_keys(p, PARAMETER_KEYS, w)

    def pos(key: str, unit: str) -> float:
        return physical(p, key, unit, w, positive=True)

    params = H4Parameters(
        base_origin_m=physical_per_joint(p, "base_origin", "m", w, 3, minimum=None),
        motor_half_side_m=pos("motor_half_side", "m"),
        rear_arm_length_m=pos("rear_arm_length", "m"),
        forearm_length_m=pos("forearm_length", "m"),
        side_bar_length_m=pos("side_bar_length", "m"),
        central_bar_length_m=pos("central_bar_length", "m"),
        tool_length_m=pos("tool_length", "m"),
        q_min_rad=physical(p, "q_min", "rad", w),
        q_max_rad=physical(p, "q_max", "rad", w),
        pitch_limit_rad=pos("pitch_limit", "rad"),
        table_pivot_m=physical_per_joint(p, "table_pivot", "m", w, 3, minimum=None),
        alpha_limit_rad=pos("alpha_limit", "rad"),
        home_pose=physical_per_joint(p, "home_pose", "m, m, m, rad, rad", w, 5, minimum=None),
        gravity_m_s2=physical(p, "gravity", "m/s^2", w),
        rear_arm_mass_kg=pos("rear_arm_mass", "kg"),
        rear_arm_com_m=pos("rear_arm_com", "m"),
        rear_arm_inertia_kg_m2=pos("rear_arm_inertia", "kg*m^2"),
        rotor_inertia_kg_m2=pos("rotor_inertia", "kg*m^2"),
        forearm_mass_kg=pos("forearm_mass", "kg"),
        forearm_inertia_kg_m2=pos("forearm_inertia", "kg*m^2"),
        side_bar_mass_kg=pos("side_bar_mass", "kg"),
        central_bar_mass_kg=pos("central_bar_mass", "kg"),
        central_bar_inertia_kg_m2=pos("central_bar_inertia", "kg*m^2"),
        tool_mass_kg=pos("tool_mass", "kg"),
        tool_com_m=physical(p, "tool_com", "m", w),
        tool_inertia_kg_m2=pos("tool_inertia", "kg*m^2"),
        viscous_friction_n_m_s=physical_per_joint(p, "viscous_friction", "N*m*s/rad", w, 4),
        table_inertia_kg_m2=pos("table_inertia", "kg*m^2"),
        table_mass_kg=pos("table_mass", "kg"),
        workpiece_mass_kg=pos("workpiece_mass", "kg"),
        workpiece_com_m=physical_per_joint(p, "workpiece_com", "m", w, 3, minimum=None),
        workpiece_inertia_kg_m2=pos("workpiece_inertia", "kg*m^2"),
    )
    validate_parameters(params, w)
    return H4(str(data.get("name", where)), params, data.get("plant") or {})


def validate_parameters(p: H4Parameters, where: str) -> None:
    """Raise ConfigError naming the field if the parameters cannot describe the robot."""
    if not p.q_min_rad < p.q_max_rad:
        raise ConfigError(f"{where}.q_min: must be below q_max ({p.q_min_rad:g} >= "
                          f"{p.q_max_rad:g})")
    if p.pitch_limit_rad >= 0.5 * math.pi:
        raise ConfigError(f"{where}.pitch_limit: must be below pi/2 (the central bar would "
                          "fold onto a side bar)")
    if p.rear_arm_com_m > p.rear_arm_length_m:
        raise ConfigError(f"{where}.rear_arm_com: must not exceed rear_arm_length")
    if p.rear_arm_inertia_kg_m2 < p.rear_arm_mass_kg * p.rear_arm_com_m ** 2:
        raise ConfigError(f"{where}.rear_arm_inertia: below m r^2 about the motor axis")
    if p.gravity_m_s2 < 0.0:
        raise ConfigError(f"{where}.gravity: must be >= 0 (it acts along -z)")
    if not 0.0 <= p.tool_com_m <= p.tool_length_m:
        raise ConfigError(f"{where}.tool_com: must lie on the tool, in [0, tool_length]")


class H4(Robot):
    """Kinematics and the seed 003 paper model of the H-4 + table; builds the Pinocchio plant.

    The four H4 chains are evaluated together on (4, 3) arrays; the table is a 1-DOF joint
    whose actuator is alpha itself.
    """

    task_names = TASK_NAMES
    command_kind = "effort"

    def __init__(self, name: str, params: H4Parameters,
                 plant_section: dict[str, Any] | None = None) -> None:
        self.name = name
        self.params = params
        self.plant_section = plant_section or {}
        self.actuator_names = ("q1", "q2", "q3", "q4", "table")
        self.actuator_units = ("rad",) * 5
        self.command_units = ("N*m",) * 5
        self.actuator_lower = np.array([params.q_min_rad] * 4 + [-params.alpha_limit_rad])
        self.actuator_upper = np.array([params.q_max_rad] * 4 + [params.alpha_limit_rad])
        self.home_pose = np.array(params.home_pose, dtype=float)
        self.gravity = np.array([0.0, 0.0, -params.gravity_m_s2])
        a = AZIMUTHS_RAD
        self.radial = np.stack([np.cos(a), np.zeros(4), np.sin(a)], axis=1)  # u_i
        self.tangential = np.cross(AXIS, self.radial)  # w_i = e x u_i (motor axes)
        self.base_points = params.base_origin_m + params.motor_radius_m * self.radial  # A_i
        h_s = 0.5 * params.side_bar_length_m
        self.attachments = np.stack([np.zeros(4), np.zeros(4), h_s * np.sign(self.radial[:, 2])],
                                    axis=1)  # s_i: along the side bar, towards the motor
        self._L = params.rear_arm_length_m
        self._l2 = params.forearm_length_m ** 2
        half_forearm = 0.5 * params.forearm_mass_kg
        # paper model (eq 1): split forearms, arms about fixed axes
        self.paper_arm_inertia = (params.rotor_inertia_kg_m2 + params.rear_arm_inertia_kg_m2
                                  + half_forearm * self._L ** 2)  # Ia [kg*m^2]
        self.paper_arm_moment = (params.rear_arm_mass_kg * params.rear_arm_com_m
                                 + half_forearm * self._L)  # ma_ra [kg*m]
        self.paper_side_mass = params.side_bar_mass_kg + 2.0 * half_forearm  # per side [kg]
        self.paper_rotary_inertia = (params.central_bar_inertia_kg_m2
                                     + params.tool_inertia_kg_m2)  # about e [kg*m^2]
        self._g_u = self.radial @ self.gravity  # g . u_i [m/s^2]
        self._g_e = float(AXIS @ self.gravity)  # g . e [m/s^2]

    # -- plate geometry ------------------------------------------------------------------------
    def plate_vectors(self, pitch: float) -> tuple[np.ndarray, np.ndarray]:
        """b(theta) (central bar direction) and d(theta) (tool axis, towards the tip)."""
        c, s = math.cos(pitch), math.sin(pitch)
        return np.array([c, 0.0, -s]), np.array([-s, 0.0, -c])

    def _side_offsets(self, pitch: float) -> np.ndarray:
        """r_i = P_side(i) - X_tip = sigma_i (c/2) b - l_t d, (4, 3) [m]."""
        b, d = self.plate_vectors(pitch)
        return np.outer(SIDE * 0.5 * self.params.central_bar_length_m, b) \
            - self.params.tool_length_m * d

    def _check_pose(self, X: np.ndarray) -> np.ndarray:
        try:
            X = np.asarray(X, dtype=float).reshape(5)
        except (TypeError, ValueError):
            raise WorkspaceError(f"pose {X!r} is not 5 values ({', '.join(TASK_NAMES)})") \
                from None
        if not np.all(np.isfinite(X)):
            raise WorkspaceError(f"pose {_fmt(X)} is not finite")
        p = self.params
        if abs(X[3]) > p.pitch_limit_rad:
            raise WorkspaceError(f"pose {_fmt(X)}: pitch = {X[3]:.6g} rad outside the central "
                                 f"bar's stroke +-{p.pitch_limit_rad:g} rad")
        if abs(X[4]) > p.alpha_limit_rad:
            raise WorkspaceError(f"pose {_fmt(X)}: alpha = {X[4]:.6g} rad outside the table's "
                                 f"stroke +-{p.alpha_limit_rad:g} rad")
        return X

    def _chains(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        """IK of the H4 part of the checked pose X: q (4), s = B - C, g = dC/dq, h = dg/dq,
        D = s . g and r_i, each (4, 3) or (4,)."""
        L = self._L
        r = self._side_offsets(float(X[3]))
        delta = X[:3] + r + self.attachments - self.base_points  # B_i - A_i
        rho = np.einsum("ij,ij->i", delta, self.radial)
        zeta = delta @ AXIS
        E, F = -2.0 * L * rho, 2.0 * L * zeta
        G = np.einsum("ij,ij->i", delta, delta) + L * L - self._l2
        c = -G / np.hypot(E, F)
        if np.any(np.abs(c) >= 1.0):
            i = int(np.argmax(np.abs(c) >= 1.0))
            raise WorkspaceError(f"pose {_fmt(X)} is out of reach of chain {i + 1}")
        q = np.arctan2(F, E) + np.arccos(c)
        q = np.where(q > math.pi, q - 2.0 * math.pi, q)
        cq, sq = np.cos(q)[:, None], np.sin(q)[:, None]
        g = L * (-sq * self.radial - cq * AXIS)
        h = L * (-cq * self.radial + sq * AXIS)
        s = delta - L * (cq * self.radial - sq * AXIS)
        D = np.einsum("ij,ij->i", s, g)
        if np.any(np.abs(D) < 1e-9):
            raise WorkspaceError(f"pose {_fmt(X)} is at a serial singularity (an arm in line "
                                 "with its forearm)")
        return q, s, g, h, D, r

    # -- kinematics ----------------------------------------------------------------------------
    def ik(self, X: np.ndarray) -> np.ndarray:
        """Actuator angles (q1..q4, table) [rad] for X = (x, y, z, pitch, alpha).

        Raises:
            WorkspaceError: Not 5 finite values, pitch or alpha outside its stroke (naming
                the coordinate), or out of reach of a chain (naming the chain).
        """
        X = self._check_pose(X)
        q = np.empty(5)
        q[:4] = self._chains(X)[0]
        q[4] = X[4]
        return q

    def h4_jacobian(self, X: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """J_m of the H4 part (4 x 4, q_dot = J_m (x_dot, y_dot, z_dot, pitch_dot)) and the
        chain vectors it came from."""
        chains = self._chains(self._check_pose(X))
        _, s, _, _, D, r = chains
        k = np.cross(AXIS, r)
        A = np.empty((4, 4))
        A[:, :3] = s
        A[:, 3] = np.einsum("ij,ij->i", s, k)
        return A / D[:, None], chains

    def inverse_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_m (5 x 5) with q_dot = J_m X_dot: the H4 block (equiprojectivity) and 1 for the
        table."""
        J = np.zeros((5, 5))
        J[:4, :4] = self.h4_jacobian(X)[0]
        J[4, 4] = 1.0
        return J

    def _rates(self, chains: tuple[np.ndarray, ...], J: np.ndarray,
               X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """q_dot, s_dot (4, 3), k_i (4, 3) and B_dot (4, 3) of the H4 chains at X_dot."""
        _, _, g, _, _, r = chains
        k = np.cross(AXIS, r)
        q_dot = J @ X_dot[:4]
        B_dot = X_dot[:3] + X_dot[3] * k
        s_dot = B_dot - g * q_dot[:, None]
        return q_dot, s_dot, k, B_dot

    def h4_jacobian_dot_times(self, X: np.ndarray, X_dot: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J_m, q_dot, J_m_dot X_dot) of the H4 part (eq 5's velocity term), by
        d2/dt2 |s_i|^2 = 0 with X_ddot = 0."""
        X_dot = np.asarray(X_dot, dtype=float)
        J, chains = self.h4_jacobian(X)
        _, s, _, h, D, r = chains
        q_dot, s_dot, _, _ = self._rates(chains, J, X_dot)
        B_ddot = -r * X_dot[3] ** 2
        jdot_xdot = (np.einsum("ij,ij->i", s, B_ddot) + np.einsum("ij,ij->i", s_dot, s_dot)
                     - np.einsum("ij,ij->i", s, h) * q_dot ** 2) / D
        return J, q_dot, jdot_xdot

    def inverse_jacobian_dot(self, X: np.ndarray, X_dot: np.ndarray) -> np.ndarray:
        """dJ_m/dt along X_dot (5 x 5; the table row is constant):
        d/dt (A_i / D_i) = A_dot_i / D_i - A_i D_dot_i / D_i^2."""
        X_dot = np.asarray(X_dot, dtype=float)
        J, chains = self.h4_jacobian(X)
        _, s, g, h, D, r = chains
        q_dot, s_dot, k, _ = self._rates(chains, J, X_dot)
        k_dot = -r * X_dot[3]  # dk/dt = e x (e x r) theta_dot = -r theta_dot (r ⊥ e)
        A = J * D[:, None]
        A_dot = np.empty((4, 4))
        A_dot[:, :3] = s_dot
        A_dot[:, 3] = np.einsum("ij,ij->i", s_dot, k) + np.einsum("ij,ij->i", s, k_dot)
        D_dot = np.einsum("ij,ij->i", s_dot, g) + np.einsum("ij,ij->i", s, h) * q_dot
        out = np.zeros((5, 5))
        out[:4, :4] = A_dot / D[:, None] - A * (D_dot / D ** 2)[:, None]
        return out

    def joint_reference(self, X: np.ndarray, X_dot: np.ndarray,
                        X_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q = IK(X), q_dot = J_m X_dot, q_ddot = J_m X_ddot + J_m_dot X_dot (eq 4-5)."""
        X_dot, X_ddot = np.asarray(X_dot, dtype=float), np.asarray(X_ddot, dtype=float)
        J, q_dot4, jdot_xdot = self.h4_jacobian_dot_times(X, X_dot)
        q = self.ik(X)
        q_dot = np.append(q_dot4, X_dot[4])
        q_ddot = np.append(J @ X_ddot[:4] + jdot_xdot, X_ddot[4])
        return q, q_dot, q_ddot

    def fk(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Pose X for the actuator angles q [rad]: Newton on the inverse Jacobian from
        ``guess`` (else the home pose), X += J_m^-1 (q - IK(X)).

        Raises:
            WorkspaceError: q is not 5 finite values, or no assembly converges near the
                guess or the home pose.
        """
        try:
            q = np.asarray(q, dtype=float).reshape(5)
        except (TypeError, ValueError):
            raise WorkspaceError(f"actuators {q!r} are not 5 values") from None
        if not np.all(np.isfinite(q)):
            raise WorkspaceError(f"actuators q = {_fmt(q)} rad are not finite")
        starts = [self.home_pose] if guess is None else [guess, self.home_pose]
        for start in starts:
            X = np.array(start, dtype=float)
            X[4] = q[4]
            try:
                for _ in range(30):
                    J, chains = self.h4_jacobian(X)
                    residual = q[:4] - chains[0]
                    X[:4] += np.linalg.solve(J, residual)
                    if np.max(np.abs(residual)) < 1e-13:
                        return X
            except (WorkspaceError, np.linalg.LinAlgError):
                continue
        raise WorkspaceError(f"actuators q = {_fmt(q)} rad give no assembly of the plate")

    # -- the paper's model (eq 1) --------------------------------------------------------------
    def _plate_points(self, pitch: float, r: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point masses of the plate: masses (m,), k = d(position)/d theta (m, 3) and
        kappa = dk/d theta (m, 3): two side groups (translating), central bar, tool."""
        p = self.params
        _, d = self.plate_vectors(pitch)
        left, right = int(np.argmax(SIDE < 0)), int(np.argmax(SIDE > 0))
        r_c = -p.tool_length_m * d  # central bar centre - tip
        r_t = (p.tool_com_m - p.tool_length_m) * d  # tool centre of mass - tip
        offsets = np.stack([r[left], r[right], r_c, r_t])
        masses = np.array([self.paper_side_mass, self.paper_side_mass, p.central_bar_mass_kg,
                           p.tool_mass_kg])
        return masses, np.cross(AXIS, offsets), -offsets

    def task_model(self, X: np.ndarray, X_dot: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The H4's operational-space model of eq 1 at (X, X_dot).

        Returns:
            Lambda = J_m^T B J_m (4 x 4) [kg, kg*m, kg*m^2] (= M_d of eq 10), mu such that
            J_m^T tau = Lambda X_ddot + mu [N, N*m] (velocity, friction F and gravity terms),
            J_m (4 x 4), q_dot (4) [rad/s] and J_m_dot X_dot (4) [rad/s^2].
        """
        X = self._check_pose(X)
        X_dot = np.asarray(X_dot, dtype=float)
        J, q_dot, jdot_xdot = self.h4_jacobian_dot_times(X, X_dot)
        q = self._chains(X)[0]
        r = self._side_offsets(float(X[3]))
        Mx, nx, Gx = self._plate_model(float(X[3]), X_dot[3], r)
        Ia = self.paper_arm_inertia
        Lambda = Ia * (J.T @ J) + Mx
        joint = Ia * jdot_xdot + self.arm_gravity(q) + self.params.viscous_friction_n_m_s * q_dot
        return Lambda, J.T @ joint + nx + Gx, J, q_dot, jdot_xdot

    def _plate_model(self, pitch: float, pitch_dot: float,
                     r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M_x, n_x and G_x of the plate (module docstring) [kg.., N, N*m]."""
        masses, k, kappa = self._plate_points(pitch, r)
        Mx = np.zeros((4, 4))
        Mx[:3, :3] = np.eye(3) * masses.sum()
        mk = masses @ k
        Mx[:3, 3] = Mx[3, :3] = mk
        Mx[3, 3] = masses @ np.einsum("ij,ij->i", k, k) + self.paper_rotary_inertia
        nx = np.empty(4)
        nx[:3] = pitch_dot ** 2 * (masses @ kappa)
        nx[3] = pitch_dot ** 2 * (masses @ np.einsum("ij,ij->i", k, kappa))
        Gx = np.empty(4)
        Gx[:3] = -masses.sum() * self.gravity
        Gx[3] = -(mk @ self.gravity)
        return Mx, nx, Gx

    def arm_gravity(self, q: np.ndarray) -> np.ndarray:
        """G_a(q) [N*m]: torque holding the arms (with their half forearms) against gravity."""
        q = np.asarray(q, dtype=float)[:4]
        return self.paper_arm_moment * (np.sin(q) * self._g_u + np.cos(q) * self._g_e)

    def inverse_dynamics_task(self, X: np.ndarray, X_dot: np.ndarray,
                              X_ddot: np.ndarray) -> np.ndarray:
        """tau (4) [N*m] of the H4 motors for the task acceleration X_ddot at (X, X_dot):
        eq 2 with nu = q_ddot = J_m X_ddot + J_m_dot X_dot (eq 5), i.e. J_m^-T (Lambda X_ddot
        + mu)."""
        Lambda, mu, J, _, _ = self.task_model(X, X_dot)
        return np.linalg.solve(J.T, Lambda @ np.asarray(X_ddot, dtype=float)[:4] + mu)

    def mass_matrix(self, X: np.ndarray) -> np.ndarray:
        """B (4 x 4) [kg*m^2] of eq 1 at pose X: Ia I + J_m^-T M_x J_m^-1."""
        X = self._check_pose(X)
        J = self.h4_jacobian(X)[0]
        Mx, _, _ = self._plate_model(float(X[3]), 0.0, self._side_offsets(float(X[3])))
        J_inv = np.linalg.inv(J)
        return self.paper_arm_inertia * np.eye(4) + J_inv.T @ Mx @ J_inv

    # -- wrenches ------------------------------------------------------------------------------
    def table_rotation(self, alpha: float) -> np.ndarray:
        """R_WT: the table frame in the world (rotation by alpha about x_W)."""
        c, s = math.cos(alpha), math.sin(alpha)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    def task_force(self, sensor_wrench: np.ndarray, X: np.ndarray) -> np.ndarray:
        """h = [Fx, Fy, Fz, M_theta] of eq 9 [N, N*m] from a table-sensor reading.

        Args:
            sensor_wrench: (fx, fy, fz, mx, my, mz) in the table frame at the table pivot,
                tared: the wrench the workpiece receives through the sensor, i.e. the
                environment's force on the tool [N, N*m].
            X: Pose (the tool tip and alpha) [m, rad].

        Returns:
            The force on the tool in world axes and its moment about the tool's rotation
            axis e through the tip (the generalized force conjugate to (x, y, z, pitch)).
        """
        R = self.table_rotation(float(X[4]))
        force = R @ sensor_wrench[:3]
        moment = R @ sensor_wrench[3:6]
        lever = self.params.table_pivot_m - np.asarray(X[:3], dtype=float)
        h = np.empty(4)
        h[:3] = force
        h[3] = AXIS @ (moment + np.cross(lever, force))
        return h

    # -- plant ---------------------------------------------------------------------------------
    def mechanism(self) -> Mechanism:
        """The closed chain for the plant: the four arm joints and the table driven, frames
        ``tool`` (the tip, axes of the central bar: tool axis -z) and ``table`` (the pivot)."""
        from pkm_ros.core.robots.h4_chain import build_pinocchio, chain_state, task_state

        model, constraints, layout = build_pinocchio(self)

        def state_from_task(X: np.ndarray, X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return chain_state(self, model, layout, X, X_dot)

        def task_from_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return task_state(self, layout, q, v)

        return Mechanism(
            model=model, constraints=constraints, actuator_names=self.actuator_names,
            actuated_joints=tuple(model.names[j] for j in (*layout.arms, layout.table)),
            actuator_units=self.actuator_units, actuator_ratio=np.ones(5),
            joint_home=np.zeros(5), joint_lower=self.actuator_lower.copy(),
            joint_upper=self.actuator_upper.copy(), task_names=self.task_names,
            state_from_task=state_from_task, task_from_state=task_from_state,
            check_pose=self.check_workspace)


def _fmt(v: Any) -> str:
    """[a, b, ...] with 6 significant digits (poses in error messages)."""
    return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"

