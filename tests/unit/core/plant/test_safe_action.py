"""Tests of the command watchdog and the robots' safe actions (core/plant/safe_action.py)."""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import UnknownKeyError, resolve
from pkm_ros.core.controllers import build_slots
from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.plant.closed_chain_plant import ClosedChainPlant
from pkm_ros.core.plant.safe_action import (
    CommandWatchdog,
    SafeAction,
    SafeActionConfig,
    command_limits,
)
from pkm_ros.core.robots import load_robot, robot_data, robot_from_dict
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.core.types import Measurement

ROBOTS = ("planar2dof", "stewart", "veloce", "arrow", "h4")
VARIANTS = ("veloce_payload_1kg", "veloce_x4_encoder", "arrow_cutting", "h4_workpiece")
# the shipped experiment whose rate, start pose and controller each robot's hold is checked at
EXPERIMENTS = {"planar2dof": "planar_p2p_pid", "stewart": "stewart_sine_cascade",
               "veloce": "veloce_p2p_pd", "arrow": "arrow_pyramid_pidff_pass",
               "h4": "h4_sphere_circle_id"}


@functools.cache
def _experiment(name: str) -> Experiment:
    return load_experiment(name)


def _start_pose(robot: Robot, experiment: Experiment) -> np.ndarray:
    return build_trajectory(experiment.trajectory, robot).start_pose()


def _planar_config(**changes: Any) -> SafeActionConfig:
    """A hold for the planar stage (kp 5e4 N/m, kd 400 N*s/m, no filter) with ``changes``."""
    config = SafeActionConfig("hold_position", "test", 0.005, np.array([5.0e4, 5.0e4]),
                              np.array([400.0, 400.0]), np.zeros(2))
    return dataclasses.replace(config, **changes)


# -- the watchdog ------------------------------------------------------------------------------
def _watchdog() -> CommandWatchdog:
    return CommandWatchdog(0.005, np.array([-40.0, -40.0]), np.array([40.0, 40.0]),
                           ("d1", "d3"), ("N", "N"))


def test_watchdog_passes_fresh_finite_commands_up_to_the_limits() -> None:
    """A fresh command inside or at the limits, as a saturating controller sends, passes."""
    watchdog = _watchdog()
    assert watchdog.check(0.0, np.array([40.0, -40.0]), 0.0) == ""
    assert watchdog.check(0.001, np.array([3.0, -2.0]), 0.005) == ""
    assert not watchdog.tripped and watchdog.reason == "" and watchdog.tripped_at_s is None


@pytest.mark.parametrize(("command", "age_s", "expected"), [
    ([np.nan, 0.0], 0.0, "t = 0.250000 s: non-finite command d1 = nan"),
    ([0.0, np.inf], 0.0, "t = 0.250000 s: non-finite command d3 = inf"),
    ([0.0, -np.inf], 0.0, "t = 0.250000 s: non-finite command d3 = -inf"),
    ([40.5, 0.0], 0.0, "t = 0.250000 s: command d1 = 40.5 N out of range [-40, 40] N"),
    ([0.0, -41.0], 0.0, "t = 0.250000 s: command d3 = -41 N out of range [-40, 40] N"),
    ([0.0, 0.0], 0.0055, "t = 0.250000 s: stale command: no fresh command for 0.0055 s "
                         "(timeout 0.005 s)"),
    ([0.0, 0.0], np.nan, "t = 0.250000 s: stale command: no fresh command for nan s "
                         "(timeout 0.005 s)"),
    ([0.0, 0.0, 0.0], 0.0, "t = 0.250000 s: command has shape (3,), expected (2,)"),
])
def test_watchdog_trip_reasons(command: list[float], age_s: float, expected: str) -> None:
    """Each bad command trips with its own reason, naming the actuator, value and range."""
    watchdog = _watchdog()
    assert watchdog.check(0.25, np.array(command), age_s) == expected
    assert watchdog.tripped and watchdog.reason == expected and watchdog.tripped_at_s == 0.25


def test_watchdog_non_finite_is_reported_before_range_and_staleness() -> None:
    """A NaN command that is also stale trips as non-finite (the first problem checked)."""
    watchdog = _watchdog()
    assert "non-finite command d1" in watchdog.check(1.0, np.array([np.nan, 99.0]), 1.0)


