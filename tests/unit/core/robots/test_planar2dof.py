"""Kinematics, paper model and Pinocchio plant of the seed 001 planar stage."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from support import robot_yaml

from pkm_ros.core.errors import ConfigError, EndStopError, WorkspaceError
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot, robot_from_dict

ROBOT = load_robot("planar2dof")
START = np.array([0.1095, 0.073246])  # [m] seed 001 section V
END = np.array([0.117, 0.074372])


def grid() -> list[np.ndarray]:
    """Actuator positions covering both strokes (assemblable pairs only)."""
    return [np.array([d1, d3]) for d1 in np.linspace(0.060, 0.099, 9)
            for d3 in np.linspace(0.120, 0.159, 9) if d3 - d1 < 0.139]


def test_mid_stroke_actuators_give_the_papers_start_point() -> None:
    """FK of mid-stroke actuators (79.5, 139.5) mm is the seed's start (109.5, 73.246) mm."""
    assert_allclose(ROBOT.fk(np.array([0.0795, 0.1395])), START, atol=1e-6)


def test_end_point_maps_to_the_derived_actuator_positions() -> None:
    """IK of the seed's destination (117, 74.372) mm is (89.5, 144.5) mm to 1e-3 mm."""
    assert_allclose(ROBOT.ik(END), [0.0895, 0.1445], atol=1e-6)


def test_ik_inverts_fk_on_a_grid() -> None:
    """IK(FK(q)) = q over the whole stroke grid."""
    for q in grid():
        assert_allclose(ROBOT.ik(ROBOT.fk(q)), q, atol=1e-12)


def test_inverse_jacobian_matches_finite_differences() -> None:
    """J_m equals the central difference of IK at poses over the grid."""
    h = 1e-7
    for q in grid():
        X = ROBOT.fk(q)
        numeric = np.column_stack([(ROBOT.ik(X + h * e) - ROBOT.ik(X - h * e)) / (2 * h)
                                   for e in np.eye(2)])
        assert_allclose(ROBOT.inverse_jacobian(X), numeric, rtol=1e-6, atol=1e-8)


def test_inverse_jacobian_derivative_matches_finite_differences() -> None:
    """dJ_m/dt along X_dot equals the difference of J_m along that direction."""
    h = 1e-7
    X_dot = np.array([0.3, -0.2])
    for q in grid()[::7]:
        X = ROBOT.fk(q)
        numeric = (ROBOT.inverse_jacobian(X + h * X_dot)
                   - ROBOT.inverse_jacobian(X - h * X_dot)) / (2 * h)
        assert_allclose(ROBOT.inverse_jacobian_dot(X, X_dot), numeric, rtol=1e-5, atol=1e-8)


def _chain_derivatives(q: np.ndarray, q_dot: np.ndarray, q_ddot: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Tree state (Q, V, A) and G = dQ/dq of the planar chain, A by central differences."""
    Q, V = ROBOT.chain_state(q, q_dot)
    h = 1e-5
    V_plus = ROBOT.chain_state(q + h * q_dot + 0.5 * h * h * q_ddot, q_dot + h * q_ddot)[1]
    V_minus = ROBOT.chain_state(q - h * q_dot + 0.5 * h * h * q_ddot, q_dot - h * q_ddot)[1]
    A = (V_plus - V_minus) / (2 * h)
    G = np.column_stack([(ROBOT.chain_state(q + 1e-7 * e, q_dot)[0]
                          - ROBOT.chain_state(q - 1e-7 * e, q_dot)[0]) / 2e-7 for e in np.eye(2)])
    return Q, V, A, G


def test_paper_model_matches_pinocchio_inverse_dynamics() -> None:
    """M_p q_ddot + C_p equals G^T rnea(Q, V, A) of the Pinocchio tree at random states."""
    model, _ = ROBOT.build_pinocchio()
    data = model.createData()
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = np.array([rng.uniform(0.062, 0.097), rng.uniform(0.122, 0.157)])
        if q[1] - q[0] >= 0.135:
            continue
        q_dot, q_ddot = rng.normal(0.0, 0.3, 2), rng.normal(0.0, 10.0, 2)
        Q, V, A, G = _chain_derivatives(q, q_dot, q_ddot)
        pinocchio_force = G.T @ pin.rnea(model, data, Q, V, A)
        assert_allclose(ROBOT.inverse_dynamics(q, q_dot, q_ddot), pinocchio_force,
                        rtol=1e-6, atol=1e-7)


def test_chain_state_satisfies_the_loop_closures() -> None:
    """The analytic passive angles close both loops in the Pinocchio model (gap < 1e-12 m)."""
    plant = build_plant(ROBOT)
    for q in grid()[::5]:
        Q, V = ROBOT.chain_state(q, np.zeros(2))
        plant.chain.set_state(Q, V)
        assert plant.chain.loop_closure_gap() < 1e-12


def test_loop_closure_gap_stays_below_a_nanometre_during_forced_motion() -> None:
    """Under varying motor forces for 0.2 s at 2 kHz the loop-closure gap stays < 1e-9 m."""
    plant = build_plant(ROBOT)
    plant.reset(START)
    worst = 0.0
    for k in range(400):
        plant.step(np.array([4.0 * np.sin(0.05 * k), -3.0 * np.cos(0.03 * k)]), 5e-4)
        worst = max(worst, plant.truth().loop_closure_gap_m)
    assert worst < 1e-9


def test_plant_reports_an_end_stop_instead_of_passing_it() -> None:
    """A constant push drives d1 into its stroke limit and the plant raises EndStopError."""
    plant = build_plant(ROBOT)
    plant.reset(START)
    with pytest.raises(EndStopError, match="d1 hit its end stop"):
        for _ in range(2000):
            plant.step(np.array([20.0, 0.0]), 5e-4)


def test_encoder_quantizes_to_two_tenths_of_a_micrometre() -> None:
    """Encoder readings are whole multiples of 0.2 um."""
    plant = build_plant(ROBOT)
    plant.reset(START)
    plant.step(np.array([1.0, -1.0]), 5e-4)
    counts = plant.measure().position / 2e-7
    assert_allclose(counts, np.round(counts), atol=1e-6)


def test_unreachable_targets_are_refused() -> None:
    """Targets beyond the links' reach or needing a stroke past its limit raise WorkspaceError."""
    with pytest.raises(WorkspaceError, match="unreachable"):
        ROBOT.ik(np.array([0.11, 0.09]))
    with pytest.raises(WorkspaceError, match="outside"):
        ROBOT.check_workspace(np.array([0.09, 0.0735]))



def test_parameter_without_source_is_rejected() -> None:
    """A robot parameter missing its source is refused, naming the field."""
    data = robot_yaml("planar2dof")
    del data["parameters"]["m2"]["source"]
    with pytest.raises(ConfigError, match=r"parameters\.m2\.source"):
        robot_from_dict(data)


def test_parameter_with_wrong_unit_is_rejected() -> None:
    """A length given in mm instead of m is refused, naming the unit."""
    data = robot_yaml("planar2dof")
    data["parameters"]["l"]["unit"] = "mm"
    with pytest.raises(ConfigError, match=r"parameters\.l\.unit: expected 'm'"):
        robot_from_dict(data)


def test_inverted_strokes_are_rejected() -> None:
    """d1_min above d1_max is refused."""
    data = robot_yaml("planar2dof")
    data["parameters"]["d1_min"]["value"] = 0.1
    with pytest.raises(ConfigError, match="d1_min < d1_max"):
        robot_from_dict(data)
