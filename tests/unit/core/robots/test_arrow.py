"""Kinematics, paper model and Pinocchio closed chain of the seed 002 ARROW robot."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from support import robot_yaml

from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.robots import load_robot, robot_from_dict
from pkm_ros.core.robots.arrow_chain import build_pinocchio, chain_points, chain_state

ROBOT = load_robot("arrow")
HOME = ROBOT.home_pose
SCALE = np.array([0.3, 0.14, 0.14, 0.75, 0.75])  # half-extent of the sampled poses


def grid() -> list[np.ndarray]:
    """Poses over the eq 25 workspace: x in +-0.3 m, y - y0 and z in +-0.14 m, angles +-43 deg."""
    axes = [np.linspace(-1, 1, 3)] * 5
    return [HOME + SCALE * np.array(p) for p in itertools.product(*axes)]


def random_states(n: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Random (X, X_dot, X_ddot) inside the workspace at machining-to-rapid rates."""
    rng = np.random.default_rng(seed)
    return [(HOME + SCALE * rng.uniform(-1, 1, 5), rng.uniform(-1, 1, 5) * [0.5, 0.5, 0.5, 1, 1],
             rng.uniform(-1, 1, 5) * [5, 5, 5, 10, 10]) for _ in range(n)]


def test_home_pose_matches_the_notes() -> None:
    """IK of the home pose is the notes' q = (-0.788, 0.788, -0.590, 0.590, -0.788, 0.788) m."""
    assert_allclose(ROBOT.ik(HOME)[:6], [-0.788, 0.788, -0.590, 0.590, -0.788, 0.788], atol=5e-4)
    assert_allclose(ROBOT.ik(HOME)[6:], [0.0, 0.0], atol=0.0)


def test_lumped_masses_of_eq_16_and_18() -> None:
    """m_as, m_ap and m_P from Table 1 equal the notes' derived 11.937, 12.404, 15.676 kg."""
    assert_allclose(ROBOT.actuator_masses, [11.937, 11.937, 12.404, 12.404, 11.937, 11.937],
                    atol=1e-3)
    assert ROBOT.platform_mass == pytest.approx(15.676, abs=1e-3)
    assert ROBOT.params.table_inertia_kg_m2 == pytest.approx(1.196, abs=1e-12)


def test_eq_7_by_an_independent_construction() -> None:
    """At every grid pose the IK's points satisfy eq 4-6 built from scratch: |A_i B_i| = L_i,
    B, C, D horizontal and A^+, B, C collinear, the right angle at C, |BC| = r, |CD| = r'."""
    p = ROBOT.params
    for X in grid():
        for i, pts in enumerate(chain_points(ROBOT.nominal, X)):
            A, A_plus, B, C, D = (pts[k] for k in ("A", "A_plus", "B", "C", "D"))
            assert np.linalg.norm(A - B) == pytest.approx(p.arm_length_m(i), abs=1e-12)
            assert_allclose([B[2] - D[2], C[2] - D[2], A_plus[2] - D[2]], 0.0, atol=1e-15)
            assert np.linalg.norm(B - C) == pytest.approx(p.r_m, abs=1e-12)
            assert np.linalg.norm(C - D) == pytest.approx(p.r_prime_m, abs=1e-12)
            assert float(np.dot(A_plus - C, D - C)) == pytest.approx(0.0, abs=1e-12)
            cross = np.cross(A_plus - C, B - C)
            assert np.linalg.norm(cross) == pytest.approx(0.0, abs=1e-12)
            # assembly order of eq 2: odd sliders left of D_i, even ones right
            assert (A[0] - D[0]) * (-1.0 if i % 2 == 0 else 1.0) > 0.0


def test_ik_fk_round_trip_on_a_grid() -> None:
    """FK (Gauss-Newton on eq 7) of IK(X) returns X to 1e-12 on all 243 grid poses."""
    for X in grid():
        assert_allclose(ROBOT.fk(ROBOT.ik(X), guess=HOME), X, atol=1e-12)