def test_watchdog_latches_its_first_trip_until_reset() -> None:
    """Once tripped, good commands keep the first reason and time; reset untrips it."""
    watchdog = _watchdog()
    assert watchdog.check(0.0, np.zeros(2), 0.0) == ""
    first = watchdog.check(0.1, np.zeros(2), 0.006)
    assert first.startswith("t = 0.100000 s: stale command")
    assert watchdog.check(0.2, np.zeros(2), 0.0) == first
    assert watchdog.check(0.3, np.array([np.nan, 0.0]), 0.0) == first
    assert watchdog.tripped_at_s == 0.1
    watchdog.reset()
    assert not watchdog.tripped and watchdog.check(0.4, np.zeros(2), 0.0) == ""


@pytest.mark.parametrize("timeout_s", [0.0, -1.0e-3, math.nan, math.inf])
def test_watchdog_refuses_a_timeout_that_is_not_positive_and_finite(timeout_s: float) -> None:
    """A timeout <= 0, NaN or inf is refused when the watchdog is built."""
    with pytest.raises(ConfigError, match="timeout must be finite and > 0"):
        CommandWatchdog(timeout_s, np.array([-1.0]), np.array([1.0]))


@pytest.mark.parametrize(("lower", "upper"), [([1.0], [-1.0]), ([-1.0, 2.0], [1.0, 2.0]),
                                              ([np.nan], [1.0])])
def test_watchdog_refuses_inverted_empty_or_nan_limits(lower: list[float],
                                                        upper: list[float]) -> None:
    """Limits must satisfy lower < upper on every actuator (NaN fails the comparison)."""
    with pytest.raises(ConfigError, match="need lower < upper"):
        CommandWatchdog(0.01, np.array(lower), np.array(upper))


def test_watchdog_refuses_limits_names_or_units_of_other_lengths() -> None:
    """Lower, upper, names and units must describe the same actuators."""
    with pytest.raises(ConfigError, match="differ in shape"):
        CommandWatchdog(0.01, np.array([-1.0, -1.0]), np.array([1.0]))
    with pytest.raises(ConfigError, match="2 limits but 1 names"):
        CommandWatchdog(0.01, np.array([-1.0, -1.0]), np.array([1.0, 1.0]), ("a",))


@pytest.mark.parametrize(("name", "upper", "unit", "timeout_s"), [
    ("planar2dof", [40.0] * 2, "N", 0.005),
    ("stewart", [48.0] * 6, "V", 0.001),
    ("veloce", [127.0] * 4, "N*m", 0.001),
    ("arrow", [2500.0] * 6 + [127.0] * 2, "N", 0.002),
    ("h4", [30.0] * 5, "N*m", 0.010),
])
def test_watchdog_for_robot_takes_the_actuators_limits_and_the_yaml_timeout(
        name: str, upper: list[float], unit: str, timeout_s: float) -> None:
    """The range is the actuators' effort limits or the DC drive's supply, the timeout the
    robot YAML's."""
    robot = load_robot(name)
    watchdog = CommandWatchdog.for_robot(robot)
    assert_allclose(watchdog.upper, upper, rtol=0.0, atol=0.0)
    assert_allclose(watchdog.lower, -np.array(upper), rtol=0.0, atol=0.0)
    assert watchdog.timeout_s == timeout_s
    command = np.zeros(robot.n_actuators)
    command[0] = 1.5 * upper[0]
    assert f"{robot.actuator_names[0]} = {1.5 * upper[0]:.6g} {unit} out of range" in \
        watchdog.check(0.0, command, 0.0)


# -- the configuration -------------------------------------------------------------------------
@pytest.mark.parametrize(("name", "kind", "gravity"), [
    ("planar2dof", "hold_position", False), ("stewart", "zero_command", False),
    ("veloce", "hold_position", True), ("arrow", "hold_position", True),
    ("h4", "hold_position", True), ("veloce_payload_1kg", "hold_position", True),
    ("veloce_x4_encoder", "hold_position", True), ("arrow_cutting", "hold_position", True),
    ("h4_workpiece", "hold_position", True)])
def test_every_robot_yaml_states_a_safe_action(name: str, kind: str, gravity: bool) -> None:
    """The five robots state a safe action and the variants inherit it through ``extends``."""
    config = load_robot(name).safe_action
    assert config is not None and config.kind == kind
    assert config.gravity_compensation is gravity and config.reason.strip()
    if kind == "hold_position":
        assert np.all(config.kp > 0.0) and np.all(config.kd > 0.0)


