"""6-UPS Stewart-Gough platform of seed 000 (Shukla et al., "Modeling Simulation & Control of
6-DOF Parallel Manipulator Using PID Controller and Compensator"), driven by six coreless DC
motors through a 16:1 reduction and a 2 mm-lead ball screw per leg.

Geometry (Table 2; the joint layout is not in the seed, see config/robots/stewart.yaml): base
joint b_i at radius rb in the plane z = 0, platform joint s_i at radius ra in the platform
frame, whose origin is at height H above the base plane at home. Leg i (pair k = i // 2,
sign sigma = -1 for even i, +1 for odd i):
    platform joint angle  = 120 deg k + sigma La / 2
    base joint angle      = 120 deg k + sigma (60 deg - Lb / 2)      (the nearest base joint)

Task coordinates X = (x, y, z, roll, pitch, yaw) [m, m, m, rad, rad, rad] of the platform
relative to home, p = (x, y, H + z), R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX Euler). With
r_i = R s_i:
    L_i = p + r_i - b_i,   l_i = |L_i|,   u_i = L_i / l_i              (inverse kinematics)
    theta_m,i = k (l_i - l_home),   k = 2 pi gamma / Lbs [rad/m]      (motor shaft angle)
    l_dot_i = u_i . p_dot + (r_i x u_i) . omega,   omega = E(X) [roll, pitch, yaw]_dot
    J_m = k [u_i^T, (r_i x u_i)^T E]                                   (q_dot = J_m X_dot)
E maps ZYX Euler rates to the world angular velocity (columns Rz Ry e_x, Rz e_y, e_z).

The actuated coordinates ``q`` this robot reports are the six motor shaft angles [rad]
(what the motor encoders measure); the command is the motor voltage [V]. The paper's Kane
model (eq 24-42) is written here as the virtual-power balance of every body
(`platform_inverse_dynamics`), which the tests check against the Pinocchio plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from pkm_ros.core.config import check_keys, physical, section
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.robots.stewart_geometry import (
    cross_cols,
    euler_rate_matrix,
    euler_rate_matrix_dot,
    euler_rates,
    leg_axes,
    rotation_zyx,
    skew,
    universal_axes,
)

TASK_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
TASK_UNITS = ("m", "m", "m", "rad", "rad", "rad")
GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s^2] Pinocchio's default, used by both models


@dataclass(frozen=True)
class StewartParameters:
    """Geometry, inertia, transmission, motor and sensor parameters (all SI)."""

    height_m: float  # H: platform joint plane above the base joint plane at home [m]
    upper_radius_m: float  # ra [m]
    lower_radius_m: float  # rb [m]
    upper_spacing_rad: float  # La: angle between the two platform joints of a pair [rad]
    lower_spacing_rad: float  # Lb: angle between the two base joints of a pair [rad]
    actuator_body_length_m: float  # lio: places the COMs of both leg parts [m]
    platform_mass_kg: float  # mp [kg]
    platform_ixx_kg_m2: float  # platform inertia about its in-plane axes, at its COM [kg*m^2]
    platform_izz_kg_m2: float  # platform inertia about its normal [kg*m^2]
    actuating_mass_kg: float  # ma, piston (moves with the leg extension) [kg]
    rotating_mass_kg: float  # mb, cylinder (on the universal joint) [kg]
    actuating_inertia_kg_m2: float  # ia, piston, transverse, at its COM [kg*m^2]
    rotating_inertia_kg_m2: float  # ib, cylinder, transverse, at its COM [kg*m^2]
    actuating_axial_inertia_kg_m2: float  # piston about the leg axis [kg*m^2]
    rotating_axial_inertia_kg_m2: float  # cylinder about the leg axis [kg*m^2]
    reduction_ratio: float  # gamma: motor turns per screw turn [-]
    screw_lead_m: float  # Lbs: leg travel per screw turn [m/rev]
    half_stroke_m: float  # leg stroke either side of the home length [m]
    workspace_limits: tuple[float, ...]  # |x|,|y|,|z| [m], |roll|,|pitch|,|yaw| [rad]
    rotor_inertia_kg_m2: float  # J (motor rotor) [kg*m^2]
    screw_inertia_kg_m2: float  # ball screw about its axis [kg*m^2]

    @property
    def transmission_rad_per_m(self) -> float:
        """k = 2 pi gamma / Lbs: motor angle per metre of leg extension [rad/m]."""
        return 2.0 * math.pi * self.reduction_ratio / self.screw_lead_m

    @property
    def reflected_leg_mass_kg(self) -> float:
        """Rotor and screw inertia seen at the leg: k^2 J + (2 pi / Lbs)^2 J_screw [kg]."""
        k = self.transmission_rad_per_m
        return k * k * self.rotor_inertia_kg_m2 + (2.0 * math.pi / self.screw_lead_m) ** 2 \
            * self.screw_inertia_kg_m2


# every key of the robot YAML's ``parameters`` (from_config reads each one)
PARAMETER_KEYS = ("H", "ra", "rb", "La", "Lb", "lio", "mp", "platform_ixx", "platform_izz", "ma",
                  "mb", "ia", "ib", "ia_axial", "ib_axial", "gamma", "Lbs", "half_stroke", "x_max",
                  "y_max", "z_max", "roll_max", "pitch_max", "yaw_max", "J_rotor", "J_screw")


def from_config(data: dict[str, Any], where: str = "stewart") -> Stewart:
    """Build the robot from its YAML mapping (``config/robots/stewart.yaml``)."""
    p = section(data, "parameters", where)
    w = f"{where}.parameters"
    check_keys(p, PARAMETER_KEYS, w)

    def pos(key: str, unit: str) -> float:
        return physical(p, key, unit, w, positive=True)

    params = StewartParameters(
        height_m=pos("H", "m"),
        upper_radius_m=pos("ra", "m"),
        lower_radius_m=pos("rb", "m"),
        upper_spacing_rad=pos("La", "rad"),
        lower_spacing_rad=pos("Lb", "rad"),
        actuator_body_length_m=pos("lio", "m"),
        platform_mass_kg=pos("mp", "kg"),
        platform_ixx_kg_m2=pos("platform_ixx", "kg*m^2"),
        platform_izz_kg_m2=pos("platform_izz", "kg*m^2"),
        actuating_mass_kg=pos("ma", "kg"),
        rotating_mass_kg=pos("mb", "kg"),
        actuating_inertia_kg_m2=pos("ia", "kg*m^2"),
        rotating_inertia_kg_m2=pos("ib", "kg*m^2"),
        actuating_axial_inertia_kg_m2=pos("ia_axial", "kg*m^2"),
        rotating_axial_inertia_kg_m2=pos("ib_axial", "kg*m^2"),
        reduction_ratio=pos("gamma", "1"),
        screw_lead_m=pos("Lbs", "m"),
        half_stroke_m=pos("half_stroke", "m"),
        workspace_limits=(pos("x_max", "m"), pos("y_max", "m"), pos("z_max", "m"),
                          pos("roll_max", "rad"), pos("pitch_max", "rad"),
                          pos("yaw_max", "rad")),
        rotor_inertia_kg_m2=pos("J_rotor", "kg*m^2"),
        screw_inertia_kg_m2=physical(p, "J_screw", "kg*m^2", w),
    )
    if params.screw_inertia_kg_m2 < 0.0:
        raise ConfigError(f"{w}.J_screw: must be >= 0, got {params.screw_inertia_kg_m2}")
    if params.upper_spacing_rad >= 2.0 * math.pi / 3.0 or params.lower_spacing_rad >= \
            2.0 * math.pi / 3.0:
        raise ConfigError(f"{w}: La and Lb must be below 120 deg (joint pairs would overlap)")
    if params.workspace_limits[5] >= math.pi / 2 or max(params.workspace_limits[3:5]) >= \
            math.pi / 2:
        raise ConfigError(f"{w}: angular workspace limits must be below 90 deg (ZYX singularity)")
    return Stewart(str(data.get("name", where)), params, data.get("plant") or {})


class Stewart(Robot):
    """Kinematics and the virtual-power dynamic model of the seed 000 platform."""

    task_names = TASK_NAMES
    command_kind = "voltage"
    actuator_units = ("rad",) * 6  # motor shaft angles
    command_units = ("V",) * 6

    def __init__(self, name: str, params: StewartParameters,
                 plant_section: dict[str, Any] | None = None) -> None:
        self.name = name
        self.params = params
        self.plant_section = plant_section or {}
        self.actuator_names = tuple(f"motor{i}" for i in range(6))
        self.k_rad_per_m = params.transmission_rad_per_m
        self.base_points, self.platform_points = joint_layout(params)
        self.home_position = np.array([0.0, 0.0, params.height_m])
        self._platform_cols = np.ascontiguousarray(self.platform_points.T)
        self._offset_cols = np.ascontiguousarray((self.home_position - self.base_points).T)
        self.l_home_m = float(np.linalg.norm(
            self.home_position + self.platform_points[0] - self.base_points[0]))
        self.workspace_limits = np.array(params.workspace_limits)
        stroke = self.k_rad_per_m * params.half_stroke_m
        self.actuator_lower = np.full(6, -stroke)
        self.actuator_upper = np.full(6, stroke)
        self.leg_lower_m = self.l_home_m - params.half_stroke_m
        self.leg_upper_m = self.l_home_m + params.half_stroke_m
        if self.leg_lower_m <= params.actuator_body_length_m:
            raise ConfigError(
                f"{name}.parameters.half_stroke: shortest leg {self.leg_lower_m:.4f} m is not "
                f"longer than the actuator body lio = {params.actuator_body_length_m:g} m")

    # -- workspace ----------------------------------------------------------------------------
    def check_task_limits(self, X: np.ndarray) -> None:
        """Raise WorkspaceError naming the first coordinate outside the section-4 box."""
        limits = self.workspace_limits
        for j in range(6):
            value = float(X[j])
            if not abs(value) <= limits[j] * (1.0 + 1e-12):  # also refuses NaN
                raise WorkspaceError(
                    f"pose {TASK_NAMES[j]} = {value:.6g} {TASK_UNITS[j]} is outside the "
                    f"workspace |{TASK_NAMES[j]}| <= {limits[j]:.6g} {TASK_UNITS[j]} "
                    "(seed 000 section 4)")

    # -- kinematics -------------------------------------------------------------------------
    # Internally the legs are stored component-major, (3, 6): one contiguous 6-vector per
    # coordinate, so every step is a handful of small ufunc calls.
    def _legs_cols(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """R, r_i = R s_i (3, 6), leg lengths l (6,) [m] and unit leg vectors u (3, 6)."""
        R = rotation_zyx(float(X[3]), float(X[4]), float(X[5]))
        r = R @ self._platform_cols
        legs = r + self._offset_cols
        legs[0] += X[0]
        legs[1] += X[1]
        legs[2] += X[2]
        lengths = np.sqrt(np.einsum("ij,ij->j", legs, legs))
        legs /= lengths
        return R, r, lengths, legs

    def _legs(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """R, r_i = R s_i (6, 3), leg lengths l (6,) [m] and unit leg vectors u (6, 3)."""
        R, r, lengths, u = self._legs_cols(X)
        return R, r.T, lengths, u.T

    def ik_leg_lengths(self, X: np.ndarray) -> np.ndarray:
        """Joint-to-joint leg lengths l_i [m] at pose X (no workspace check)."""
        return self._legs_cols(X)[2]

    def leg_lengths_from_motor_angles(self, q: np.ndarray) -> np.ndarray:
        """l = l_home + theta_m / k [m]."""
        return self.l_home_m + np.asarray(q, dtype=float) / self.k_rad_per_m

    def motor_angles_from_leg_lengths(self, lengths: np.ndarray) -> np.ndarray:
        """theta_m = k (l - l_home) [rad]."""
        return self.k_rad_per_m * (np.asarray(lengths, dtype=float) - self.l_home_m)

    def ik(self, X: np.ndarray) -> np.ndarray:
        """Motor angles [rad] for pose X; WorkspaceError outside the section-4 box (so
        check_workspace names the task coordinate first, then the leg strokes)."""
        self.check_task_limits(X)
        return self.motor_angles_from_leg_lengths(self._legs_cols(X)[2])

    def leg_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_l = dl/dX [m/m, m/rad] (6 x 6), the inverse Jacobian in leg lengths."""
        _, r, _, u = self._legs_cols(X)
        return self._leg_jacobian(r, u, euler_rate_matrix(float(X[4]), float(X[5])))

    @staticmethod
    def _leg_jacobian(r: np.ndarray, u: np.ndarray, E: np.ndarray) -> np.ndarray:
        """Rows [u_i^T, (r_i x u_i)^T E] from component-major r, u (3, 6)."""
        J = np.empty((6, 6))
        J[:, :3] = u.T
        J[:, 3:] = cross_cols(r, u).T @ E
        return J

    def inverse_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_m = k J_l: motor rates [rad/s] from the task rates (Euler rates for angles)."""
        return self.k_rad_per_m * self.leg_jacobian(X)

    def inverse_jacobian_dot(self, X: np.ndarray, X_dot: np.ndarray) -> np.ndarray:
        """dJ_m/dt along X_dot: rows k [u_dot^T, (r_dot x u + r x u_dot)^T E + (r x u)^T E_dot]
        with r_dot = omega x r, u_dot = (V_P - l_dot u) / l, V_P = p_dot + r_dot."""
        _, r, lengths, u = self._legs_cols(X)
        pitch, yaw = float(X[4]), float(X[5])
        E = euler_rate_matrix(pitch, yaw)
        E_dot = euler_rate_matrix_dot(pitch, yaw, float(X_dot[4]), float(X_dot[5]))
        r_dot = skew(E @ X_dot[3:]) @ r
        v_p = r_dot + np.asarray(X_dot[:3], dtype=float)[:, None]
        l_dot = np.einsum("ij,ij->j", u, v_p)
        u_dot = (v_p - l_dot * u) / lengths
        J_dot = np.empty((6, 6))
        J_dot[:, :3] = u_dot.T
        J_dot[:, 3:] = (cross_cols(r_dot, u) + cross_cols(r, u_dot)).T @ E \
            + cross_cols(r, u).T @ E_dot
        return self.k_rad_per_m * J_dot

    def joint_reference(self, X: np.ndarray, X_dot: np.ndarray,
                        X_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Motor angle, rate and acceleration for a task reference, without forming J_m:

            l_dot = u . V_P,   l_ddot = (|V_P|^2 - l_dot^2) / l + u . A_P
            V_P = p_dot + omega x r,  A_P = p_ddot + alpha x r + omega x (omega x r)
            omega = E Theta_dot,  alpha = E Theta_ddot + E_dot Theta_dot
        (equal to J_m X_dot and J_m X_ddot + J_m_dot X_dot, checked by the tests).
        """
        self.check_task_limits(X)
        _, r, lengths, u = self._legs_cols(X)
        pitch, yaw = float(X[4]), float(X[5])
        E = euler_rate_matrix(pitch, yaw)
        E_dot = euler_rate_matrix_dot(pitch, yaw, float(X_dot[4]), float(X_dot[5]))
        omega = E @ X_dot[3:]
        alpha = E @ X_ddot[3:] + E_dot @ X_dot[3:]
        w = skew(omega)
        v_p = w @ r
        v_p += np.asarray(X_dot[:3], dtype=float)[:, None]
        a_p = (skew(alpha) + w @ w) @ r
        a_p += np.asarray(X_ddot[:3], dtype=float)[:, None]
        l_dot = np.einsum("ij,ij->j", u, v_p)
        l_ddot = (np.einsum("ij,ij->j", v_p, v_p) - l_dot * l_dot) / lengths
        l_ddot += np.einsum("ij,ij->j", u, a_p)
        k = self.k_rad_per_m
        return k * (lengths - self.l_home_m), k * l_dot, k * l_ddot

    def fk(self, q: np.ndarray, guess: np.ndarray | None = None, *, tol_m: float = 1e-13,
           max_iter: int = 30) -> np.ndarray:
        """Pose for motor angles q [rad] by Newton on J_l, from ``guess`` (default home).

        Raises:
            WorkspaceError: No convergence (no assembly, or a singular configuration).
        """
        target = self.leg_lengths_from_motor_angles(q)
        X = np.zeros(6) if guess is None else np.array(guess, dtype=float)
        for _ in range(max_iter):
            _, r, lengths, u = self._legs_cols(X)
            residual = target - lengths
            if float(np.max(np.abs(residual))) < tol_m:
                return X
            J = self._leg_jacobian(r, u, euler_rate_matrix(float(X[4]), float(X[5])))
            try:
                X += np.linalg.solve(J, residual)
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(X)):
                break
        raise WorkspaceError(
            f"forward kinematics did not converge for motor angles "
            f"{np.array2string(np.asarray(q), precision=4)} rad")

    # -- the paper's model as virtual power (eq 24-42) ---------------------------------------
    def platform_inverse_dynamics(self, X: np.ndarray, twist: np.ndarray,
                                  twist_dot: np.ndarray, *, include_motor_inertia: bool = True
                                  ) -> np.ndarray:
        """Leg forces [N] that produce the platform motion, by virtual power (Kane, eq 35-42).

        Every body's inertial and gravity wrench is projected onto each basis platform twist
        through the leg kinematics (universal joint at the base, prismatic leg, spherical joint
        at the platform), so sum_i F_i dl_i = sum_bodies (m (a_c - g) . dv_c + (I alpha +
        omega x I omega) . d omega) + sum_i m_r l_ddot_i dl_i, with m_r the reflected
        rotor/screw mass. Written with numpy only: the independent check of the Pinocchio plant.

        Args:
            X: Task pose.
            twist: Platform twist (p_dot [m/s], omega [rad/s], both in the world frame).
            twist_dot: (p_ddot [m/s^2], alpha [rad/s^2]) in the world frame.
            include_motor_inertia: Add the reflected rotor/screw mass on every leg.
        """
        p = self.params
        R, r, lengths, u = self._legs(X)
        v, w = np.asarray(twist[:3], float), np.asarray(twist[3:], float)
        a, alpha = np.asarray(twist_dot[:3], float), np.asarray(twist_dot[3:], float)
        axes = universal_axes(self.base_points, self.platform_points, self.home_position)
        Q = np.zeros(6)  # generalised inertial force along the 6 basis twists
        J_l = np.zeros((6, 6))
        d_b = d_a = 0.5 * p.actuator_body_length_m
        I_platform = R @ np.diag([p.platform_ixx_kg_m2, p.platform_ixx_kg_m2,
                                  p.platform_izz_kg_m2]) @ R.T
        f_platform = p.platform_mass_kg * (a - GRAVITY)
        m_platform = I_platform @ alpha + np.cross(w, I_platform @ w)
        Q[:3] += f_platform
        Q[3:] += m_platform
        l_ddot = np.zeros(6)
        for i in range(6):
            length, ui, ri = lengths[i], u[i], r[i]
            a1, a2 = leg_axes(axes[i], ui)
            A = np.column_stack((length * np.cross(a1, ui), length * np.cross(a2, ui), ui))
            rates = np.linalg.solve(A, v + np.cross(w, ri))
            q1d, q2d, ld = rates
            w_leg = q1d * a1 + q2d * a2
            a_p = a + np.cross(alpha, ri) + np.cross(w, np.cross(w, ri))
            L = length * ui
            rhs = (a_p - np.cross(q1d * q2d * np.cross(a1, a2), L)
                   - np.cross(w_leg, np.cross(w_leg, L)) - 2.0 * ld * np.cross(w_leg, ui))
            q1dd, q2dd, ldd = np.linalg.solve(A, rhs)
            l_ddot[i] = ldd
            alpha_leg = q1dd * a1 + q2dd * a2 + q1d * q2d * np.cross(a1, a2)
            # the two leg bodies: cylinder (COM at d_b from the base joint) and piston (COM at
            # l - d_a); both share the leg's angular motion
            bodies = (
                (p.rotating_mass_kg, p.rotating_inertia_kg_m2, p.rotating_axial_inertia_kg_m2,
                 d_b, 0.0, 0.0),
                (p.actuating_mass_kg, p.actuating_inertia_kg_m2,
                 p.actuating_axial_inertia_kg_m2, length - d_a, ld, ldd),
            )
            wrenches = []
            for mass, it, ia, dist, sd, sdd in bodies:
                rc = dist * ui
                acc = (np.cross(alpha_leg, rc) + np.cross(w_leg, np.cross(w_leg, rc))
                       + 2.0 * sd * np.cross(w_leg, ui) + sdd * ui)
                inertia = it * np.eye(3) + (ia - it) * np.outer(ui, ui)
                wrenches.append((mass * (acc - GRAVITY),
                                 inertia @ alpha_leg + np.cross(w_leg, inertia @ w_leg), dist,
                                 mass))
            for j in range(6):
                dv = np.zeros(3)
                dw = np.zeros(3)
                if j < 3:
                    dv[j] = 1.0
                else:
                    dw[j - 3] = 1.0
                dq1, dq2, dl = np.linalg.solve(A, dv + np.cross(dw, ri))
                dw_leg = dq1 * a1 + dq2 * a2
                J_l[i, j] = dl
                for (force, moment, dist, _), dsd in zip(wrenches, (0.0, dl)):
                    dvc = np.cross(dw_leg, dist * ui) + dsd * ui
                    Q[j] += force @ dvc + moment @ dw_leg
        if include_motor_inertia:
            Q += J_l.T @ (p.reflected_leg_mass_kg * l_ddot)
        return np.linalg.solve(J_l.T, Q)

    # -- plant ------------------------------------------------------------------------------
    def mechanism(self) -> Mechanism:
        """The closed chain for the plant: six leg-length joints driven, motor angles
        k (l - l_home) as the actuator coordinates, the ``platform`` frame at the platform's
        joint plane."""
        from pkm_ros.core.robots.stewart_chain import StewartModel, platform_pose

        structure = StewartModel(self)
        model = structure.model
        model.addFrame(pin.Frame("platform", model.getJointId("platform"), pin.SE3.Identity(),
                                 pin.FrameType.OP_FRAME))
        height = self.params.height_m

        def state_from_task(X: np.ndarray, X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            omega = euler_rate_matrix(float(X[4]), float(X[5])) @ X_dot[3:]
            return structure.state(X, np.concatenate((X_dot[:3], omega)))

        def task_from_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            X, R = platform_pose(q, height)
            rates = euler_rates(X[4], X[5], R @ v[3:6])
            return X, np.concatenate((R @ v[0:3], rates))

        return Mechanism(
            model=model, constraints=structure.constraints, actuator_names=self.actuator_names,
            actuated_joints=tuple(f"leg{i}" for i in range(6)), actuator_units=self.actuator_units,
            actuator_ratio=np.full(6, self.k_rad_per_m), joint_home=np.full(6, self.l_home_m),
            joint_lower=np.full(6, self.leg_lower_m), joint_upper=np.full(6, self.leg_upper_m),
            task_names=self.task_names, state_from_task=state_from_task,
            task_from_state=task_from_state, check_pose=self.check_workspace)


def joint_layout(params: StewartParameters) -> tuple[np.ndarray, np.ndarray]:
    """Base points b_i (world) and platform points s_i (platform frame), (6, 3) each [m]."""
    base = np.zeros((6, 3))
    platform = np.zeros((6, 3))
    for i in range(6):
        pair, sign = i // 2, (-1.0 if i % 2 == 0 else 1.0)
        centre = 2.0 * math.pi / 3.0 * pair
        top = centre + sign * 0.5 * params.upper_spacing_rad
        bottom = centre + sign * (math.pi / 3.0 - 0.5 * params.lower_spacing_rad)
        platform[i] = params.upper_radius_m * np.array([math.cos(top), math.sin(top), 0.0])
        base[i] = params.lower_radius_m * np.array([math.cos(bottom), math.sin(bottom), 0.0])
    return base, platform
