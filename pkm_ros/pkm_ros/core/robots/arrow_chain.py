"""Pinocchio closed chain of ARROW (seed 002), the plant's model: the assembled geometry (nominal
+ plant offsets), uniform arms with their rotational inertia, B-C-D yokes, the turntable's two
motors coupled through the table.

Spanning tree (nv = 24) and loop closures:
    platform: 3D translation from the world, then a revolute about z (theta_z). Its tilts are
        not freedoms: the parallelograms and the articulated plate hold them (seed 002 section
        2.1), so the tree carries the 3T-1R motion only. Frame ``tool`` at P.
    chain i: the B-C-D yoke on a revolute about z at D_i (the platform's revolute joint, psi_i),
        the arm on a revolute at B_i about the yoke's horizontal axis mu_i (phi_i), a uniform
        bar of Table 1's linear mass from B_i to A_i (a parallelogram is its centre line with
        both bars' mass); the slider cart on a prismatic x joint at (0, y_k, z_k) (the motor).
        The spherical joint at A_i is the cut: CONTACT_3D between the arm's tip and the cart.
    yoke frame: origin D_i, x axis c_i (horizontal, from C_i towards A_i^+), z up, so that
        C_i = (0, r'_i, 0) and B_i = (r_i, r'_i, 0) in it (C_i on the left of c_i); eq 4-5
        then hold: A_i^+, B_i, C_i collinear, the right angle at C_i, B, C, D horizontal.
    turntable: motor 1 on a revolute about +x through (0, y0, 0), carrying the table (I_txx,
        centre of mass on the axis: the springs cancel gravity, eq 24); motor 2 on a revolute
        about -x on the same axis (mounted facing motor 1), so its angle is qT2 = -theta_x
        (eq 8). Motor 2's rotor is coupled to the table by CONTACT_3D of a point at radius
        rho_c on both: a rigid shaft coupling whose force times rho_c is the torque the two
        motors exchange (of its three rows only the tangential one is not identically
        satisfied; the solver's proximal term handles the two structural zeros). Frame
        ``table`` on the table at the axis. Rotor inertias I_act as the armature of qT1, qT2.
    closures: 6 x 3 + 3 rows; 24 - 18 - 1 = 5 DOF.
Actuators: q1..q6 the slider joints (ratio 1, home = -encoder zero offset, so the encoder reads
the true slider position plus the offset), qT1, qT2 the motor joints.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pkm_ros.core.mechanism import Mechanism

if TYPE_CHECKING:
    from pkm_ros.core.robots.arrow import Arrow, ArrowKinematics

COUPLING_RADIUS_M = 0.1  # rho_c: where the table-motor 2 coupling is closed; any > 0 is exact
SMALL_INERTIA_KG_M2 = 1e-6  # rotations a body's joint does not allow: any positive value is inert
SMALL_MASS_KG = 1e-6  # motor 2's rotor body (its inertia is the armature)


class ArrowLayout:
    """Joint ids and q / v indices of the tree built by `build_pinocchio`."""

    def __init__(self, model: pin.Model) -> None:
        def ids(prefix: str) -> list[int]:
            return [model.getJointId(f"{prefix}{i + 1}") for i in range(6)]

        self.translation = model.getJointId("platform_xyz")
        self.yaw = model.getJointId("platform_yaw")
        self.yokes, self.arms, self.sliders = ids("psi"), ids("phi"), ids("q")
        self.table, self.motor2 = model.getJointId("qT1"), model.getJointId("qT2")

        def qi(j: int) -> int:
            return model.joints[j].idx_q

        def vi(j: int) -> int:
            return model.joints[j].idx_v

        self.xyz_q, self.xyz_v = qi(self.translation), vi(self.translation)
        self.yaw_q, self.yaw_v = qi(self.yaw), vi(self.yaw)
        self.yoke_q, self.yoke_v = [qi(j) for j in self.yokes], [vi(j) for j in self.yokes]
        self.arm_q, self.arm_v = [qi(j) for j in self.arms], [vi(j) for j in self.arms]
        self.slider_q = [qi(j) for j in self.sliders]
        self.slider_v = [vi(j) for j in self.sliders]
        self.table_q, self.table_v = qi(self.table), vi(self.table)
        self.motor2_q, self.motor2_v = qi(self.motor2), vi(self.motor2)


def chain_points(kinematics: ArrowKinematics, X: np.ndarray) -> list[dict[str, np.ndarray]]:
    """A_i, A_i^+, B_i, C_i, D_i [m] of each chain at pose X (base frame), from eq 3-7."""
    pose = kinematics.check_pose(X)
    out = []
    for c, t in zip(kinematics.chains, kinematics.rows(pose)):
        q, dx, dy, h, ell = t[0], t[5], t[6], t[8], t[10]
        zd = c.rail_z_m - h
        psi = _yoke_azimuth(c.r_prime_m, q - dx, c.rail_y_m - dy, ell)
        cx, cy = math.cos(psi), math.sin(psi)
        D = np.array([dx, dy, zd])
        C = D + c.r_prime_m * np.array([-cy, cx, 0.0])
        out.append({"A": np.array([q, c.rail_y_m, c.rail_z_m]),
                    "A_plus": np.array([q, c.rail_y_m, zd]),
                    "B": C + c.r_m * np.array([cx, cy, 0.0]), "C": C, "D": D})
    return out


def _yoke_azimuth(r_prime_m: float, dx: float, dy: float, ell: float) -> float:
    """Azimuth of c_i in the base frame from d = A^+ - D = (dx, dy) = ell c + r' (e_z x c)."""
    return math.atan2(dy, dx) - math.atan2(r_prime_m, ell)