def test_arrow_gains_are_read_per_unit_group() -> None:
    """ARROW's sliders [N/m] and turntable motors [N*m/rad] get their own gains and filter."""
    config = load_robot("arrow").safe_action
    assert config is not None
    assert_allclose(config.kp, [3.45e6] * 6 + [600.0] * 2, rtol=0.0, atol=0.0)
    assert_allclose(config.kd, [2.2e4] * 6 + [38.0] * 2, rtol=0.0, atol=0.0)
    assert_allclose(config.velocity_filter_tau_s, [0.0] * 6 + [0.002] * 2, rtol=0.0, atol=0.0)


def _with_safe_action(name: str, change: dict[str, object]) -> dict[str, object]:
    data = copy.deepcopy(robot_data(resolve("robots", name)))
    data["safe_action"].update(change)
    return data


@pytest.mark.parametrize(("name", "change", "message"), [
    ("veloce", {"kpp": 1.0}, "unknown key 'kpp'"),
    ("veloce", {"kind": "freeze"}, "kind: expected one of hold_position, zero_command"),
    ("veloce", {"reason": " "}, "reason: say why"),
    ("veloce", {"watchdog_timeout": {"value": 0.0, "unit": "s", "source": "x"}},
     "watchdog_timeout.value: must be > 0"),
    ("veloce", {"watchdog_timeout": {"value": 1.0, "unit": "ms", "source": "x"}},
     "watchdog_timeout.unit: expected 's'"),
    ("veloce", {"gains": {"kp": {"value": 10.0, "unit": "N/m", "source": "x"},
                          "kd": {"value": 1.0, "unit": "N*m*s/rad", "source": "x"}}},
     "gains.kp.unit: expected 'N\\*m/rad'"),
    ("veloce", {"gains": {"kp": {"value": 0.0, "unit": "N*m/rad", "source": "x"},
                          "kd": {"value": 1.0, "unit": "N*m*s/rad", "source": "x"}}},
     "needs kp > 0"),
    ("veloce", {"gains": None}, "expected a mapping or a non-empty list of groups"),
    ("veloce", {"gravity_compensation": "yes"}, "expected true or false"),
    ("planar2dof", {"gravity_compensation": True}, "planar2dof's model has no gravity term"),
    ("stewart", {"kind": "hold_position"}, "needs an effort command, stewart is commanded "
                                            "in voltage"),
    ("stewart", {"gravity_compensation": False}, "gravity_compensation: zero_command takes"),
    ("arrow", {"gains": {"kp": {"value": 1.0, "unit": "N/m", "source": "x"},
                         "kd": {"value": 1.0, "unit": "N*s/m", "source": "x"}}},
     "one gains group per unit"),
])
def test_malformed_safe_action_sections_are_refused(name: str, change: dict[str, object],
                                                    message: str) -> None:
    """Unknown keys, wrong units, useless gains and impossible combinations are refused."""
    with pytest.raises(ConfigError, match=message):
        robot_from_dict(_with_safe_action(name, change), name)


def test_unknown_safe_action_key_suggests_the_known_one() -> None:
    """A misspelt key is refused with the closest known key."""
    with pytest.raises(UnknownKeyError, match="did you mean 'watchdog_timeout'"):
        robot_from_dict(_with_safe_action("h4", {"watchdog_timout": 1.0}), "h4")


def test_config_refuses_gains_on_zero_command_and_inconsistent_arrays() -> None:
    """A config built in code is checked like one read from YAML."""
    with pytest.raises(ConfigError, match="zero_command takes no gains"):
        _planar_config(kind="zero_command")
    with pytest.raises(ConfigError, match="kd: expected 2 finite values >= 0"):
        _planar_config(kd=np.array([400.0, np.nan]))
    with pytest.raises(ConfigError, match="watchdog_timeout: must be finite and > 0"):
        _planar_config(watchdog_timeout_s=-1.0)


def test_a_robot_without_a_safe_action_section_still_loads() -> None:
    """The section is optional for the loader; building a safe action then says it is missing."""
    data = copy.deepcopy(robot_data(resolve("robots", "planar2dof")))
    del data["safe_action"]
    robot = robot_from_dict(data, "planar2dof")
    assert robot.safe_action is None
    with pytest.raises(ConfigError, match="no safe_action section"):
        SafeAction(robot)