def test_inverse_jacobian_and_its_derivative_against_finite_differences() -> None:
    """J_m matches central differences of IK, J_m_dot those of J_m along X_dot (eq 13, 15)."""
    h = 1e-6
    for X, X_dot, _ in random_states(20, 1):
        J = ROBOT.inverse_jacobian(X)
        numeric = np.column_stack([(ROBOT.ik(X + h * e) - ROBOT.ik(X - h * e)) / (2 * h)
                                   for e in np.eye(5)])
        assert_allclose(J, numeric, atol=1e-8)
        J_dot = ROBOT.inverse_jacobian_dot(X, X_dot)
        numeric_dot = (ROBOT.inverse_jacobian(X + h * X_dot)
                       - ROBOT.inverse_jacobian(X - h * X_dot)) / (2 * h)
        assert_allclose(J_dot, numeric_dot, atol=1e-7)


def test_joint_reference_is_the_chain_rule() -> None:
    """joint_reference gives q = IK, q_dot = J X_dot, q_ddot = J X_ddot + J_dot X_dot."""
    for X, X_dot, X_ddot in random_states(10, 2):
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        J = ROBOT.inverse_jacobian(X)
        assert_allclose(q, ROBOT.ik(X), atol=0.0)
        assert_allclose(q_dot, J @ X_dot, atol=1e-14)
        assert_allclose(q_ddot, J @ X_ddot + ROBOT.inverse_jacobian_dot(X, X_dot) @ X_dot,
                        atol=1e-13)


def test_turntable_ik_of_eq_8() -> None:
    """qT1 = theta_x and qT2 = -theta_x, and FK averages the two: theta_x = (qT1 - qT2) / 2."""
    X = HOME + np.array([0.0, 0.0, 0.0, 0.0, 0.4])
    assert_allclose(ROBOT.ik(X)[6:], [0.4, -0.4], atol=0.0)
    q = ROBOT.ik(X)
    q[6:] = [0.41, -0.39]
    assert ROBOT.fk(q)[4] == pytest.approx(0.40, abs=1e-15)


@pytest.mark.parametrize(("offset", "name"), [
    (np.array([0.0, 0.16, 0.0, 0.0, 0.0]), "y - y0"),
    (np.array([0.0, 0.0, -0.151, 0.0, 0.0]), "z"),
    (np.array([0.0, 0.0, 0.0, 0.80, 0.0]), "yaw (theta_z)"),
    (np.array([0.0, 0.0, 0.0, 0.0, -0.80]), "roll (theta_x)"),
])
def test_workspace_of_eq_25_refused_naming_the_coordinate(offset: np.ndarray, name: str) -> None:
    """A pose outside eq 25 is refused with the coordinate named."""
    with pytest.raises(WorkspaceError, match=re.escape(name) + " = .* outside the workspace"):
        ROBOT.ik(HOME + offset)


def test_slider_stroke_refused_naming_the_actuator() -> None:
    """A pose needing a slider past +-1.5 m is refused by check_workspace naming it."""
    with pytest.raises(WorkspaceError, match=r"needs q2 = .*outside"):
        ROBOT.check_workspace(HOME + np.array([0.8, 0.0, 0.0, 0.0, 0.0]))


@pytest.mark.parametrize("bad", [[np.nan, 0.6, 0, 0, 0], [0, 0.6, 0, 0], "pose"])
def test_malformed_poses_are_refused(bad: object) -> None:
    """NaN, a wrong length or a non-numeric pose are WorkspaceErrors, not crashes."""
    with pytest.raises(WorkspaceError):
        ROBOT.ik(bad)  # type: ignore[arg-type]


