"""Kinematics, paper model, regressor and Pinocchio plant of the seed 004 VELOCE robot."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from support import robot_yaml

from pkm_ros.core.errors import ConfigError, EndStopError, WorkspaceError
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot, robot_from_dict
from pkm_ros.core.robots.veloce import Payload
from pkm_ros.core.robots.veloce_chain import VeloceLayout, build_pinocchio, chain_state
from pkm_ros.core.simulate import build_run, simulate

ROBOT = load_robot("veloce")
HOME = np.array([0.0, 0.0, -0.70, 0.0])
LAYOUT = build_pinocchio(ROBOT, ROBOT.payload)[2]  # the plant's tree has the same indices
RNG_SCALE = np.array([0.12, 0.12, 0.06, 0.6])  # half-extent of the sampled working volume


def working_grid() -> list[np.ndarray]:
    """Poses over the working volume: x, y in +-0.12 m, z in -0.76..-0.64 m, theta +-0.6 rad."""
    axes = [np.linspace(-0.12, 0.12, 3), np.linspace(-0.12, 0.12, 3),
            np.linspace(-0.76, -0.64, 3), np.linspace(-0.6, 0.6, 3)]
    return [np.array(pose) for pose in itertools.product(*axes)]


def random_states(n: int, seed: int) -> list[tuple[np.ndarray, ...]]:
    """Random (X, X_dot, X_ddot) inside the working volume at pick-and-place rates."""
    rng = np.random.default_rng(seed)
    return [(HOME + RNG_SCALE * rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4) * [1, 1, 1, 6],
             rng.uniform(-1, 1, 4) * [20, 20, 20, 100]) for _ in range(n)]


def split_mass_plant_model(payload: Payload | None = None) -> tuple:
    """Pinocchio tree whose forearms are exactly the paper's split masses (I = m l^2 / 4)."""
    p = ROBOT.params
    payload = payload or Payload()
    model, constraints, layout = build_pinocchio(
        ROBOT, payload, forearm_inertia_kg_m2=p.forearm_mass_kg * p.forearm_length_m ** 2 / 4,
        forearm_axial_inertia_kg_m2=0.0)
    data = model.createData()
    cms = pin.StdVec_RigidConstraintModel(constraints)
    cds = pin.StdVec_RigidConstraintData([c.createData() for c in cms])
    pin.initConstraintDynamics(model, data, cms, cds)
    return model, data, cms, cds, layout


def constrained_acceleration(model, data, cms, cds, layout, X, X_dot, torque) -> np.ndarray:
    """Pinocchio constraint dynamics (no Baumgarte, no regularisation) under actuator torques."""
    Q, V = chain_state(ROBOT, model, layout, X, X_dot)
    tau = np.zeros(model.nv)
    tau[layout.arm_v] = torque
    return pin.constraintDynamics(model, data, Q, V, tau, cms, cds,
                                  pin.ProximalSettings(1e-14, 0.0, 1))


# -- kinematics -------------------------------------------------------------------------------
def test_paper_parameters_are_the_notes_light_set() -> None:
    """The split-mass lumping of the YAML bodies is Phi = [0.6, 0.25, 0.6, 0.03, 0.05, 0]."""
    assert_allclose(ROBOT.paper_parameters.vector(), [0.6, 0.25, 0.6, 0.03, 0.05, 0.0],
                    rtol=1e-7)


def test_fk_inverts_ik_on_a_grid_over_the_working_volume() -> None:
    """FK(IK(X)) = X from the home pose and from a nearby guess, over 81 poses."""
    for X in working_grid():
        q = ROBOT.ik(X)
        assert_allclose(ROBOT.fk(q), X, atol=1e-12)
        assert_allclose(ROBOT.fk(q, X + 1e-3), X, atol=1e-12)
        assert_allclose(ROBOT.ik(ROBOT.fk(q)), q, atol=1e-12)


def test_home_pose_is_symmetric_and_elbow_out() -> None:
    """At the home pose the opposite chains share one angle and the arms point down-outward."""
    q = ROBOT.ik(HOME)
    assert_allclose(q[0], q[2], atol=1e-14)
    assert_allclose(q[1], q[3], atol=1e-14)
    assert np.all((q > 0.0) & (q < 0.5))


def test_inverse_jacobian_matches_finite_differences_of_ik() -> None:
    """J_m (eq 1, equiprojectivity) equals the central difference of IK over the grid."""
    h = 1e-6
    for X in working_grid()[::4]:
        numeric = np.column_stack([(ROBOT.ik(X + h * e) - ROBOT.ik(X - h * e)) / (2 * h)
                                   for e in np.eye(4)])
        assert_allclose(ROBOT.inverse_jacobian(X), numeric, rtol=1e-7, atol=1e-8)