# -- the laws ----------------------------------------------------------------------------------
def test_hold_pd_law_against_a_hand_calculation() -> None:
    """u = Kp (q_h - q) - Kd (q_k - q_k-1) / dt on the planar stage (no gravity), by hand."""
    robot = load_robot("planar2dof")
    action = SafeAction(robot, _planar_config())
    q_h = np.array([0.0795, 0.1395])
    action.reset(0.100, Measurement(position=q_h.copy()))
    # at the trip sample there is no velocity yet: only the (zero) position error
    assert_allclose(action.command(0.100, Measurement(position=q_h.copy())), [0.0, 0.0],
                    rtol=0.0, atol=0.0)
    # d1 moved +10 um, d3 -2 um in 0.5 ms: v = (0.02, -0.004) m/s
    # d1: 5e4 * (-1e-5) - 400 * 0.02 = -0.5 - 8.0 = -8.5 N; d3: 0.1 + 1.6 = 1.7 N
    q1 = q_h + np.array([1.0e-5, -2.0e-6])
    assert_allclose(action.command(0.1005, Measurement(position=q1)), [-8.5, 1.7], rtol=1e-9,
                    atol=1e-12)
    # a repeated sample keeps the velocity estimate
    assert_allclose(action.command(0.1005, Measurement(position=q1)), [-8.5, 1.7], rtol=1e-9,
                    atol=1e-12)
    # 1 mm of error asks 50 N + damping: saturated at the 40 N force limit
    q2 = q_h + np.array([1.0e-3, -1.0e-3])
    assert_allclose(action.command(0.1010, Measurement(position=q2)), [-40.0, 40.0],
                    rtol=0.0, atol=0.0)


def test_hold_uses_the_drives_velocity_when_they_report_one() -> None:
    """With a drive velocity the D term uses it instead of differencing the encoder."""
    action = SafeAction(load_robot("planar2dof"), _planar_config())
    q_h = np.array([0.0795, 0.1395])
    action.reset(0.0, Measurement(position=q_h))
    u = action.command(0.0005, Measurement(position=q_h, velocity=np.array([0.01, -0.02])))
    assert_allclose(u, [-4.0, 8.0], rtol=1e-12, atol=1e-12)


def test_hold_with_gravity_and_velocity_filter_on_one_veloce_actuator() -> None:
    """q1 of VELOCE: u = G1(q_h) + Kp (q_h - q) - Kd v_f, v_f the exact first-order low-pass
    of the backward difference, by hand over two samples."""
    robot = load_robot("veloce")
    action = SafeAction(robot)
    q_h = robot.ik(np.array([0.05, -0.03, -0.68, 0.3]))
    action.reset(1.0, Measurement(position=q_h.copy()))
    gravity = robot.gravity(q_h)
    assert_allclose(action.gravity_feedforward, gravity, rtol=1e-12, atol=1e-12)
    kp, kd, tau, dt = 4000.0, 40.0, 0.001, 1.0e-4
    blend = 1.0 - math.exp(-dt / tau)
    step = np.array([2.0e-6, 0.0, 0.0, 0.0])
    v1 = blend * 2.0e-6 / dt  # v_f from 0 towards the 0.02 rad/s difference
    u1 = action.command(1.0 + dt, Measurement(position=q_h + step))
    assert_allclose(u1[0], gravity[0] - kp * 2.0e-6 - kd * v1, rtol=1e-10, atol=1e-12)
    v2 = v1 + blend * (0.0 - v1)  # the encoder stood still over the second sample
    u2 = action.command(1.0 + 2.0 * dt, Measurement(position=q_h + step))
    assert_allclose(u2[0], gravity[0] - kp * 2.0e-6 - kd * v2, rtol=1e-10, atol=1e-12)
    assert_allclose(u2[1:], gravity[1:], rtol=1e-12, atol=1e-12)


def test_zero_command_is_zero_volts_on_the_stewart() -> None:
    """The Stewart's safe action is 0 V on every motor, whatever the encoders read."""
    robot = load_robot("stewart")
    action = SafeAction(robot)
    action.reset(0.0, Measurement(position=np.full(6, 3.0)))
    assert_allclose(action.command(0.1, Measurement(position=np.full(6, -7.0))), np.zeros(6),
                    rtol=0.0, atol=0.0)


