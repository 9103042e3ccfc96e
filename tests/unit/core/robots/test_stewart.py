"""Kinematics, workspace and configuration of the seed 000 Stewart platform."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from support import robot_yaml

from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot, robot_from_dict
from pkm_ros.core.robots.stewart import TASK_NAMES
from pkm_ros.core.robots.stewart_geometry import euler_rate_matrix, euler_zyx, rotation_zyx

ROBOT = load_robot("stewart")
LIMITS = ROBOT.workspace_limits
K = 2.0 * math.pi * 16.0 / 0.002  # [rad/m] seed 000 Table 2: gamma = 16, Lbs = 2 mm
RNG = np.random.default_rng(2024)
POSES = [RNG.uniform(-1.0, 1.0, 6) * LIMITS for _ in range(12)]


def elementary(axis: int, angle: float) -> np.ndarray:
    """Rotation about a coordinate axis, built independently of rotation_zyx."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def legs_by_hand(X: np.ndarray) -> np.ndarray:
    """|p + R s_i - b_i| with the layout written out from the YAML description."""
    R = elementary(2, X[5]) @ elementary(1, X[4]) @ elementary(0, X[3])
    p = np.array([X[0], X[1], 0.227 + X[2]])
    lengths = []
    for i in range(6):
        k, sign = i // 2, (-1 if i % 2 == 0 else 1)
        top = math.radians(120 * k + sign * 18.5)
        bottom = math.radians(120 * k + sign * (60 - 8))
        s = 0.110 * np.array([math.cos(top), math.sin(top), 0.0])
        b = 0.345 * np.array([math.cos(bottom), math.sin(bottom), 0.0])
        lengths.append(np.linalg.norm(p + R @ s - b))
    return np.array(lengths)


def test_home_leg_length_matches_the_derived_value() -> None:
    """All six legs are 0.34549 m joint to joint at home (notes 1.3: 0.3455 m) and q = 0."""
    assert_allclose(ROBOT.ik_leg_lengths(np.zeros(6)), np.full(6, 0.3454881562443233),
                    rtol=1e-12)
    assert_allclose(ROBOT.ik(np.zeros(6)), np.zeros(6), atol=1e-9)


def test_ik_leg_lengths_match_an_independent_construction() -> None:
    """Closed-form IK equals the layout rebuilt from elementary rotations, at random poses."""
    for X in POSES:
        assert_allclose(ROBOT.ik_leg_lengths(X), legs_by_hand(X), rtol=1e-13)


def test_motor_angles_are_leg_extension_through_gear_and_screw() -> None:
    """theta_m = 2 pi gamma (l - l_home) / Lbs: 1 mm of extension is 8 motor turns."""
    X = POSES[0]
    assert_allclose(ROBOT.ik(X), K * (legs_by_hand(X) - ROBOT.l_home_m), rtol=1e-11)
    assert_allclose(ROBOT.motor_angles_from_leg_lengths(ROBOT.l_home_m + 1e-3),
                    8 * 2 * math.pi, rtol=1e-12)


def test_rotation_and_euler_angles_round_trip() -> None:
    """rotation_zyx equals Rz Ry Rx and euler_zyx recovers the angles."""
    roll, pitch, yaw = 0.1, -0.15, 0.3
    R = rotation_zyx(roll, pitch, yaw)
    assert_allclose(R, elementary(2, yaw) @ elementary(1, pitch) @ elementary(0, roll),
                    atol=1e-15)
    assert_allclose(euler_zyx(R), (roll, pitch, yaw), atol=1e-14)


def test_euler_rate_matrix_gives_the_angular_velocity() -> None:
    """omega = E Theta_dot equals vee(R_dot R^T) by finite differences of R."""
    theta = np.array([0.1, -0.15, 0.3])
    rates = np.array([0.7, -0.4, 1.1])
    h = 1e-7
    R_dot = (rotation_zyx(*(theta + h * rates)) - rotation_zyx(*(theta - h * rates))) / (2 * h)
    W = R_dot @ rotation_zyx(*theta).T
    omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
    assert_allclose(euler_rate_matrix(theta[1], theta[2]) @ rates, omega, rtol=1e-7)


def test_fk_converges_from_home_on_a_workspace_grid_with_corners() -> None:
    """FK(IK(X)) = X from the home guess on a 3^6 grid of the section-4 box (incl. corners)."""
    worst = 0.0
    for point in itertools.product((-1.0, 0.0, 1.0), repeat=6):
        X = np.array(point) * LIMITS
        worst = max(worst, float(np.max(np.abs(ROBOT.fk(ROBOT.ik(X)) - X))))
    assert worst < 1e-12


def test_fk_refuses_motor_angles_without_assembly() -> None:
    """Legs too short to reach each other raise WorkspaceError."""
    with pytest.raises(WorkspaceError, match="did not converge"):
        ROBOT.fk(np.full(6, -K * 0.3), max_iter=20)


def test_inverse_jacobian_matches_finite_differences_of_ik() -> None:
    """J_m equals the central difference of IK (Euler-angle rates) at random poses."""
    h = 1e-7
    for X in POSES:
        numeric = np.column_stack([(ROBOT.ik_leg_lengths(X + h * e)
                                    - ROBOT.ik_leg_lengths(X - h * e)) / (2 * h)
                                   for e in np.eye(6)]) * K
        assert_allclose(ROBOT.inverse_jacobian(X), numeric, rtol=1e-6, atol=1e-3)