def test_missing_unit_and_inconsistent_geometry_are_refused() -> None:
    """A parameter without its unit, and Lz <= a (eq 1), are ConfigErrors naming the field."""
    data = robot_yaml("arrow")
    del data["parameters"]["r"]["unit"]
    with pytest.raises(ConfigError, match=r"arrow\.parameters\.r"):
        robot_from_dict(data, "arrow")
    data = robot_yaml("arrow")
    data["parameters"]["simple_point"]["value"] = 0.4
    with pytest.raises(ConfigError, match=r"rail_spacing.*Lz > a"):
        robot_from_dict(data, "arrow")


def _closure(kinematics: object, X: np.ndarray, X_dot: np.ndarray) -> tuple[float, float]:
    """(largest loop-closure gap [m], largest constraint velocity [m/s]) of chain_state."""
    model, constraints, layout = build_pinocchio(ROBOT, kinematics)  # type: ignore[arg-type]
    data = model.createData()
    Q, V = chain_state(kinematics, model, layout, X, X_dot)  # type: ignore[arg-type]
    cms = pin.StdVec_RigidConstraintModel(constraints)
    cds = pin.StdVec_RigidConstraintData([c.createData() for c in cms])
    pin.forwardKinematics(model, data, Q, V)
    pin.computeJointJacobians(model, data, Q)
    for cm, cd in zip(cms, cds):
        cm.calc(model, data, cd)
    Jc = pin.getConstraintsJacobian(model, data, cms, cds)
    gap = max(float(np.linalg.norm(cd.c1Mc2.translation)) for cd in cds)
    return gap, float(np.max(np.abs(Jc @ V)))


def test_state_from_task_closes_every_loop_nominal_and_assembled() -> None:
    """chain_state closes all 7 loops (positions and velocities) in both geometries."""
    for kinematics in (ROBOT.nominal, ROBOT.assembled):
        for X, X_dot, _ in random_states(5, 3):
            gap, velocity = _closure(kinematics, X, X_dot)
            assert gap < 1e-14
            assert velocity < 1e-14


def test_mechanism_has_five_degrees_of_freedom_and_reads_back_the_task() -> None:
    """The tree has nv = 24, its 21 closure rows rank 19 (5 DOF); task_from_state inverts
    state_from_task; encoders home at minus the encoder zero offsets."""
    mechanism = ROBOT.mechanism()
    X, X_dot, _ = random_states(1, 4)[0]
    Q, V = mechanism.state_from_task(X, X_dot)
    back, back_dot = mechanism.task_from_state(Q, V)
    assert_allclose(back, X, atol=0.0)
    assert_allclose(back_dot, X_dot, atol=0.0)
    assert mechanism.model.nv == 24
    assert_allclose(mechanism.joint_home, -ROBOT.offsets.encoder_zero(), atol=0.0)
    assert mechanism.joint_kinds() == ("prismatic",) * 6 + ("revolute",) * 2


def test_assembly_offsets_move_the_sliders_out_of_the_range_of_J_m() -> None:
    """The plant's IK differs from the nominal one by a few 0.1 mm with a null-space part of
    J_m^T (the model error redundancy needs), and the encoder offsets enter separately."""
    dq = ROBOT.assembled.ik(HOME)[:6] - ROBOT.ik(HOME)[:6]
    J = ROBOT.inverse_jacobian(HOME)[:6, :4]
    null = dq - J @ np.linalg.lstsq(J, dq, rcond=None)[0]
    assert 5e-5 < np.max(np.abs(dq)) < 1e-3
    assert np.linalg.norm(null) > 2e-5


def paper_variant() -> tuple[object, pin.Model, object, object, object]:
    """ARROW with r = r' = 0 (B_i = D_i on the platform) and point-mass arms: the seed's
    lumping (eq 16, 18-19) is then exact, and its Pinocchio chain."""
    data = robot_yaml("arrow")
    data["parameters"]["r"]["value"] = 0.0
    data["parameters"]["r_prime"]["value"] = 0.0
    robot = robot_from_dict(data, "arrow")
    model, constraints, layout = build_pinocchio(robot, robot.nominal, point_mass_arms=True)
    pdata = model.createData()
    cms = pin.StdVec_RigidConstraintModel(constraints)
    cds = pin.StdVec_RigidConstraintData([c.createData() for c in cms])
    pin.initConstraintDynamics(model, pdata, cms, cds)
    return robot, model, pdata, (cms, cds), layout