def test_hold_refuses_to_run_before_the_trip_latched_it() -> None:
    """command before reset, or a reset on a non-finite encoder, is an error, not a guess."""
    action = SafeAction(load_robot("planar2dof"))
    with pytest.raises(PkmError, match="must latch the hold first"):
        action.command(0.0, Measurement(position=np.array([0.08, 0.14])))
    with pytest.raises(PkmError, match="non-finite encoder position"):
        action.reset(0.0, Measurement(position=np.array([np.nan, 0.14])))


def test_command_limits_of_mixed_actuator_groups() -> None:
    """ARROW's limits come per actuator group: 2500 N sliders, 127 N*m turntable motors."""
    lower, upper = command_limits(load_robot("arrow"))
    assert_allclose(upper, [2500.0] * 6 + [127.0] * 2, rtol=0.0, atol=0.0)
    assert_allclose(lower, -upper, rtol=0.0, atol=0.0)


# -- gravity compensation against the plant's potential energy -------------------------------
def _potential_j(mechanism: Mechanism, data: pin.Data, X: np.ndarray) -> float:
    """Gravity potential energy of the plant's chain assembled at task pose X [J]."""
    q, _ = mechanism.state_from_task(X, np.zeros_like(X))
    return float(pin.computePotentialEnergy(mechanism.model, data, q))


@pytest.mark.parametrize(("name", "pose"), [
    ("veloce", [0.05, -0.03, -0.68, 0.3]),
    ("h4", [0.0435, 0.0, 0.116, 0.29422684, 0.0]),  # alpha = 0: the workpiece above the axis
])
def test_gravity_feedforward_is_the_gradient_of_the_plants_potential_energy(
        name: str, pose: list[float]) -> None:
    """G(q_h) equals dV/dq of the Pinocchio plant, by central differences through the FK."""
    robot = load_robot(name)
    mechanism = robot.mechanism()
    data = mechanism.model.createData()
    q = robot.ik(np.array(pose))
    action = SafeAction(robot)
    action.reset(0.0, Measurement(position=q.copy()))
    h = 1.0e-6  # [rad]
    gradient = [(_potential_j(mechanism, data, robot.fk(q + h * e))
                 - _potential_j(mechanism, data, robot.fk(q - h * e))) / (2.0 * h)
                for e in np.eye(q.size)]
    assert_allclose(action.gravity_feedforward, gradient, rtol=1e-7, atol=1e-7)
    # at rest at q_h the hold applies exactly the feedforward
    assert_allclose(action.command(0.0, Measurement(position=q.copy())),
                    action.gravity_feedforward, rtol=0.0, atol=0.0)


def test_arrow_gravity_carries_the_paper_platform_weight_in_task_space() -> None:
    """J_m^T G(q_h) is dV/dX of the plant, except the six B-C-D yokes the paper model lacks."""
    robot = load_robot("arrow")
    mechanism = robot.mechanism()
    data = mechanism.model.createData()
    X = np.array([-0.03, 0.5, 0.03, 0.1, 0.0])
    action = SafeAction(robot)
    action.reset(0.0, Measurement(position=robot.ik(X)))
    h = 1.0e-6  # [m, rad]
    gradient = np.array([(_potential_j(mechanism, data, X + h * e)
                          - _potential_j(mechanism, data, X - h * e)) / (2.0 * h)
                         for e in np.eye(5)])
    yokes = np.array([0.0, 0.0, 6 * 0.1 * robot.g, 0.0, 0.0])  # arrow.yaml yoke_mass [N]
    wrench = robot.inverse_jacobian(X).T @ action.gravity_feedforward
    assert_allclose(wrench + yokes, gradient, rtol=1e-7, atol=1e-6)
    assert_allclose(action.gravity_feedforward[6:], [0.0, 0.0], rtol=0.0, atol=0.0)


