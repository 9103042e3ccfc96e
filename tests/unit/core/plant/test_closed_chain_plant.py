"""The one plant: force/torque sensors, external wrenches, ratings, friction and compliant
transmissions, each against a hand calculation."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pkm_ros.core.errors import ConfigError, RatingError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.plant.actuators import actuator_groups
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.plant.closed_chain import IntegratorConfig
from pkm_ros.core.plant.closed_chain_plant import ClosedChainPlant, PlantParts
from pkm_ros.core.plant.sensors import Encoder
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.base import Robot

G = 9.81  # [m/s^2] Pinocchio's default gravity
PLANAR = load_robot("planar2dof")
START = PLANAR.fk(np.array([0.0795, 0.1395]))  # mid-stroke


def entry(value: object, unit: str) -> dict[str, object]:
    """A {value, unit, source} entry."""
    return {"value": value, "unit": unit, "source": "test"}


def with_plant(robot_name: str, **section: object) -> Robot:
    """The robot with extra parts in its plant section."""
    robot = load_robot(robot_name)
    robot.plant_section = {**copy.deepcopy(robot.plant_section), **section}
    return robot


def lift_with_payload(body_kg: float, payload_kg: float) -> ClosedChainPlant:
    """A vertical slider (actuated) carrying a payload on a revolute joint, with a force
    sensor in that joint."""
    model = pin.Model()
    lift = model.addJoint(0, pin.JointModelPZ(), pin.SE3.Identity(), "lift")
    model.appendBodyToJoint(lift, pin.Inertia.FromSphere(body_kg, 0.05), pin.SE3.Identity())
    holder = model.addJoint(lift, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([0, 0, 0.1])),
                            "holder")
    model.appendBodyToJoint(holder, pin.Inertia.FromSphere(payload_kg, 0.02),
                            pin.SE3(np.eye(3), np.array([0.03, 0.0, 0.05])))
    mechanism = Mechanism(
        model=model, constraints=[], actuator_names=("lift",), actuated_joints=("lift",),
        actuator_units=("m",), actuator_ratio=np.ones(1), joint_home=np.zeros(1),
        joint_lower=np.array([-1.0]), joint_upper=np.array([1.0]), task_names=("z",),
        state_from_task=lambda X, X_dot: (np.array([X[0], 0.0]), np.array([X_dot[0], 0.0])),
        task_from_state=lambda q, v: (q[:1].copy(), v[:1].copy()),
        check_pose=lambda X: None)
    groups = actuator_groups({"type": "force_source", "effort_limit": entry(100.0, "N")}, "a",
                             mechanism)
    parts = PlantParts(actuators=groups, encoder=Encoder(np.array([1e-6])),
                       force_sensors=[("load", "holder")])
    return ClosedChainPlant(mechanism, parts, IntegratorConfig())


def test_static_payload_reads_its_weight() -> None:
    """Held still, a sensor under a payload of mass m reads fz = m g and the payload's moment
    about the joint, mx = my = 0 along the vertical and my = -m g x_c."""
    plant = lift_with_payload(2.0, 0.5)
    plant.reset(np.zeros(1))
    plant.step(np.array([2.5 * G]), 1e-3)
    assert_allclose(plant.truth().task_velocity, [0.0], atol=1e-12)
    reading = plant.measure().wrench
    assert_allclose(reading[:3], [0.0, 0.0, 0.5 * G], atol=1e-9)
    assert_allclose(reading[3:], [0.0, -0.5 * G * 0.03, 0.0], atol=1e-9)
    assert_allclose(plant.truth().sensor_wrench, reading, rtol=0)


def test_sensor_in_a_closed_chain_carries_the_joint_torques() -> None:
    """In VELOCE, the wrench across a joint has on its axis the joint's own effort less what
    its armature takes, tau - J_a q_ddot: the motor torque minus the rotor's share on an arm
    joint (y axis), minus the screw's inertia on the unactuated screw joint (z axis). The
    loop-closure forces must enter with the right sign for both to hold."""
    robot = with_plant("veloce")
    robot.plant_section["sensors"] = {**robot.plant_section["sensors"], "force_torque": [
        {"name": "arm", "joint": "q2"}, {"name": "screw", "joint": "plate_separation"}]}
    plant = build_plant(robot)
    plant.reset(robot.home_pose)
    torque = robot.gravity(robot.ik(robot.home_pose)) + np.array([3.0, -2.0, 1.0, 0.5])
    plant.step(torque, 1e-4)
    arm, screw = plant.measure().wrench.reshape(2, 6)
    model, chain = plant.chain.model, plant.chain
    index = {name: model.joints[model.getJointId(name)].idx_v
             for name in ("q1", "q2", "q3", "q4", "plate_separation")}
    tau = np.zeros(model.nv)
    tau[[index[f"q{i}"] for i in range(1, 5)]] = torque
    a = chain.acceleration(chain.q, chain.v, tau)
    armature = model.armature
    assert_allclose(arm[4], torque[1] - armature[index["q2"]] * a[index["q2"]], rtol=1e-6)
    screw_axis = -armature[index["plate_separation"]] * a[index["plate_separation"]]
    assert_allclose(screw[2], screw_axis, rtol=1e-6)
    assert abs(screw_axis) > 0.1  # the check is not of a zero


def test_unknown_sensor_joint_is_refused() -> None:
    """A force sensor on a joint the model does not have is a one-line ConfigError."""
    robot = with_plant("planar2dof")
    robot.plant_section["sensors"] = {**robot.plant_section["sensors"],
                                      "force_torque": [{"name": "s", "joint": "wrist"}]}
    with pytest.raises(ConfigError, match="no joint 'wrist'"):
        build_plant(robot)


def planar_force(frame: str = "platform") -> dict[str, object]:
    """A constant world-frame force of (0.6, -0.4) N on the planar platform."""
    return {"wrenches": [{"frame": frame, "axes": "world", "type": "constant",
                          "wrench": entry([0.6, -0.4, 0.0, 0.0, 0.0, 0.0], "N, N*m")}]}


def test_external_wrench_is_balanced_by_the_virtual_work_command() -> None:
    """A world force f on the platform enters as J^T f: the actuator forces -J_m^-T f hold
    the stage still, and without them it moves; the truth records the wrench."""
    robot = with_plant("planar2dof", environment=planar_force())
    force = np.array([0.6, -0.4])
    balance = -np.linalg.solve(PLANAR.inverse_jacobian(START).T, force)
    plant = build_plant(robot)
    plant.reset(START)
    for _ in range(100):
        plant.step(balance, 5e-4)
    assert_allclose(plant.truth().task_position, START, atol=1e-9)
    assert_allclose(plant.truth().environment_wrench, [0.6, -0.4, 0, 0, 0, 0], rtol=0)
    plant.reset(START)
    for _ in range(100):
        plant.step(np.zeros(2), 5e-4)
    moved = plant.truth().task_position - START
    assert np.linalg.norm(moved) > 1e-4 and moved @ force > 0.0


def test_wrench_on_a_missing_frame_is_refused() -> None:
    """An external wrench on a frame the model lacks names the frame and the known ones."""
    with pytest.raises(ConfigError, match=r"no frame 'tool'.*platform"):
        build_plant(with_plant("planar2dof", environment=planar_force("tool")))


def stewart_ratings(policy: str) -> object:
    """The Stewart platform with a 100 rad/s speed rating under ``policy``."""
    return with_plant("stewart", ratings={"policy": policy,
                                          "speed": entry(100.0, "rad/s")})


def test_warn_policy_reports_once_and_counts() -> None:
    """Under warn, the first step over the rating gives one event; the summary counts steps
    and the peak ratio."""
    plant = build_plant(stewart_ratings("warn"))
    plant.reset(np.zeros(6))
    events = []
    for _ in range(300):
        plant.step(np.full(6, 10.0), 1e-4)
        events += plant.pop_events()
    assert len(events) == 1 and "speed rating exceeded" in events[0]
    summary = plant.summary()
    assert int(summary["rating_speed_steps_over"]) > 0
    peak = np.max(np.abs(plant.truth().actuator_velocity)) / 100.0
    assert float(summary["rating_speed_peak_ratio"]) >= peak * (1 - 1e-9)


def test_stop_policy_raises_a_rating_error() -> None:
    """Under stop, exceeding the rating raises RatingError naming the actuator."""
    plant = build_plant(stewart_ratings("stop"))
    plant.reset(np.zeros(6))
    with pytest.raises(RatingError, match=r"actuator 'motor\d' at .* rating 100 rad/s"):
        for _ in range(300):
            plant.step(np.full(6, 10.0), 1e-4)


def planar_friction(static_n: float) -> dict[str, object]:
    """LuGre friction on both sliders: Fc = 1 N, Fs = ``static_n``."""
    return {"coulomb": entry(1.0, "N"), "static": entry(static_n, "N"),
            "stribeck_velocity": entry(1e-3, "m/s"), "viscous": entry(0.5, "N*s/m"),
            "bristle_stiffness": entry(1e5, "N/m"), "bristle_damping": entry(300.0, "N*s/m")}


def test_stiction_holds_a_small_load_and_breaks_away_from_a_large_one() -> None:
    """With Fc = 1 N, Fs = 2 N, a 0.5 N push (a small load) moves the slider only by the
    bristle deflection and stays (no drift between 0.1 and 0.2 s, once the bristle mode has
    decayed); a 3 N push slides it by millimetres."""
    plant = build_plant(with_plant("planar2dof", friction=planar_friction(2.0)))
    plant.reset(START)
    positions = []
    for _ in range(400):
        plant.step(np.array([0.5, 0.0]), 5e-4)
        positions.append(plant.truth().actuator_position[0])
    start = PLANAR.ik(START)[0]
    assert abs(positions[-1] - start) < 2 * 2.0 / 1e5
    assert abs(positions[-1] - positions[199]) < 1e-9
    plant.reset(START)
    for _ in range(100):
        plant.step(np.array([3.0, 0.0]), 5e-4)
    assert plant.truth().actuator_position[0] - start > 1e-3


def test_stiff_bristles_are_refused_at_the_substep() -> None:
    """Bristles whose spring mode sqrt(sigma0 / J) h exceeds 2 are a ConfigError at reset."""
    friction = {**planar_friction(2.0), "bristle_stiffness": entry(1e9, "N/m")}
    plant = build_plant(with_plant("planar2dof", friction=friction))
    with pytest.raises(ConfigError, match="bristles"):
        plant.reset(START)


def veloce_transmission(stiffness: float, damping: float) -> dict[str, object]:
    """A compliant drive on each VELOCE arm, without backlash."""
    return {"motor_inertia": entry(0.015, "kg*m^2"), "stiffness": entry(stiffness, "N*m/rad"),
            "damping": entry(damping, "N*m*s/rad")}


def test_compliant_transmission_deflects_by_load_over_stiffness() -> None:
    """Holding the gravity torque tau_g, each drive settles at a deflection tau_g / k; the
    encoder on the motor side reads it, the truth reports the joint."""
    robot = with_plant("veloce", transmission=veloce_transmission(2e4, 40.0))
    plant = build_plant(robot)
    plant.reset(robot.home_pose)
    torque = robot.gravity(robot.ik(robot.home_pose))
    for _ in range(3000):
        plant.step(torque, 1e-4)
    deflection = plant._motor_q - plant.truth().actuator_position
    assert_allclose(deflection, torque / 2e4, rtol=1e-3)
    assert_allclose(plant.measure().position, plant._motor_q,
                    atol=plant.parts.encoder.resolution[0])


def test_undamped_stiff_transmission_is_refused() -> None:
    """A stiff undamped drive (mode on the imaginary axis, |R| > 1 for RK2) is refused."""
    robot = with_plant("veloce", transmission=veloce_transmission(1e8, 0.0))
    with pytest.raises(ConfigError, match="two-mass mode"):
        build_plant(robot).reset(robot.home_pose)


def test_unknown_plant_key_is_refused() -> None:
    """A misspelt part name is an error naming it, not a silently missing part."""
    with pytest.raises(ConfigError, match="unknown key 'fricton'"):
        build_plant(with_plant("planar2dof", fricton={}))


def h4_workpiece_plant(**contact_changes: object) -> tuple[Robot, ClosedChainPlant, np.ndarray]:
    """H-4 with its workpiece sphere and wrist sensor, the contact entry changed as given,
    and the start pose of h4_ellipse_impedance."""
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.core.trajectories import build_trajectory

    robot = load_robot("h4_workpiece")
    robot.plant_section = copy.deepcopy(robot.plant_section)
    contact = robot.plant_section["environment"]["contacts"][0]
    contact.update(contact_changes)
    experiment = load_experiment("h4_ellipse_impedance")
    start = build_trajectory(experiment.trajectory, robot).start_pose()
    return robot, build_plant(robot), start


def test_a_start_pose_inside_the_obstacle_is_refused() -> None:
    """A sphere so large that the start pose's tool tip is already inside it is refused at
    reset, naming the contact's centre."""
    _, plant, start = h4_workpiece_plant(radius=entry(0.5, "m"))
    with pytest.raises(ConfigError, match=r"contacts\[0\]\.centre: the start pose's tool tip"):
        plant.reset(start)


def test_the_tared_wrist_sensor_reads_no_load_out_of_contact() -> None:
    """Out of contact, at rest and held by the gravity torques, the tared wrist sensor reads
    zero within its noise and quantisation (its weight removed), while the exact wrench
    across the table joint carries the table's and the workpiece's weight."""
    _, plant, start = h4_workpiece_plant()
    plant.reset(start)
    reading = plant.measure().wrench
    exact = plant.truth().sensor_wrench
    assert np.max(np.abs(reading[:3])) < 1.5   # 0.2 N rms noise, 0.05 N steps
    assert np.linalg.norm(exact[:3]) > 5.0      # a few kg of table and workpiece


def test_the_sensors_sample_once_per_state() -> None:
    """Asking for the measurement twice gives the same noisy reading, and the next step draws
    new noise: how often a node asks cannot change a run."""
    _, plant, start = h4_workpiece_plant()
    plant.reset(start)
    first = plant.measure().wrench.copy()
    assert_array_equal(plant.measure().wrench, first)
    plant.step(np.zeros(plant.n_actuators), 1e-3)
    assert not np.array_equal(plant.measure().wrench, first)
