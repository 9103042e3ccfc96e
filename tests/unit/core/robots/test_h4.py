"""Kinematics, paper model and Pinocchio plant of the seed 003 H-4 + tilting table."""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.robots import load_robot, robot_from_dict
from pkm_ros.core.robots.h4 import AXIS
from pkm_ros.core.robots.h4_chain import build_pinocchio, chain_state, task_state

ROBOT = load_robot("h4")
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0])
SCALE = np.array([0.05, 0.05, 0.03, 0.35, 0.35])  # half-extent of the sampled volume


def grid() -> list[np.ndarray]:
    """Poses over the working volume: +-50 mm in x, y, +-30 mm in z, +-20 deg of tilts."""
    axes = [np.linspace(-1, 1, 3)] * 5
    return [CENTRE + SCALE * np.array(c) for c in itertools.product(*axes)]


def random_states(n: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Random (X, X_dot, X_ddot) inside the volume at machining-like rates."""
    rng = np.random.default_rng(seed)
    return [(CENTRE + SCALE * rng.uniform(-1, 1, 5), rng.uniform(-1, 1, 5) * [0.1, 0.1, 0.1, 1, 1],
             rng.uniform(-1, 1, 5) * [2, 2, 2, 20, 20]) for _ in range(n)]


def test_fk_inverts_ik_over_the_volume() -> None:
    """FK(IK(X)) = X from the home pose and from a nearby guess, over 243 poses."""
    for X in grid():
        q = ROBOT.ik(X)
        assert_allclose(ROBOT.fk(q), X, atol=1e-11)
        assert_allclose(ROBOT.fk(q, X + 1e-3), X, atol=1e-11)


def test_ik_places_every_forearm_at_its_length() -> None:
    """The elbows of IK(X) are exactly l from their plate attachments (independent rebuild)."""
    p = ROBOT.params
    for X in grid()[::7]:
        q = ROBOT.ik(X)
        b = np.array([np.cos(X[3]), 0.0, -np.sin(X[3])])
        d = np.array([-np.sin(X[3]), 0.0, -np.cos(X[3])])
        centre = X[:3] - p.tool_length_m * d
        for i, side in enumerate([1, -1, -1, 1]):
            B = centre + side * 0.5 * p.central_bar_length_m * b + ROBOT.attachments[i]
            C = ROBOT.base_points[i] + p.rear_arm_length_m * (
                np.cos(q[i]) * ROBOT.radial[i] - np.sin(q[i]) * AXIS)
            assert_allclose(np.linalg.norm(B - C), p.forearm_length_m, atol=1e-12)


def test_inverse_jacobian_matches_finite_differences_of_ik() -> None:
    """J_m = dIK/dX by central differences (h = 1e-6) at random poses."""
    for X, _, _ in random_states(20, 1):
        numeric = np.column_stack([(ROBOT.ik(X + 1e-6 * e) - ROBOT.ik(X - 1e-6 * e)) / 2e-6
                                   for e in np.eye(5)])
        assert_allclose(ROBOT.inverse_jacobian(X), numeric, atol=2e-8)


def test_inverse_jacobian_dot_matches_finite_differences() -> None:
    """J_m_dot = dJ_m/dt along X_dot by central differences (h = 1e-6 s)."""
    for X, X_dot, _ in random_states(20, 2):
        h = 1e-6
        numeric = (ROBOT.inverse_jacobian(X + h * X_dot)
                   - ROBOT.inverse_jacobian(X - h * X_dot)) / (2 * h)
        assert_allclose(ROBOT.inverse_jacobian_dot(X, X_dot), numeric, atol=1e-7)


def test_joint_reference_acceleration_is_the_second_derivative_of_ik() -> None:
    """q_ddot = J_m X_ddot + J_m_dot X_dot equals d2/dt2 IK(X(t)) along a quadratic path."""
    for X, X_dot, X_ddot in random_states(20, 3):
        h = 1e-4

        def path(t: float, X=X, X_dot=X_dot, X_ddot=X_ddot) -> np.ndarray:
            return ROBOT.ik(X + t * X_dot + 0.5 * t * t * X_ddot)

        _, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        assert_allclose(q_dot, (path(h) - path(-h)) / (2 * h), atol=1e-7)
        assert_allclose(q_ddot, (path(h) - 2 * path(0.0) + path(-h)) / h ** 2, atol=2e-5)


@pytest.mark.parametrize(("index", "value", "field"), [
    (3, 0.9, "pitch"), (3, -0.9, "pitch"), (4, 0.8, "alpha"), (2, -0.4, "chain"),
    (0, np.nan, "not finite")])
def test_unreachable_poses_are_refused_naming_the_coordinate(index: int, value: float,
                                                             field: str) -> None:
    """A tilt beyond a stroke names pitch or alpha; a pose out of reach names its chain."""
    X = CENTRE.copy()
    X[index] = value
    with pytest.raises(WorkspaceError, match=field):
        ROBOT.ik(X)


def test_end_stop_refusal_names_the_actuator() -> None:
    """check_workspace refuses a reachable pose whose arm angle is past its end stop."""
    narrow = robot_from_dict(_yaml_with(q_max=0.3))
    with pytest.raises(WorkspaceError, match="needs q"):
        narrow.check_workspace(np.array([0.0435, 0.0, 0.116, 0.2942, 0.0]))


def _yaml_with(**values: float) -> dict:
    data = copy.deepcopy(load_yaml(resolve("robots", "h4")))
    for key, value in values.items():
        data["parameters"][key]["value"] = value
    return data


@pytest.mark.parametrize(("key", "value", "field"), [
    ("q_min", 2.0, "q_min"), ("pitch_limit", 1.6, "pitch_limit"),
    ("rear_arm_com", 0.3, "rear_arm_com"), ("tool_com", 0.2, "tool_com"),
    ("forearm_length", -1.0, "forearm_length")])
def test_inconsistent_parameters_are_refused_naming_the_field(key: str, value: float,
                                                              field: str) -> None:
    """Each inconsistent parameter gives a ConfigError naming it."""
    with pytest.raises(ConfigError, match=field):
        robot_from_dict(_yaml_with(**{key: value}))


def _constraint_residuals(model, constraints, Q, V) -> tuple[float, float]:
    data = model.createData()
    pin.forwardKinematics(model, data, Q, V)
    gap, speed = 0.0, 0.0
    for c in constraints:
        M1 = data.oMi[c.joint1_id] * c.joint1_placement
        M2 = data.oMi[c.joint2_id] * c.joint2_placement
        gap = max(gap, float(np.max(np.abs(M1.translation - M2.translation))))
        w1 = data.v[c.joint1_id]
        w2 = data.v[c.joint2_id]
        p1 = data.oMi[c.joint1_id].rotation @ (w1.linear + np.cross(
            w1.angular, c.joint1_placement.translation))
        p2 = data.oMi[c.joint2_id].rotation @ (w2.linear + np.cross(
            w2.angular, c.joint2_placement.translation))
        speed = max(speed, float(np.max(np.abs(p1 - p2))))
    return gap, speed


def test_state_from_task_closes_every_loop_and_round_trips() -> None:
    """The tree state of (X, X_dot) closes all 5 loops in position and velocity, and the
    tool frame and task_from_state give back (X, X_dot)."""
    mech = ROBOT.mechanism()
    model = mech.model
    data = model.createData()
    tool = model.getFrameId("tool")
    for X, X_dot, _ in random_states(15, 4):
        Q, V = mech.state_from_task(X, X_dot)
        gap, speed = _constraint_residuals(model, mech.constraints, Q, V)
        assert gap < 1e-12 and speed < 1e-12
        pin.framesForwardKinematics(model, data, Q)
        assert_allclose(data.oMf[tool].translation, X[:3], atol=1e-12)
        assert_allclose(data.oMf[tool].rotation, pin.utils.rpyToMatrix(0.0, X[3], 0.0),
                        atol=1e-12)
        back, back_dot = mech.task_from_state(Q, V)
        assert_allclose(back, X, atol=1e-12)
        assert_allclose(back_dot, X_dot, atol=1e-12)


def test_mechanism_declares_five_revolute_actuators_and_the_sensor_joint() -> None:
    """Four arm motors and the table, revolute, ratio 1, plus the frames tool and table."""
    mech = ROBOT.mechanism()
    assert mech.actuated_joints == ("q1", "q2", "q3", "q4", "table")
    assert mech.joint_kinds() == ("revolute",) * 5
    assert mech.model.existFrame("tool") and mech.model.existFrame("table")
    assert mech.model.existJointName("table")
    nv, rows = mech.model.nv, sum(c.residualSize() for c in mech.constraints)
    assert nv - rows == 5


def _split_mass_dynamics():
    p = ROBOT.params
    model, constraints, layout = build_pinocchio(
        ROBOT, forearm_inertia_kg_m2=p.forearm_mass_kg * p.forearm_length_m ** 2 / 4,
        forearm_axial_inertia_kg_m2=0.0)
    data = model.createData()
    cms = pin.StdVec_RigidConstraintModel(constraints)
    cds = pin.StdVec_RigidConstraintData([c.createData() for c in cms])
    pin.initConstraintDynamics(model, data, cms, cds)
    return model, data, cms, cds, layout


def test_paper_inverse_dynamics_equals_pinocchio_with_split_mass_forearms() -> None:
    """Under the seed's assumptions (split-mass forearms) the eq 1-2 torques, applied to the
    Pinocchio closed chain, give exactly the task acceleration they were computed for."""
    model, data, cms, cds, layout = _split_mass_dynamics()
    for X, X_dot, X_ddot in random_states(12, 5):
        tau = ROBOT.inverse_dynamics_task(X, X_dot, X_ddot)
        Q, V = chain_state(ROBOT, model, layout, X, X_dot)
        torque = np.zeros(model.nv)
        torque[layout.arm_v] = tau
        a = pin.constraintDynamics(model, data, Q, V, torque, cms, cds,
                                   pin.ProximalSettings(1e-14, 0.0, 1))
        _, _, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        assert_allclose(a[layout.arm_v], q_ddot[:4], rtol=1e-7, atol=1e-7)
        # the plate follows too: the tip's acceleration from the left bar and the central bar
        arm = task_state(ROBOT, layout, Q, V)[0][:3] - Q[layout.left_q:layout.left_q + 3]
        theta_ddot = a[layout.pitch_v]
        tip = (a[layout.left_v:layout.left_v + 3] + theta_ddot * np.cross(AXIS, arm)
               - X_dot[3] ** 2 * arm)
        assert_allclose(tip, X_ddot[:3], rtol=1e-7, atol=1e-7)
        assert_allclose(theta_ddot, X_ddot[3], rtol=1e-7, atol=1e-7)


def test_plant_forearms_differ_from_the_paper_model() -> None:
    """With uniform forearm bars (the plant's truth) the paper torques leave a residual
    acceleration: the model error the controllers face."""
    mech = ROBOT.mechanism()
    model, layout = mech.model, build_pinocchio(ROBOT)[2]
    data = model.createData()
    cms = pin.StdVec_RigidConstraintModel(mech.constraints)
    cds = pin.StdVec_RigidConstraintData([c.createData() for c in cms])
    pin.initConstraintDynamics(model, data, cms, cds)
    X, X_dot, X_ddot = random_states(1, 6)[0]
    Q, V = mech.state_from_task(X, X_dot)
    torque = np.zeros(model.nv)
    torque[layout.arm_v] = ROBOT.inverse_dynamics_task(X, X_dot, X_ddot)
    a = pin.constraintDynamics(model, data, Q, V, torque, cms, cds,
                               pin.ProximalSettings(1e-14, 0.0, 1))
    error = a[layout.arm_v] - ROBOT.joint_reference(X, X_dot, X_ddot)[2][:4]
    assert np.max(np.abs(error)) > 1e-3


def test_task_inertia_is_symmetric_positive_and_equals_b_in_task_space() -> None:
    """Lambda = J_m^T B J_m (eq 10's M_d) is symmetric positive definite."""
    for X, X_dot, _ in random_states(10, 7):
        Lambda, _, J, _, _ = ROBOT.task_model(X, X_dot)
        assert_allclose(Lambda, Lambda.T, atol=1e-14)
        assert np.all(np.linalg.eigvalsh(Lambda) > 0.0)
        assert_allclose(Lambda, J.T @ ROBOT.mass_matrix(X) @ J, rtol=1e-10, atol=1e-12)


def test_task_force_maps_a_table_wrench_to_the_tool() -> None:
    """A force -f on the workpiece at a contact point c, read across the table joint by
    Newton-Euler, becomes h = (f, e . (c - tip) x f) on the tool."""
    model, _, layout = build_pinocchio(ROBOT)
    model.gravity.linear[:] = 0.0
    data = model.createData()
    X = np.array([0.03, 0.01, 0.118, 0.2, -0.15])
    Q, _ = chain_state(ROBOT, model, layout, X, np.zeros(5))
    pin.forwardKinematics(model, data, Q)
    f_tool = np.array([12.0, -7.0, 55.0])
    contact = X[:3] + np.array([0.002, -0.001, -0.004])
    oMt = data.oMi[layout.table]
    local_point = oMt.inverse().act(contact)
    local_force = oMt.rotation.T @ -f_tool
    fext = pin.StdVec_Force([pin.Force.Zero() for _ in range(model.njoints)])
    fext[layout.table] = pin.Force(local_force, np.cross(local_point, local_force))
    pin.rnea(model, data, Q, np.zeros(model.nv), np.zeros(model.nv), fext)
    reading = data.f[layout.table].vector
    h = ROBOT.task_force(reading, X)
    assert_allclose(h[:3], f_tool, atol=1e-12)
    assert_allclose(h[3], AXIS @ np.cross(contact - X[:3], f_tool), atol=1e-12)