# -- stability at each robot's rate ------------------------------------------------------------
def _sampled_pd_radius(inverse_inertia: float, kp: float, kd: float, tau_s: float,
                       period_s: float) -> float:
    """Spectral radius of u_k = -kp q_k - kd v_k on q'' = inverse_inertia u with ZOH, v_k the
    backward difference, low-passed by v_k = v_k-1 + a (raw - v_k-1), a = 1 - exp(-T / tau)
    (a = 1 without filter); state (q, q_dot, q_k-1, v_k-1)."""
    a = 1.0 if tau_s == 0.0 else -math.expm1(-period_s / tau_s)
    velocity = np.array([a / period_s, 0.0, -a / period_s, 1.0 - a])
    law = -kp * np.array([1.0, 0.0, 0.0, 0.0]) - kd * velocity
    T, b = period_s, inverse_inertia
    A = np.array([[1.0, T, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], velocity])
    A[0] += 0.5 * T * T * b * law
    A[1] += T * b * law
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def _inverse_inertia(plant: ClosedChainPlant) -> np.ndarray:
    """d(actuated joint acceleration)/d(actuator effort) of the closed chain at its state."""
    chain, model = plant.chain, plant.chain.model
    v_index = [model.joints[j].idx_v for j in plant.mechanism.joint_ids()]
    zero = np.zeros(model.nv)
    base = chain.acceleration(chain.q, chain.v, zero)[v_index].copy()
    columns = []
    for i in v_index:
        unit = zero.copy()
        unit[i] = 1.0
        columns.append(chain.acceleration(chain.q, chain.v, unit)[v_index] - base)
    return np.array(columns).T


@pytest.mark.parametrize("name", ["planar2dof", "veloce", "arrow", "h4"])
def test_hold_gains_are_stable_as_sampled_at_the_experiments_rate(name: str) -> None:
    """On every actuator-space mode of the plant at the start pose, the sampled PD (with its
    velocity filter) has a spectral radius below 1 at the shipped experiment's rate."""
    robot = load_robot(name)
    experiment = _experiment(EXPERIMENTS[name])
    plant = build_plant(robot)
    plant.reset(_start_pose(robot, experiment))
    config = robot.safe_action
    assert config is not None
    inverse = _inverse_inertia(plant)
    # one gain group per unit (ARROW: sliders, turntable), each with one gain set
    for unit in sorted(set(robot.actuator_units)):
        group = [i for i, u in enumerate(robot.actuator_units) if u == unit]
        gains = np.unique(np.stack([config.kp, config.kd, config.velocity_filter_tau_s])
                          [:, group], axis=1)
        assert gains.shape == (3, 1)
        kp, kd, tau = (float(x) for x in gains[:, 0])
        block = inverse[np.ix_(group, group)]
        modes = np.linalg.eigvalsh(0.5 * (block + block.T))
        for mode in modes[modes > 1e-9]:  # ARROW's redundant slider directions do not move
            radius = _sampled_pd_radius(mode, kp, kd, tau, experiment.period_s)
            assert radius < 1.0, (unit, mode, radius)


# -- each robot held by its safe action after its controller fails ----------------------------
@dataclass
class _Hold:
    """A hold after a controller failure: the trip, and how the platform moved after it."""

    reason: str
    trip_velocity: np.ndarray  # truth task velocity at the trip
    peak: np.ndarray  # largest |X - X_trip| over the window, per task coordinate
    final: np.ndarray  # |X - X_trip| at the end of the window
    actuator_position: np.ndarray  # truth at the end [m or rad]
    robot: Robot


def _hold_after_silent_controller(name: str, run_s: float, window_s: float) -> _Hold:
    """Run the shipped experiment's controller for ``run_s``, then let it fall silent: the
    plant holds its last command until the watchdog trips on staleness, then applies the
    safe action for ``window_s`` (plant.step raises EndStopError at an end stop)."""
    robot = load_robot(name)
    experiment = _experiment(EXPERIMENTS[name])
    trajectory = build_trajectory(experiment.trajectory, robot)
    slots = build_slots(experiment.controller_specs(), robot, experiment.period_s)
    plant = build_plant(robot)
    plant.reset(trajectory.start_pose())
    watchdog = CommandWatchdog.for_robot(robot)
    action = SafeAction(robot)
    dt = experiment.period_s
    silent_from = round(run_s / dt)
    u, t_command = np.zeros(robot.n_actuators), 0.0
    k = 0
    while not watchdog.tripped:
        t = k * dt
        measurement = plant.measure()
        if k < silent_from:
            reference = trajectory.sample(t)
            for slot in slots:
                u[slot.indices] = slot.update(t, measurement, reference)
            t_command = t
        if watchdog.check(t, u, t - t_command):
            action.reset(t, measurement)
            break
        plant.step(u, dt)
        k += 1
    truth = plant.truth()
    X_trip, trip_velocity = truth.task_position.copy(), truth.task_velocity.copy()
    peak = np.zeros_like(X_trip)
    for i in range(round(window_s / dt)):
        t = (k + i) * dt
        plant.step(action.command(t, plant.measure()), dt)
        peak = np.maximum(peak, np.abs(plant.truth().task_position - X_trip))
    truth = plant.truth()
    return _Hold(watchdog.reason, trip_velocity, peak, np.abs(truth.task_position - X_trip),
                 truth.actuator_position, robot)


