"""Pinocchio closed chain of VELOCE (seed 004), the plant's full-fidelity model: full forearm
inertia and gravity.

Spanning tree (nv = 16) and loop closures:
    chain i: rear arm on a revolute joint about w_i at A_i (the motor; rotor inertia as its
        armature), forearm on a universal joint at the elbow (axes w_i then the arm's radial
        axis): the parallelogram's centre line. Each parallelogram bar keeps its offset from
        the centre line constant (both short sides stay parallel to w_i), so the pair moves
        like one bar of the pair's mass and across-bar inertia; ball-jointed rods spin freely,
        hence a negligible axial inertia.
    lower plate part: 3D translation from the world (the four parallelograms and the screw
        keep both parts from rotating); it carries the tool, the screw's mass and the payload.
    upper plate part: prismatic along z on the lower part; its coordinate is the separation
        s = h0 + k theta. The screw turns by theta = (s - h0)/k about a vertical, non-tilting
        axis, so its (and the payload's) inertia about that axis enters exactly as the
        armature (I_screw + I_load,zz) / k^2 of this joint.
    closures: one 3D point contact per chain between the forearm tip and its plate part
        (12 rows, 4 DOF left).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pkm_ros.core.robots.forearm import add_arm_and_forearm, universal_forearm_state

if TYPE_CHECKING:
    from pkm_ros.core.robots.veloce import Payload, Veloce

UPPER_CHAINS = np.array([0.0, 1.0, 0.0, 1.0])  # delta_i: chains 2, 4 hold the upper plate part
FOREARM_AXIAL_INERTIA_KG_M2 = 1e-7  # ball-jointed rods spin freely: a negligible axial inertia
PLATE_ROTARY_INERTIA_KG_M2 = 1e-4  # plate parts only translate: any positive value is inert


class VeloceLayout:
    """Joint ids and q / v indices of the tree built by `build_pinocchio`."""

    def __init__(self, model: pin.Model, arms: list[int], forearms: list[int], lower: int,
                 upper: int) -> None:
        self.arms, self.forearms, self.lower, self.upper = arms, forearms, lower, upper
        self.arm_q = [model.joints[j].idx_q for j in arms]
        self.arm_v = [model.joints[j].idx_v for j in arms]
        self.forearm_q = [model.joints[j].idx_q for j in forearms]
        self.forearm_v = [model.joints[j].idx_v for j in forearms]
        self.lower_q = model.joints[lower].idx_q
        self.lower_v = model.joints[lower].idx_v
        self.upper_q = model.joints[upper].idx_q
        self.upper_v = model.joints[upper].idx_v


def build_pinocchio(robot: Veloce, payload: Payload,
                    forearm_inertia_kg_m2: float | None = None,
                    forearm_axial_inertia_kg_m2: float = FOREARM_AXIAL_INERTIA_KG_M2,
                    ) -> tuple[pin.Model, list[pin.RigidConstraintModel], VeloceLayout]:
    """Spanning tree, loop closures and index layout of the robot with ``payload``.

    Args:
        robot: The robot (geometry and bodies).
        payload: Mass on the tool (lower part) and its inertia about the tool axis.
        forearm_inertia_kg_m2: Across-bar inertia of one parallelogram about its centre; None
            keeps the robot's (a uniform bar: m l^2 / 12). m l^2 / 4 reproduces the paper's
            split-mass assumption exactly (two point masses m/2 at the ends).
        forearm_axial_inertia_kg_m2: Inertia of the centre line about itself (0 is allowed:
            the universal joints leave no spin freedom).
    """
    p = robot.params
    L, ell = p.rear_arm_length_m, p.forearm_length_m
    i_f = p.forearm_inertia_kg_m2 if forearm_inertia_kg_m2 is None else forearm_inertia_kg_m2
    model = pin.Model()
    model.name = robot.name
    model.gravity.linear[:] = (0.0, 0.0, -robot.g)
    arm_inertia_com = p.rear_arm_inertia_kg_m2 - p.rear_arm_mass_kg * p.rear_arm_com_m ** 2
    arm_body = pin.Inertia(p.rear_arm_mass_kg, np.array([p.rear_arm_com_m, 0.0, 0.0]),
                           np.diag([1e-6, arm_inertia_com, arm_inertia_com]))
    forearm_body = pin.Inertia(p.forearm_mass_kg, np.array([0.0, 0.0, -0.5 * ell]),
                               np.diag([i_f, i_f, forearm_axial_inertia_kg_m2]))
    arms, forearms = [], []
    for i in range(4):
        frame = np.column_stack([robot.radial[i], robot.tangential[i], [0.0, 0.0, 1.0]])
        arm, forearm = add_arm_and_forearm(model, frame, robot.base_points[i], L, arm_body,
                                           forearm_body, i + 1)
        arms.append(arm)
        forearms.append(forearm)
    plate_inertia = PLATE_ROTARY_INERTIA_KG_M2 * np.eye(3)
    lower = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "plate_lower")
    model.appendBodyToJoint(lower, pin.Inertia(p.lower_plate_mass_kg, np.zeros(3), plate_inertia),
                            pin.SE3.Identity())
    if payload.mass_kg > 0.0:
        model.appendBodyToJoint(lower, pin.Inertia(payload.mass_kg, np.zeros(3), plate_inertia),
                                pin.SE3.Identity())
    upper = model.addJoint(lower, pin.JointModelPZ(), pin.SE3.Identity(), "plate_separation")
    model.appendBodyToJoint(upper, pin.Inertia(p.upper_plate_mass_kg, np.zeros(3), plate_inertia),
                            pin.SE3.Identity())
    armature = np.zeros(model.nv)
    layout = VeloceLayout(model, arms, forearms, lower, upper)
    for v in layout.arm_v:
        armature[v] = p.rotor_inertia_kg_m2
    k = robot.k
    armature[layout.upper_v] = (p.screw_inertia_kg_m2 + payload.inertia_zz_kg_m2) / (k * k)
    model.armature = armature
    tip = pin.SE3(np.eye(3), np.array([0.0, 0.0, -ell]))
    constraints = []
    for i in range(4):
        part = upper if UPPER_CHAINS[i] else lower
        constraints.append(pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, forearms[i], tip, part,
            pin.SE3(np.eye(3), robot.plate_offsets[i]), pin.ReferenceFrame.LOCAL))
    return model, constraints, layout


def chain_state(robot: Veloce, model: pin.Model, layout: VeloceLayout, X: np.ndarray,
                X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (Q, V) of the tree for the task state (X, X_dot) (closures satisfied)."""
    p = robot.params
    ell = p.forearm_length_m
    q = robot.ik(X)
    s, g, d, A = robot.chain_vectors(X, q)
    q_dot = (A @ X_dot) / d
    s_dot = np.tile(X_dot[:3], (4, 1))
    s_dot[:, 2] += UPPER_CHAINS * robot.k * X_dot[3]
    s_dot -= g * q_dot[:, None]
    Q = pin.neutral(model)
    V = np.zeros(model.nv)
    for i in range(4):
        Q[layout.arm_q[i]] = q[i]
        V[layout.arm_v[i]] = q_dot[i]
        phi1, phi2, rates = universal_forearm_state(
            robot.radial[i], robot.tangential[i], np.array([0.0, 0.0, 1.0]), q[i], q_dot[i], s[i],
            s_dot[i], ell)
        Q[layout.forearm_q[i]:layout.forearm_q[i] + 2] = (phi1, phi2)
        V[layout.forearm_v[i]:layout.forearm_v[i] + 2] = rates
    Q[layout.lower_q:layout.lower_q + 3] = X[:3]
    V[layout.lower_v:layout.lower_v + 3] = X_dot[:3]
    Q[layout.upper_q] = robot.separation(float(X[3]))
    V[layout.upper_v] = robot.k * X_dot[3]
    return Q, V