def test_inverse_jacobian_dot_matches_finite_differences() -> None:
    """dJ_m/dt along X_dot equals the difference of J_m along X_dot."""
    h = 1e-7
    for X in POSES[:6]:
        X_dot = RNG.normal(size=6) * np.array([0.05, 0.05, 0.05, 0.5, 0.5, 0.5])
        numeric = (ROBOT.inverse_jacobian(X + h * X_dot)
                   - ROBOT.inverse_jacobian(X - h * X_dot)) / (2 * h)
        assert_allclose(ROBOT.inverse_jacobian_dot(X, X_dot), numeric, rtol=1e-6, atol=1e-2)


def test_joint_reference_equals_the_jacobian_formulas() -> None:
    """The fast joint_reference equals IK, J_m X_dot and J_m X_ddot + J_m_dot X_dot."""
    for X in POSES[:6]:
        X_dot = RNG.normal(size=6) * 0.1
        X_ddot = RNG.normal(size=6) * 0.3
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        J = ROBOT.inverse_jacobian(X)
        assert_allclose(q, ROBOT.ik(X), rtol=1e-12, atol=1e-9)
        assert_allclose(q_dot, J @ X_dot, rtol=1e-11, atol=1e-9)
        assert_allclose(q_ddot, J @ X_ddot + ROBOT.inverse_jacobian_dot(X, X_dot) @ X_dot,
                        rtol=1e-10, atol=1e-8)


@pytest.mark.parametrize("j", range(6))
def test_check_workspace_names_the_coordinate_outside_the_box(j: int) -> None:
    """A pose just past one section-4 limit is refused with that coordinate's name."""
    X = np.zeros(6)
    X[j] = -1.001 * LIMITS[j]
    with pytest.raises(WorkspaceError, match=f"pose {TASK_NAMES[j]} = "):
        ROBOT.check_workspace(X)
    with pytest.raises(WorkspaceError, match=TASK_NAMES[j]):
        ROBOT.ik(X)


def test_section_4_limits_are_the_papers() -> None:
    """|x|,|y| <= 20 mm, |z| <= 17 mm, |roll|,|pitch| <= 10 deg, |yaw| <= 20 deg."""
    assert_allclose(LIMITS, [0.02, 0.02, 0.017, math.radians(10), math.radians(10),
                             math.radians(20)], rtol=1e-15)


def test_every_pose_of_the_box_is_within_the_leg_strokes() -> None:
    """The assumed +-80 mm stroke covers every corner of the box (check_workspace passes)."""
    for point in itertools.product((-1.0, 1.0), repeat=6):
        ROBOT.check_workspace(np.array(point) * LIMITS)


def test_nan_pose_is_refused() -> None:
    """A NaN coordinate is outside the workspace."""
    with pytest.raises(WorkspaceError, match="pose z"):
        ROBOT.ik(np.array([0.0, 0.0, np.nan, 0.0, 0.0, 0.0]))


def test_reflected_inertia_and_transmission_by_hand() -> None:
    """m_r = k^2 J + (2 pi/Lbs)^2 J_screw = 470.58 kg, and the mechanism's actuator ratio is
    k = 2 pi gamma / Lbs."""
    assert_allclose(ROBOT.params.reflected_leg_mass_kg,
                    K ** 2 * 1.85e-7 + (2 * math.pi / 0.002) ** 2 * 3.2e-7, rtol=1e-12)
    assert_allclose(ROBOT.mechanism().actuator_ratio, K, rtol=1e-12)


def test_wrong_unit_is_refused() -> None:
    """A parameter given in mm instead of m is refused naming the field."""
    data = robot_yaml("stewart")
    data["parameters"]["ra"]["unit"] = "mm"
    with pytest.raises(ConfigError, match=r"parameters\.ra\.unit"):
        robot_from_dict(data, "stewart")


def test_missing_source_is_refused() -> None:
    """Every physical parameter needs a source."""
    data = robot_yaml("stewart")
    data["parameters"]["mp"]["source"] = " "
    with pytest.raises(ConfigError, match=r"mp\.source"):
        robot_from_dict(data, "stewart")
    data = robot_yaml("stewart")
    data["plant"]["actuators"]["torque_constant"]["source"] = " "
    with pytest.raises(ConfigError, match=r"torque_constant\.source"):
        build_plant(robot_from_dict(data, "stewart"))


def test_stroke_shorter_than_the_actuator_body_is_refused() -> None:
    """A stroke that would make the leg shorter than lio is refused."""
    data = robot_yaml("stewart")
    data["parameters"]["half_stroke"]["value"] = 0.1
    with pytest.raises(ConfigError, match="half_stroke"):
        robot_from_dict(data, "stewart")


def test_unstable_baumgarte_gains_are_refused() -> None:
    """Plant Baumgarte gains unstable at the substep are refused when the plant is built."""
    data = robot_yaml("stewart")
    data["plant"]["integrator"]["baumgarte_kp"] = 1e9
    with pytest.raises(ConfigError, match="Baumgarte"):
        build_plant(robot_from_dict(data, "stewart"))