def test_inverse_jacobian_derivative_matches_finite_differences() -> None:
    """dJ_m/dt (eq 2) along X_dot equals the central difference of J_m along that direction."""
    h = 1e-6
    for X, X_dot, _ in random_states(10, 2):
        numeric = (ROBOT.inverse_jacobian(X + h * X_dot)
                   - ROBOT.inverse_jacobian(X - h * X_dot)) / (2 * h)
        assert_allclose(ROBOT.inverse_jacobian_dot(X, X_dot), numeric, rtol=1e-6, atol=1e-7)


def test_joint_reference_is_eq_1_and_eq_2() -> None:
    """joint_reference gives q = IK(X), q_dot = J_m X_dot, q_ddot = J_m X_ddot + J_m_dot X_dot."""
    for X, X_dot, X_ddot in random_states(10, 3):
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        J = ROBOT.inverse_jacobian(X)
        assert_allclose(q, ROBOT.ik(X), atol=1e-14)
        assert_allclose(q_dot, J @ X_dot, rtol=1e-12, atol=1e-13)
        assert_allclose(q_ddot, J @ X_ddot + ROBOT.inverse_jacobian_dot(X, X_dot) @ X_dot,
                        rtol=1e-11, atol=1e-11)


def test_joint_acceleration_matches_differences_along_a_path() -> None:
    """q_ddot of a task path X(t) equals the second difference of IK(X(t))."""
    h = 1e-4
    for X, X_dot, X_ddot in random_states(5, 4):
        path = [ROBOT.ik(X + t * X_dot + 0.5 * t * t * X_ddot) for t in (-h, 0.0, h)]
        _, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        assert_allclose(q_dot, (path[2] - path[0]) / (2 * h), rtol=1e-6, atol=1e-7)
        assert_allclose(q_ddot, (path[2] - 2 * path[1] + path[0]) / h ** 2, rtol=1e-4,
                        atol=1e-4)


def test_unreachable_poses_are_refused_naming_the_pose() -> None:
    """Out of reach, past the screw stroke, past an end stop or non-finite: WorkspaceError."""
    with pytest.raises(WorkspaceError, match=r"pose \[0\.9, 0, -0\.7, 0\] is out of reach"):
        ROBOT.ik(np.array([0.9, 0.0, -0.7, 0.0]))
    with pytest.raises(WorkspaceError, match="screw stroke"):
        ROBOT.ik(np.array([0.0, 0.0, -0.7, 2.5]))
    with pytest.raises(WorkspaceError, match="needs q"):
        ROBOT.check_workspace(np.array([0.0, 0.0, -0.45, 0.0]))
    with pytest.raises(WorkspaceError, match="not finite"):
        ROBOT.ik(np.array([0.0, np.nan, -0.7, 0.0]))


def test_fk_of_an_impossible_configuration_is_refused() -> None:
    """Arms folded beyond any assembly give WorkspaceError instead of a wrong pose."""
    with pytest.raises(WorkspaceError, match="no assembly"):
        ROBOT.fk(np.array([-1.5, 1.5, -1.5, 1.5]))


# -- paper model and regressor ------------------------------------------------------------------
def test_regressor_times_phi_is_the_model_torque() -> None:
    """Y(q, q_dot, q_ddot) Phi equals inverse_dynamics for random states and random Phi."""
    rng = np.random.default_rng(5)
    for X, X_dot, X_ddot in random_states(10, 5):
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        phi = rng.uniform(0.01, 2.0, 6)
        Y = ROBOT.regressor(q, q_dot, q_ddot)
        assert_allclose(Y @ phi, ROBOT.inverse_dynamics(q, q_dot, q_ddot, phi=phi),
                        rtol=1e-10, atol=1e-11)
        assert_allclose(ROBOT.regressor_task(X, X_ddot, q, q_ddot), Y, rtol=1e-10, atol=1e-11)


def test_model_is_m_qdd_plus_c_qd_plus_g() -> None:
    """inverse_dynamics = M q_ddot + C q_dot + G, with M symmetric positive definite."""
    for X, X_dot, X_ddot in random_states(5, 6):
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        M = ROBOT.mass_matrix(q)
        C = ROBOT.coriolis_matrix(q, q_dot)
        assert_allclose(M, M.T, atol=1e-14)
        assert np.all(np.linalg.eigvalsh(M) > 0.0)
        assert_allclose(C @ q_dot, ROBOT.velocity_coupling(q, q_dot), rtol=1e-10, atol=1e-12)
        assert_allclose(M @ q_ddot + C @ q_dot + ROBOT.gravity(q),
                        ROBOT.inverse_dynamics(q, q_dot, q_ddot), rtol=1e-10, atol=1e-11)