def build_pinocchio(robot: Arrow, kinematics: ArrowKinematics | None = None,
                    point_mass_arms: bool = False
                    ) -> tuple[pin.Model, list[pin.RigidConstraintModel], ArrowLayout]:
    """Spanning tree, loop closures and index layout.

    Args:
        robot: The robot (bodies; the geometry of ``kinematics``).
        kinematics: The chains to build; None: the plant's assembled geometry.
        point_mass_arms: Each arm as two point masses m/2 at A_i and B_i and massless yokes:
            exactly the seed's lumping (eq 16, 18-19) when r = r' = 0 (B_i = D_i).
    """
    p = robot.params
    kin = robot.assembled if kinematics is None else kinematics
    model = pin.Model()
    model.name = robot.name
    model.gravity.linear[:] = (0.0, 0.0, -robot.g)
    small = SMALL_INERTIA_KG_M2 * np.eye(3)
    xyz = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "platform_xyz")
    model.appendBodyToJoint(xyz, pin.Inertia(SMALL_MASS_KG, np.zeros(3), small),
                            pin.SE3.Identity())
    yaw = model.addJoint(xyz, pin.JointModelRZ(), pin.SE3.Identity(), "platform_yaw")
    platform_inertia = np.diag([p.platform_inertia_kg_m2] * 3)
    model.appendBodyToJoint(yaw, pin.Inertia(p.platform_mass_kg,
                                             np.array([p.platform_com_x_m, 0.0, 0.0]),
                                             platform_inertia), pin.SE3.Identity())
    # The platform's whole subtree first: Pinocchio's algorithms (crba, constraint dynamics)
    # need every subtree contiguous in v, i.e. joints added depth first.
    arms = []
    for i, c in enumerate(kin.chains):
        yoke = model.addJoint(yaw, pin.JointModelRZ(),
                              pin.SE3(np.eye(3), np.array(c.platform_point_m)), f"psi{i + 1}")
        yoke_mass = SMALL_MASS_KG if point_mass_arms else p.yoke_mass_kg
        model.appendBodyToJoint(yoke, pin.Inertia(yoke_mass, np.array([0.0, c.r_prime_m, 0.0]),
                                                  small), pin.SE3.Identity())
        arm = model.addJoint(yoke, pin.JointModelRY(),
                             pin.SE3(np.eye(3), np.array([c.r_m, c.r_prime_m, 0.0])),
                             f"phi{i + 1}")
        m, L = p.arm_mass_kg(i), c.arm_length_m
        transverse = m * L * L / (4.0 if point_mass_arms else 12.0)  # about the centre
        axial = SMALL_INERTIA_KG_M2
        model.appendBodyToJoint(arm, pin.Inertia(m, np.array([0.5 * L, 0.0, 0.0]),
                                                 np.diag([axial, transverse, transverse])),
                                pin.SE3.Identity())
        arms.append(arm)
    constraints = []
    for i, (c, arm) in enumerate(zip(kin.chains, arms)):
        slider = model.addJoint(0, pin.JointModelPX(),
                                pin.SE3(np.eye(3), np.array([0.0, c.rail_y_m, c.rail_z_m])),
                                f"q{i + 1}")
        model.appendBodyToJoint(slider, pin.Inertia(p.cart_mass_kg(i), np.zeros(3), small),
                                pin.SE3.Identity())
        constraints.append(pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, arm,
            pin.SE3(np.eye(3), np.array([c.arm_length_m, 0.0, 0.0])),
            slider, pin.SE3.Identity(), pin.ReferenceFrame.LOCAL))
    axis = np.array([0.0, p.table_axis_y_m, 0.0])
    table = model.addJoint(0, pin.JointModelRX(), pin.SE3(np.eye(3), axis), "qT1")
    model.appendBodyToJoint(table, pin.Inertia(SMALL_MASS_KG, np.zeros(3),
                                               np.diag([p.table_inertia_kg_m2, 1.0, 1.0])),
                            pin.SE3.Identity())
    flipped = pin.SE3(np.diag([-1.0, -1.0, 1.0]), axis)  # Rz(pi): local x = -e_x
    motor2 = model.addJoint(0, pin.JointModelRX(), flipped, "qT2")
    model.appendBodyToJoint(motor2, pin.Inertia(SMALL_MASS_KG, np.zeros(3), small),
                            pin.SE3.Identity())
    constraints.append(pin.RigidConstraintModel(
        pin.ContactType.CONTACT_3D, model, table,
        pin.SE3(np.eye(3), np.array([0.0, COUPLING_RADIUS_M, 0.0])), motor2,
        pin.SE3(np.eye(3), np.array([0.0, -COUPLING_RADIUS_M, 0.0])), pin.ReferenceFrame.LOCAL))
    layout = ArrowLayout(model)
    armature = np.zeros(model.nv)
    armature[layout.table_v] = p.turntable_actuator_inertia_kg_m2
    armature[layout.motor2_v] = p.turntable_actuator_inertia_kg_m2
    model.armature = armature
    model.addFrame(pin.Frame("tool", yaw, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    model.addFrame(pin.Frame("table", table, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return model, constraints, layout


def chain_state(kinematics: ArrowKinematics, model: pin.Model, layout: ArrowLayout,
                X: np.ndarray, X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (Q, V) of the tree for the task state (X, X_dot), every closure satisfied,
    in the joint coordinates of ``kinematics``' geometry (the sliders' true positions)."""
    pose = kinematics.check_pose(X)
    v = [float(x) for x in X_dot]
    th, th_dot = pose[3], v[3]
    cos_t, sin_t = math.cos(th), math.sin(th)
    Q = pin.neutral(model)
    V = np.zeros(model.nv)
    Q[layout.xyz_q:layout.xyz_q + 3] = pose[:3]
    V[layout.xyz_v:layout.xyz_v + 3] = v[:3]
    Q[layout.yaw_q], V[layout.yaw_v] = th, th_dot
    for i, (c, t) in enumerate(zip(kinematics.chains, kinematics.rows(pose))):
        q, gy, gz, g4, dx, dy, _, h, cl, ell, _ = t[0], *t[2:]
        px, py, _ = c.platform_point_m
        rpx, rpy = cos_t * px - sin_t * py, sin_t * px + cos_t * py
        q_dot = v[0] + gy * v[1] + gz * v[2] + g4 * v[3]
        # d = A^+ - D = (sign S, w); psi_world = atan2(d) - atan2(r', ell)
        ax, ay = q - dx, c.rail_y_m - dy
        dx_dot = q_dot - (v[0] - th_dot * rpy)
        dy_dot = -(v[1] + th_dot * rpx)
        h_dot = -v[2]
        cl_dot = -h * h_dot / cl
        rho2 = ax * ax + ay * ay
        psi_dot = ((ax * dy_dot - ay * dx_dot) / rho2
                   + c.r_prime_m * cl_dot / (ell * ell + c.r_prime_m * c.r_prime_m))
        psi = _yoke_azimuth(c.r_prime_m, ax, ay, ell)
        L = c.arm_length_m
        Q[layout.yoke_q[i]] = psi - th
        V[layout.yoke_v[i]] = psi_dot - th_dot
        Q[layout.arm_q[i]] = math.atan2(-h, cl)  # Ry(phi) e_x = (cl c + h e_z) / L
        V[layout.arm_v[i]] = (h * cl_dot - cl * h_dot) / (L * L)
        Q[layout.slider_q[i]], V[layout.slider_v[i]] = q, q_dot
    Q[layout.table_q], V[layout.table_v] = pose[4], v[4]
    Q[layout.motor2_q], V[layout.motor2_v] = -pose[4], -v[4]
    return Q, V


def build_mechanism(robot: Arrow) -> Mechanism:
    """The plant's Mechanism: the assembled chain, sliders and turntable motors driven."""
    model, constraints, layout = build_pinocchio(robot)
    kin = robot.assembled
    xyz_q, xyz_v, yaw_q, yaw_v = layout.xyz_q, layout.xyz_v, layout.yaw_q, layout.yaw_v
    table_q, table_v = layout.table_q, layout.table_v

    def state_from_task(X: np.ndarray, X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return chain_state(kin, model, layout, X, X_dot)

    def task_from_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([q[xyz_q], q[xyz_q + 1], q[xyz_q + 2], q[yaw_q], q[table_q]]),
                np.array([v[xyz_v], v[xyz_v + 1], v[xyz_v + 2], v[yaw_v], v[table_v]]))

    joints = [model.names[j] for j in (*layout.sliders, layout.table, layout.motor2)]
    return Mechanism(
        model=model, constraints=constraints, actuator_names=robot.actuator_names,
        actuated_joints=tuple(joints), actuator_units=robot.actuator_units,
        actuator_ratio=np.ones(8), joint_home=-robot.offsets.encoder_zero(),
        joint_lower=robot.actuator_lower.copy(), joint_upper=robot.actuator_upper.copy(),
        task_names=robot.task_names, state_from_task=state_from_task,
        task_from_state=task_from_state, check_pose=robot.check_workspace)