# (robot, controller time before it falls silent [s], peak bound, final bound) per task
# coordinate [m or rad]. Measured over the 0.2 s window: planar 1.0 mm peak (stopping from
# 0.2 m/s at the 40 N limit), 0.13 um at the end; VELOCE 1.0 mm and 8 mrad of tool angle
# (from 0.38 m/s and 2 rad/s), 0.1 um and 6 urad at the end; ARROW 7 um of z (the yokes'
# weight, which the model lacks) and 0.33 mrad of table (below one 0.31 mrad count at the
# end); H-4 3 um and 24 urad; Stewart 25 um of sink (0 V: 84 um/s of leg creep).
STEWART_BOUND = [1.0e-6, 1.0e-6, 5.0e-5, 1.0e-6, 1.0e-6, 1.0e-6]
HOLDS = [
    ("planar2dof", 0.035, [2.0e-3, 1.0e-3], [1.0e-5, 1.0e-5]),          # mid-move
    ("stewart", 0.020, STEWART_BOUND, STEWART_BOUND),                     # the ramp's start
    ("veloce", 0.250, [2.0e-3] * 3 + [2.0e-2], [1.0e-5] * 3 + [1.0e-4]),  # mid-move
    ("arrow", 0.050, [2.0e-5] * 4 + [1.0e-3], [2.0e-5] * 4 + [5.0e-4]),
    ("h4", 0.300, [1.0e-5] * 3 + [1.0e-4] * 2, [1.0e-5] * 3 + [1.0e-4] * 2),  # circle's ramp
]


@pytest.mark.parametrize(("name", "run_s", "peak_bound", "final_bound"), HOLDS,
                         ids=[h[0] for h in HOLDS])
def test_safe_action_holds_the_platform_after_the_controller_falls_silent(
        name: str, run_s: float, peak_bound: list[float], final_bound: list[float]) -> None:
    """Tripped on a stale command, the safe action keeps the platform near where it was at
    the trip for 0.2 s at the robot's rate, with every actuator inside its end stops."""
    hold = _hold_after_silent_controller(name, run_s, window_s=0.2)
    assert "stale command" in hold.reason
    assert np.all(hold.peak <= peak_bound), (hold.peak, hold.trip_velocity)
    assert np.all(hold.final <= final_bound), hold.final
    robot = hold.robot
    assert np.all(hold.actuator_position > robot.actuator_lower)
    assert np.all(hold.actuator_position < robot.actuator_upper)


def test_zero_volts_brake_the_stewart_legs_to_the_short_circuit_creep() -> None:
    """At 0 V each leg sinks at F_g / b, b = eta Kt Ke k^2 / R the short-circuit damping and
    F_g the model's gravity leg force: the motor angle rate is -k F_g / b."""
    robot = load_robot("stewart")
    plant = build_plant(robot)
    plant.reset(np.zeros(6))
    action = SafeAction(robot)
    action.reset(0.0, plant.measure())
    dt = 1.0e-4
    for k in range(1000):  # 0.1 s: 20 time constants of 4.9 ms
        plant.step(action.command(k * dt, plant.measure()), dt)
    truth = plant.truth()
    leg_force = robot.platform_inverse_dynamics(truth.task_position, np.zeros(6), np.zeros(6))
    motor = robot.plant_section["actuators"]
    k_rad_per_m = robot.k_rad_per_m
    damping = (motor["torque_constant"]["value"] * motor["back_emf_constant"]["value"]
               * k_rad_per_m ** 2 / motor["resistance"]["value"])  # [N*s/m], eta = 1
    assert_allclose(truth.actuator_velocity, -k_rad_per_m * leg_force / damping, rtol=1e-3,
                    atol=0.0)