def test_m_dot_minus_two_c_is_skew_symmetric() -> None:
    """dM/dt - 2 C (dM/dt by central differences along q_dot) is skew-symmetric."""
    h = 1e-6
    for X, X_dot, _ in random_states(5, 7):
        q = ROBOT.ik(X)
        q_dot = ROBOT.inverse_jacobian(X) @ X_dot
        M_dot = (ROBOT.mass_matrix(q + h * q_dot) - ROBOT.mass_matrix(q - h * q_dot)) / (2 * h)
        N = M_dot - 2.0 * ROBOT.coriolis_matrix(q, q_dot)
        assert_allclose(N, -N.T, atol=1e-7)


def test_paper_model_equals_pinocchio_when_forearms_are_split_masses() -> None:
    """Under the paper's torque the split-mass Pinocchio chain accelerates exactly as commanded."""
    model, data, cms, cds, layout = split_mass_plant_model()
    for X, X_dot, X_ddot in random_states(8, 8):
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        torque = ROBOT.inverse_dynamics(q, q_dot, q_ddot)
        a = constrained_acceleration(model, data, cms, cds, layout, X, X_dot, torque)
        assert_allclose(a[layout.arm_v], q_ddot, rtol=1e-10, atol=1e-10)
        assert_allclose(a[layout.lower_v:layout.lower_v + 3], X_ddot[:3], rtol=1e-10,
                        atol=1e-10)


def test_payload_term_equals_pinocchio_with_the_payload_on_the_tool() -> None:
    """With m_load = 1.5 kg in Phi the model matches the split-mass chain carrying 1.5 kg."""
    model, data, cms, cds, layout = split_mass_plant_model(Payload(1.5, 0.0))
    phi = ROBOT.paper_parameters.vector()
    phi[5] = 1.5
    for X, X_dot, X_ddot in random_states(4, 9):
        q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
        torque = ROBOT.inverse_dynamics(q, q_dot, q_ddot, phi=phi)
        a = constrained_acceleration(model, data, cms, cds, layout, X, X_dot, torque)
        assert_allclose(a[layout.arm_v], q_ddot, rtol=1e-10, atol=1e-10)


def arm_torque(layout: VeloceLayout, torque: np.ndarray, nv: int) -> np.ndarray:
    """The generalized force of motor torques on the four arm joints."""
    tau = np.zeros(nv)
    tau[layout.arm_v] = torque
    return tau


def test_gravity_model_holds_the_full_inertia_plant_still() -> None:
    """G(q) holds the true (uniform-bar) plant at rest: gravity depends only on the masses."""
    plant = build_plant(ROBOT)
    chain, layout = plant.chain, LAYOUT
    for X in working_grid()[::10]:
        Q, V = chain_state(ROBOT, chain.model, layout, X, np.zeros(4))
        a = chain.acceleration(Q, V, arm_torque(layout, ROBOT.gravity(ROBOT.ik(X)), 16))
        assert_allclose(a, 0.0, atol=1e-7)


def test_full_forearm_inertia_makes_the_model_honestly_imperfect() -> None:
    """With uniform bars (m l^2/12) the plant's response to the model torque deviates visibly."""
    plant = build_plant(ROBOT)
    X, X_dot, X_ddot = random_states(1, 10)[0]
    q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_ddot)
    Q, V = chain_state(ROBOT, plant.chain.model, LAYOUT, X, X_dot)
    tau = arm_torque(LAYOUT, ROBOT.inverse_dynamics(q, q_dot, q_ddot), 16)
    a = plant.chain.acceleration(Q, V, tau)
    deviation = np.abs(a[LAYOUT.arm_v] - q_ddot)
    assert 1e-3 * np.abs(q_ddot).max() < deviation.max() < 0.5 * np.abs(q_ddot).max()


# -- plant ---------------------------------------------------------------------------------------
def test_chain_state_closes_every_loop_with_consistent_velocities() -> None:
    """The analytic tree state closes the four loops (gap < 1e-12 m) with J_c V = 0, and the
    mechanism reads the task state back."""
    plant = build_plant(ROBOT)
    model, data = plant.chain.model, plant.chain.model.createData()
    for X, X_dot, _ in random_states(5, 11):
        Q, V = chain_state(ROBOT, model, LAYOUT, X, X_dot)
        plant.chain.set_state(Q, V)
        assert plant.chain.loop_closure_gap() < 1e-12
        X_back, X_dot_back = plant.mechanism.task_from_state(Q, V)
        assert_allclose(X_back, X, atol=1e-14)
        assert_allclose(X_dot_back, X_dot, atol=1e-12)
        pin.computeJointJacobians(model, data, Q)
        for cm, cd in zip(plant.chain.constraints, plant.chain.constraint_datas):
            cm.calc(model, data, cd)
        J_c = pin.getConstraintsJacobian(model, data, plant.chain.constraints,
                                         plant.chain.constraint_datas)
        assert_allclose(J_c @ V, 0.0, atol=1e-12)


