"""A Delta-like rear arm with its parallelogram forearm modelled as the centre line on a
universal joint at the elbow (VELOCE, H-4): the Pinocchio joints, and the two forearm angles
and rates that align it with the elbow-to-plate vector."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin


def universal_forearm_state(radial: np.ndarray, axis: np.ndarray, vertical: np.ndarray,
                            q: float, q_dot: float, s: np.ndarray, s_dot: np.ndarray,
                            length_m: float) -> tuple[float, float, np.ndarray]:
    """(phi1, phi2) of the elbow's universal joint (first axis the motor axis ``axis``, second
    the arm's radial axis, R = Ry(phi1) Rx(phi2) in the arm frame) and their rates, for a
    forearm from elbow to plate along ``s`` [m] moving at ``s_dot`` [m/s].

    Args:
        radial: The arm's radial unit vector (its x axis at q = 0).
        axis: The motor axis w (the arm frame's y axis).
        vertical: The arm frame's z axis at q = 0.
        q: Motor angle [rad].
        q_dot: Motor rate [rad/s].
        s: Elbow-to-plate vector [m].
        s_dot: Its rate [m/s].
        length_m: Forearm length [m].
    """
    frame = np.column_stack([radial, axis, vertical])
    R_arm = frame @ pin.exp3(np.array([0.0, q, 0.0]))
    n, n_dot = s / length_m, s_dot / length_m
    b = R_arm.T @ n
    b_dot = R_arm.T @ (n_dot - np.cross(q_dot * axis, n))
    phi2 = math.asin(float(np.clip(b[1], -1.0, 1.0)))
    phi1 = math.atan2(-float(b[0]), -float(b[2]))
    c1, s1, c2, s2 = math.cos(phi1), math.sin(phi1), math.cos(phi2), math.sin(phi2)
    # b = (-sin phi1 cos phi2, sin phi2, -cos phi1 cos phi2) for R = Ry(phi1) Rx(phi2)
    jac = np.array([[-c1 * c2, s1 * s2], [0.0, c2], [s1 * c2, c1 * s2]])
    rates = np.linalg.lstsq(jac, b_dot, rcond=None)[0]
    return phi1, phi2, rates


def add_arm_and_forearm(model: pin.Model, frame: np.ndarray, base_point: np.ndarray,
                        arm_length_m: float, arm_body: pin.Inertia, forearm_body: pin.Inertia,
                        number: int) -> tuple[int, int]:
    """Add motor joint ``q<number>`` (revolute about the frame's y axis at ``base_point``,
    the arm along its x axis) and the elbow's universal joint ``forearm<number>`` (axes: the
    motor axis, then the arm's radial axis); return their joint ids."""
    arm = model.addJoint(0, pin.JointModelRY(), pin.SE3(frame, base_point), f"q{number}")
    model.appendBodyToJoint(arm, arm_body, pin.SE3.Identity())
    forearm = model.addJoint(
        arm, pin.JointModelUniversal(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])),
        pin.SE3(np.eye(3), np.array([arm_length_m, 0.0, 0.0])), f"forearm{number}")
    model.appendBodyToJoint(forearm, forearm_body, pin.SE3.Identity())
    return arm, forearm
