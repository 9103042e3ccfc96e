"""Pinocchio closed chain of the seed 000 Stewart platform and its plant."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from support import robot_yaml

from pkm_ros.core.errors import EndStopError, WorkspaceError
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.plant.closed_chain import ClosedChain, IntegratorConfig
from pkm_ros.core.robots import load_robot, robot_from_dict
from pkm_ros.core.robots.stewart_chain import StewartModel, platform_pose

ROBOT = load_robot("stewart")
RNG = np.random.default_rng(7)


def random_state() -> tuple[np.ndarray, np.ndarray]:
    """A pose inside the box and a platform twist (world frame) of eq-51 size and more."""
    X = RNG.uniform(-1.0, 1.0, 6) * ROBOT.workspace_limits
    twist = RNG.normal(size=6) * np.array([0.05, 0.05, 0.05, 0.5, 0.5, 0.5])
    return X, twist


def platform_acceleration(Q: np.ndarray, V: np.ndarray, a: np.ndarray) -> np.ndarray:
    """World (p_ddot, alpha) from the free flyer's local velocity and acceleration."""
    R = platform_pose(Q, ROBOT.params.height_m)[1]
    return np.concatenate([R @ (a[:3] + np.cross(V[3:6], V[:3])), R @ a[3:6]])


@pytest.mark.parametrize("motor_inertia", [True, False])
def test_pinocchio_dynamics_match_the_virtual_power_model(motor_inertia: bool) -> None:
    """Forces F -> Pinocchio constrained acceleration -> Newton-Euler/virtual power -> F.

    Both models share every assumption (leg split, COMs, U-P-S joints, gravity), so they must
    agree to round-off, with and without the 470 kg reflected rotor mass on the legs.
    """
    structure = StewartModel(ROBOT, include_motor_inertia=motor_inertia)
    chain = ClosedChain(structure.model, structure.constraints,
                        IntegratorConfig(baumgarte_kp=0.0, baumgarte_kd=0.0))
    for _ in range(5):
        X, twist = random_state()
        forces = RNG.normal(size=6) * 30.0 + 5.0
        Q, V = structure.state(X, twist)
        tau = np.zeros(structure.model.nv)
        tau[structure.leg_v] = forces
        a = chain.acceleration(Q, V, tau)
        twist_dot = platform_acceleration(Q, V, a)
        recovered = ROBOT.platform_inverse_dynamics(X, twist, twist_dot,
                                                    include_motor_inertia=motor_inertia)
        assert_allclose(recovered, forces, rtol=1e-10, atol=1e-9 * np.max(np.abs(forces)))


def test_static_leg_forces_hold_the_platform_still() -> None:
    """The model's static forces at rest give zero acceleration in the Pinocchio plant."""
    plant = build_plant(ROBOT)
    X = np.array([0.01, -0.005, 0.008, 0.05, -0.03, 0.1])
    plant.reset(X)
    forces = ROBOT.platform_inverse_dynamics(X, np.zeros(6), np.zeros(6))
    tau = np.zeros(24)
    tau[StewartModel(ROBOT).leg_v] = forces
    # atol 1e-7 g: the proximal regularisation (mu = 1e-8) of the constraint solver
    assert_allclose(plant.chain.acceleration(plant.chain.q, plant.chain.v, tau), np.zeros(24),
                    atol=1e-6)
    assert np.all(forces > 0.0)  # every leg carries part of the weight


def test_tree_state_satisfies_the_loop_closures() -> None:
    """The tree state built from (X, twist) closes every loop in position and velocity."""
    structure = StewartModel(ROBOT)
    model, data = structure.model, structure.model.createData()
    X, twist = random_state()
    Q, V = structure.state(X, twist)
    pin.forwardKinematics(model, data, Q, V)
    for c in structure.constraints:
        tip = data.oMi[c.joint1_id] * c.joint1_placement
        anchor = data.oMi[c.joint2_id] * c.joint2_placement
        assert_allclose(tip.translation, anchor.translation, atol=1e-14)
        leg_velocity = data.oMi[c.joint1_id].act(data.v[c.joint1_id])
        platform_velocity = data.oMi[c.joint2_id].act(data.v[c.joint2_id])
        point = tip.translation
        assert_allclose(leg_velocity.linear + np.cross(leg_velocity.angular, point),
                        platform_velocity.linear + np.cross(platform_velocity.angular, point),
                        atol=1e-14)