def test_torque_is_saturated_at_the_motor_peak() -> None:
    """Commands beyond 127 N*m are applied as exactly +-127 N*m."""
    plant = build_plant(ROBOT)
    plant.reset(HOME)
    plant.step(np.array([500.0, -500.0, 20.0, -127.5]), 1e-4)
    assert_allclose(plant.truth().actuator_effort, [127.0, -127.0, 20.0, -127.0])


def test_encoder_reports_whole_counts() -> None:
    """Encoder readings are whole multiples of 2 pi / 20480000 rad (5000 periods x 4096)."""
    plant = build_plant(ROBOT)
    count = 2.0 * np.pi / 20480000.0
    assert_allclose(plant.parts.encoder.resolution, count, rtol=1e-15)
    plant.reset(np.array([0.03, -0.02, -0.68, 0.1]))
    plant.step(np.array([1.0, -1.0, 0.5, 0.2]), 1e-4)
    counts = plant.measure().position / count
    assert_allclose(counts, np.round(counts), atol=1e-6)
    assert_allclose(plant.measure().position, plant.truth().actuator_position,
                    atol=0.5 * count + 1e-15)


def test_plant_reports_an_end_stop_instead_of_passing_it() -> None:
    """Unpowered, the arms fall under gravity until one hits its end stop (EndStopError)."""
    plant = build_plant(ROBOT)
    plant.reset(HOME)
    with pytest.raises(EndStopError, match=r"q\d hit its end stop"):
        for _ in range(20000):
            plant.step(np.zeros(4), 1e-4)


def test_payload_robot_carries_the_payload_in_its_plant() -> None:
    """veloce_payload_1kg's plant holds 1 kg more: G then needs the m_load term to hold it."""
    robot = load_robot("veloce_payload_1kg")
    plant = build_plant(robot)
    Q, V = chain_state(robot, plant.chain.model, LAYOUT, HOME, np.zeros(4))
    phi = ROBOT.paper_parameters.vector()
    phi[5] = 1.0
    q = ROBOT.ik(HOME)
    assert_allclose(plant.chain.acceleration(Q, V, arm_torque(LAYOUT, ROBOT.gravity(q, phi=phi),
                                                               16)), 0.0, atol=1e-7)
    assert np.abs(plant.chain.acceleration(Q, V, arm_torque(LAYOUT, ROBOT.gravity(q), 16))
                  ).max() > 1.0


def test_short_closed_loop_run_keeps_the_gap_and_the_torque_limit() -> None:
    """0.1 s of the AFFPD experiment: closure gap < 1e-9 m, applied torque <= 127 N*m."""
    experiment = load_experiment("veloce_p2p_affpd").with_overrides(duration_s=0.1)
    run = build_run(experiment)
    record = simulate(experiment, run)
    assert record.status["level"] == "OK"
    assert np.max(record.loop_gap_m) < 1e-9
    assert np.max(np.abs(record.effort)) <= 127.0
    assert np.max(np.abs(record.truth_X - record.reference_X)[:, :3]) < 1e-4


def test_pick_and_place_cycle_respects_the_motor_speed() -> None:
    """The 12-move reference stays below the 550 rpm motor speed at every 1 ms sample."""
    experiment = load_experiment("veloce_p2p_pd")
    run = build_run(dataclasses.replace(experiment, duration_s=1e-3))
    peak = max(np.max(np.abs(run.trajectory.sample(t).velocity))
               for t in np.arange(0.0, run.trajectory.duration_s, 1e-3))
    assert 1.0 < peak < ROBOT.plant_section["ratings"]["speed"]["value"]


# -- configuration -------------------------------------------------------------------------------

def test_parameter_without_source_is_rejected() -> None:
    """A robot parameter missing its source is refused, naming the field."""
    data = robot_yaml("veloce")
    del data["parameters"]["forearm_mass"]["source"]
    with pytest.raises(ConfigError, match=r"parameters\.forearm_mass\.source"):
        robot_from_dict(data)


def test_inverted_end_stops_are_rejected() -> None:
    """q_min above q_max is refused naming q_min."""
    data = robot_yaml("veloce")
    data["parameters"]["q_min"]["value"] = 2.0
    with pytest.raises(ConfigError, match=r"parameters\.q_min: must be below q_max"):
        robot_from_dict(data)


def test_negative_payload_is_rejected() -> None:
    """A negative payload mass in the YAML is refused naming the field."""
    data = robot_yaml("veloce")
    data["payload"]["mass"]["value"] = -0.5
    with pytest.raises(ConfigError, match=r"payload\.mass: must be >= 0"):
        robot_from_dict(data)
