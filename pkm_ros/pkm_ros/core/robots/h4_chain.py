"""Pinocchio closed chain of the H-4 + table (seed 003), the plant's full-fidelity model: full
forearm inertia, the central bar and tool as rigid bodies, gravity, the tilting table.

Spanning tree (nv = 20) and loop closures (15 rows, 5 DOF left):
    chain i: rear arm on a revolute joint about w_i at A_i (``q1``..``q4``, rotor inertia as
        armature), forearm on a universal joint at the elbow: the parallelogram's centre line,
        which moves like one bar of the pair's mass and across-bar inertia (see veloce_chain).
    left side bar: 3D translation from the world (``side_left``; its two parallelograms of
        perpendicular motor axes keep it from rotating); right side bar likewise
        (``side_right``).
    central bar: revolute about e = y_W on the left side bar at P1 (``pitch``: its angle is
        theta); it carries the tool, whose tip is the frame ``tool``.
    closures: one 3D point contact per chain between the forearm tip and its side bar at s_i,
        and one between the central bar's far end and the right side bar at P2 (the second
        revolute joint of axis e: the right bar cannot rotate, so a point contact is exact).
    table: revolute about x_W at the table pivot (``table``: its angle is alpha), carrying
        the table and the workpiece; frame ``table`` at the pivot, in the table's axes. A
        force/torque sensor in this joint reads what the table's bearing and motor pass to
        the table and workpiece.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pkm_ros.core.robots.forearm import add_arm_and_forearm, universal_forearm_state
from pkm_ros.core.robots.h4 import AXIS, SIDE

if TYPE_CHECKING:
    from pkm_ros.core.robots.h4 import H4

FOREARM_AXIAL_INERTIA_KG_M2 = 1e-7  # ball-jointed rods spin freely: a negligible axial inertia
TRANSLATING_ROTARY_INERTIA_KG_M2 = 1e-4  # side bars only translate: any positive value is inert
MINOR_INERTIA_KG_M2 = 1e-6  # inertia about axes a body cannot turn about (inert, > 0)


class H4Layout:
    """Joint ids and q / v indices of the tree built by `build_pinocchio`."""

    def __init__(self, model: pin.Model, arms: list[int], forearms: list[int], left: int,
                 right: int, pitch: int, table: int) -> None:
        self.arms, self.forearms = arms, forearms
        self.left, self.right, self.pitch, self.table = left, right, pitch, table
        joints = model.joints
        self.arm_q = [joints[j].idx_q for j in arms]
        self.arm_v = [joints[j].idx_v for j in arms]
        self.forearm_q = [joints[j].idx_q for j in forearms]
        self.forearm_v = [joints[j].idx_v for j in forearms]
        self.left_q, self.left_v = joints[left].idx_q, joints[left].idx_v
        self.right_q, self.right_v = joints[right].idx_q, joints[right].idx_v
        self.pitch_q, self.pitch_v = joints[pitch].idx_q, joints[pitch].idx_v
        self.table_q, self.table_v = joints[table].idx_q, joints[table].idx_v


def build_pinocchio(robot: H4, forearm_inertia_kg_m2: float | None = None,
                    forearm_axial_inertia_kg_m2: float = FOREARM_AXIAL_INERTIA_KG_M2,
                    ) -> tuple[pin.Model, list[pin.RigidConstraintModel], H4Layout]:
    """Spanning tree, loop closures and index layout of the robot.

    Args:
        robot: The robot (geometry and bodies).
        forearm_inertia_kg_m2: Across-bar inertia of one parallelogram about its centre; None
            keeps the robot's. m l^2 / 4 (with a zero axial inertia) is exactly the paper's
            split-mass forearm (two point masses m/2 at the ends).
        forearm_axial_inertia_kg_m2: Inertia of the centre line about itself.
    """
    p = robot.params
    L, ell, c = p.rear_arm_length_m, p.forearm_length_m, p.central_bar_length_m
    i_f = p.forearm_inertia_kg_m2 if forearm_inertia_kg_m2 is None else forearm_inertia_kg_m2
    model = pin.Model()
    model.name = robot.name
    model.gravity.linear[:] = robot.gravity
    minor = MINOR_INERTIA_KG_M2
    arm_inertia_com = p.rear_arm_inertia_kg_m2 - p.rear_arm_mass_kg * p.rear_arm_com_m ** 2
    arm_body = pin.Inertia(p.rear_arm_mass_kg, np.array([p.rear_arm_com_m, 0.0, 0.0]),
                           np.diag([minor, arm_inertia_com, arm_inertia_com]))
    forearm_body = pin.Inertia(p.forearm_mass_kg, np.array([0.0, 0.0, -0.5 * ell]),
                               np.diag([i_f, i_f, forearm_axial_inertia_kg_m2]))
    arms, forearms = [], []
    for i in range(4):
        frame = np.column_stack([robot.radial[i], robot.tangential[i], AXIS])
        arm, forearm = add_arm_and_forearm(model, frame, robot.base_points[i], L, arm_body,
                                           forearm_body, i + 1)
        arms.append(arm)
        forearms.append(forearm)
    bar_inertia = TRANSLATING_ROTARY_INERTIA_KG_M2 * np.eye(3)
    side_body = pin.Inertia(p.side_bar_mass_kg, np.zeros(3), bar_inertia)
    left = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "side_left")
    model.appendBodyToJoint(left, side_body, pin.SE3.Identity())
    pitch = model.addJoint(left, pin.JointModelRY(), pin.SE3.Identity(), "pitch")
    model.appendBodyToJoint(pitch, pin.Inertia(
        p.central_bar_mass_kg, np.array([0.5 * c, 0.0, 0.0]),
        np.diag([minor, p.central_bar_inertia_kg_m2, minor])), pin.SE3.Identity())
    model.appendBodyToJoint(pitch, pin.Inertia(
        p.tool_mass_kg, np.array([0.5 * c, 0.0, -p.tool_com_m]),
        np.diag([minor, p.tool_inertia_kg_m2, minor])), pin.SE3.Identity())
    right = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "side_right")
    model.appendBodyToJoint(right, side_body, pin.SE3.Identity())
    table = model.addJoint(0, pin.JointModelRX(), pin.SE3(np.eye(3), p.table_pivot_m), "table")
    i_t = p.table_inertia_kg_m2
    model.appendBodyToJoint(table, pin.Inertia(p.table_mass_kg, np.zeros(3), i_t * np.eye(3)),
                            pin.SE3.Identity())
    model.appendBodyToJoint(table, pin.Inertia(p.workpiece_mass_kg, p.workpiece_com_m,
                                               p.workpiece_inertia_kg_m2 * np.eye(3)),
                            pin.SE3.Identity())
    layout = H4Layout(model, arms, forearms, left, right, pitch, table)
    armature = np.zeros(model.nv)
    armature[layout.arm_v] = p.rotor_inertia_kg_m2
    model.armature = armature
    model.addFrame(pin.Frame("tool", pitch, pin.SE3(np.eye(3), np.array(
        [0.5 * c, 0.0, -p.tool_length_m])), pin.FrameType.OP_FRAME))
    model.addFrame(pin.Frame("table", table, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    tip = pin.SE3(np.eye(3), np.array([0.0, 0.0, -ell]))
    constraints = [
        pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, forearms[i], tip,
            right if SIDE[i] > 0 else left, pin.SE3(np.eye(3), robot.attachments[i]),
            pin.ReferenceFrame.LOCAL)
        for i in range(4)]
    constraints.append(pin.RigidConstraintModel(
        pin.ContactType.CONTACT_3D, model, pitch, pin.SE3(np.eye(3), np.array([c, 0.0, 0.0])),
        right, pin.SE3.Identity(), pin.ReferenceFrame.LOCAL))
    return model, constraints, layout


def chain_state(robot: H4, model: pin.Model, layout: H4Layout, X: np.ndarray,
                X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (Q, V) of the tree for the task state (X, X_dot), every closure satisfied."""
    X, X_dot = np.asarray(X, dtype=float), np.asarray(X_dot, dtype=float)
    ell = robot.params.forearm_length_m
    J, chains = robot.h4_jacobian(X)
    q, s, g, _, _, r = chains
    q_dot = J @ X_dot[:4]
    k = np.cross(AXIS, r)
    s_dot = X_dot[:3] + X_dot[3] * k - g * q_dot[:, None]
    Q = pin.neutral(model)
    V = np.zeros(model.nv)
    for i in range(4):
        Q[layout.arm_q[i]] = q[i]
        V[layout.arm_v[i]] = q_dot[i]
        phi1, phi2, rates = universal_forearm_state(
            robot.radial[i], robot.tangential[i], AXIS, q[i], q_dot[i], s[i],
            s_dot[i], ell)
        Q[layout.forearm_q[i]:layout.forearm_q[i] + 2] = (phi1, phi2)
        V[layout.forearm_v[i]:layout.forearm_v[i] + 2] = rates
    left, right = int(np.argmax(SIDE < 0)), int(np.argmax(SIDE > 0))
    Q[layout.left_q:layout.left_q + 3] = X[:3] + r[left]
    V[layout.left_v:layout.left_v + 3] = X_dot[:3] + X_dot[3] * k[left]
    Q[layout.right_q:layout.right_q + 3] = X[:3] + r[right]
    V[layout.right_v:layout.right_v + 3] = X_dot[:3] + X_dot[3] * k[right]
    Q[layout.pitch_q], V[layout.pitch_v] = X[3], X_dot[3]
    Q[layout.table_q], V[layout.table_v] = X[4], X_dot[4]
    return Q, V


def task_state(robot: H4, layout: H4Layout, q: np.ndarray,
               v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(X, X_dot) of the tree state: the tip from the left side bar and the central bar."""
    p = robot.params
    theta, theta_dot = float(q[layout.pitch_q]), float(v[layout.pitch_v])
    b, d = robot.plate_vectors(theta)
    arm = 0.5 * p.central_bar_length_m * b + p.tool_length_m * d  # tip - P1
    X = np.empty(5)
    X_dot = np.empty(5)
    X[:3] = q[layout.left_q:layout.left_q + 3] + arm
    X_dot[:3] = v[layout.left_v:layout.left_v + 3] + theta_dot * np.cross(AXIS, arm)
    X[3], X_dot[3] = theta, theta_dot
    X[4], X_dot[4] = q[layout.table_q], v[layout.table_v]
    return X, X_dot