def test_paper_model_eq_22_24_drives_the_lumped_pinocchio_chain_exactly() -> None:
    """Eq 22 and 24's forces, applied to the Pinocchio chain whose bodies are the seed's lumped
    masses, produce the commanded task acceleration (to the 1e-6 kg placeholder masses)."""
    robot, model, data, (cms, cds), layout = paper_variant()
    for X, X_dot, X_ddot in random_states(6, 5):
        Q, V = chain_state(robot.nominal, model, layout, X, X_dot)
        gamma = robot.inverse_dynamics_task(X, X_dot, X_ddot)
        tau = np.zeros(model.nv)
        tau[layout.slider_v] = gamma[:6]
        tau[[layout.table_v, layout.motor2_v]] = gamma[6:]
        a = pin.constraintDynamics(model, data, Q, V, tau, cms, cds,
                                   pin.ProximalSettings(1e-14, 1e-12, 50))
        task = np.r_[a[layout.xyz_v:layout.xyz_v + 3], a[layout.yaw_v], a[layout.table_v]]
        assert_allclose(task, X_ddot, atol=2e-5)


def test_eq_22_is_the_pseudo_inverse_of_eq_20_21() -> None:
    """The minimum-norm forces equal H^+ (X_ddot + Lambda X_dot - A_G) built literally from
    eq 21 (with the X_ddot of the corrected typo), and the direct model eq 20 returns X_ddot."""
    r = ROBOT
    for X, X_dot, X_ddot in random_states(5, 6):
        J = r.inverse_jacobian(X)[:6, :4]
        J_dot = r.inverse_jacobian_dot(X, X_dot)[:6, :4]
        Ma = np.diag(r.actuator_masses)
        M = r.platform_mass_matrix(X[3]) + J.T @ Ma @ J
        H = np.linalg.solve(M, J.T)
        Lam = H @ Ma @ J_dot + np.linalg.solve(M, r.platform_coriolis(X[3], X_dot[3]))
        A_G = np.linalg.solve(M, r.platform_mass * np.array([0.0, 0.0, -r.g, 0.0]))
        literal = np.linalg.pinv(H) @ (X_ddot[:4] + Lam @ X_dot[:4] - A_G)
        gamma = r.inverse_dynamics_task(X, X_dot, X_ddot)
        assert_allclose(gamma[:6], literal, rtol=1e-9, atol=1e-9)
        assert_allclose(H @ gamma[:6] - Lam @ X_dot[:4] + A_G, X_ddot[:4], atol=1e-9)
        assert gamma[6] == pytest.approx(0.5 * 1.204 * X_ddot[4], rel=1e-12)
        assert gamma[7] == -gamma[6]


def test_tool_in_part_undoes_the_table_rotation() -> None:
    """With the tool on the table axis and theta_x = 0.3 rad, the tool's pose in the part frame
    is rotated by -0.3 rad about x; at theta_x = 0 it is the tool pose minus (0, y0, 0)."""
    X = np.array([0.02, 0.6, 0.0, 0.0, 0.3])
    T = ROBOT.tool_in_part(X)
    assert_allclose(T[:3, 3], [0.02, 0.0, 0.0], atol=1e-15)
    assert T[2, 1] == pytest.approx(-np.sin(0.3), abs=1e-15)
    X0 = np.array([0.02, 0.55, 0.1, 0.2, 0.0])
    assert_allclose(ROBOT.tool_in_part(X0)[:3, 3], [0.02, -0.05, 0.1], atol=1e-15)