def test_armature_is_the_reflected_rotor_and_screw_inertia() -> None:
    """model.armature holds k^2 J + (2 pi/Lbs)^2 J_screw on the six prismatic joints only."""
    structure = StewartModel(ROBOT)
    armature = np.asarray(structure.model.armature)
    assert_allclose(armature[structure.leg_v], 470.58273784394055, rtol=1e-12)
    assert np.count_nonzero(armature) == 6


def test_reset_truth_and_measurement() -> None:
    """After reset the truth pose is X0 at rest, the encoders read IK(X0) to one count."""
    plant = build_plant(ROBOT)
    X0 = np.array([0.015, 0.0, -0.01, 0.0, 0.08, -0.2])
    plant.reset(X0)
    truth = plant.truth()
    assert_allclose(truth.task_position, X0, atol=1e-15)
    assert_allclose(truth.task_velocity, np.zeros(6), atol=0)
    assert truth.loop_closure_gap_m < 1e-15
    measurement = plant.measure()
    count = 2 * math.pi / 4096
    assert_allclose(measurement.position, ROBOT.ik(X0), atol=0.5 * count)
    assert_allclose(np.round(measurement.position / count), measurement.position / count,
                    atol=1e-9)
    assert_allclose(measurement.current, np.zeros(6), atol=0)
    assert measurement.velocity is None


def test_reported_rates_and_currents_of_the_truth() -> None:
    """Truth gives motor angles and rates k (l - l_home), k l_dot and the six motor currents."""
    plant = build_plant(ROBOT)
    plant.reset(np.zeros(6))
    for _ in range(20):
        plant.step(np.full(6, 2.0), 1e-4)
    truth = plant.truth()
    assert_allclose(truth.actuator_position, ROBOT.ik(truth.task_position), atol=1e-9)
    assert_allclose(truth.motor_current, plant.measure().current, rtol=0)
    assert truth.internal_force.shape == (18,) and np.all(truth.motor_current > 0.0)


def test_truth_velocity_is_the_euler_rate_of_the_pose() -> None:
    """truth().task_velocity equals the finite difference of truth().task_position."""
    plant = build_plant(ROBOT)
    X, twist = random_state()
    structure = StewartModel(ROBOT)
    Q, V = structure.state(X, twist)
    plant.chain.set_state(Q, V)
    X_dot = plant.truth().task_velocity
    h = 1e-7
    ahead = pin.integrate(structure.model, Q, h * V)
    behind = pin.integrate(structure.model, Q, -h * V)
    numeric = (platform_pose(ahead, ROBOT.params.height_m)[0]
               - platform_pose(behind, ROBOT.params.height_m)[0]) / (2 * h)
    assert_allclose(X_dot, numeric, rtol=1e-6, atol=1e-9)


def test_reset_outside_the_workspace_is_refused() -> None:
    """A start pose past the yaw limit raises WorkspaceError."""
    with pytest.raises(WorkspaceError, match="yaw"):
        build_plant(ROBOT).reset(np.array([0, 0, 0, 0, 0, 0.4]))


def test_zero_voltage_lets_the_platform_sink_under_back_emf_braking() -> None:
    """With 0 V the platform sinks, and the shorted windings generate a braking current."""
    plant = build_plant(ROBOT)
    plant.reset(np.zeros(6))
    for _ in range(300):
        plant.step(np.zeros(6), 1e-4)
    truth = plant.truth()
    assert truth.task_position[2] < 0.0
    # sinking legs: back-emf < 0, so i = -e/R > 0 pushes the legs out against the motion
    assert np.all(plant.measure().current > 0.0)
    assert truth.loop_closure_gap_m < 1e-9


def test_leg_past_its_stroke_raises_end_stop() -> None:
    """With a 10 mm stroke, 48 V on every motor drives the legs into their end stops."""
    data = robot_yaml("stewart")
    data["parameters"]["half_stroke"]["value"] = 0.01
    plant = build_plant(robot_from_dict(data, "stewart"))
    plant.reset(np.zeros(6))
    with pytest.raises(EndStopError, match="end stop"):
        for _ in range(5000):
            plant.step(np.full(6, 48.0), 1e-4)
