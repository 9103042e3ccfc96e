"""ARROW's plant (Pinocchio closed chain with its parts) and short closed-loop runs on it.

core/plant/assembly.py takes one encoder mapping of one unit; ARROW's YAML gives one group per
unit (metres for the sliders, radians for the turntable). Until the assembly reads groups,
`arrow_plant` builds the same parts here from the YAML's own sections.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.controllers import build_slots
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.plant.actuators import actuator_groups
from pkm_ros.core.plant.closed_chain import IntegratorConfig
from pkm_ros.core.plant.closed_chain_plant import ClosedChainPlant, PlantParts
from pkm_ros.core.plant.environment import environment_from_mapping
from pkm_ros.core.plant.sensors import Encoder, EncoderConfig
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.arrow import Arrow
from pkm_ros.core.simulate import RunObjects, simulate
from pkm_ros.core.trajectories import build_trajectory


def grouped_encoder(robot: Arrow) -> Encoder:
    """The encoder of the YAML's per-unit groups (``plant.sensors.encoder``, a list)."""
    resolution = np.empty(robot.n_actuators)
    for g, group in enumerate(robot.plant_section["sensors"]["encoder"]):
        idx = [robot.actuator_names.index(n) for n in group["actuators"]]
        unit = robot.actuator_units[idx[0]]
        resolution[idx] = physical_per_joint(group, "resolution", unit,
                                             f"arrow.plant.sensors.encoder[{g}]", len(idx))
    return Encoder.from_config(EncoderConfig(resolution, np.zeros(robot.n_actuators), 0))


def arrow_plant(robot: Arrow) -> ClosedChainPlant:
    """ClosedChainPlant of ``robot`` with its YAML's actuators, grouped encoders, integrator
    and environment wrenches (what assembly.build_plant will do once it reads groups)."""
    section = robot.plant_section
    mechanism = robot.mechanism()
    parts = PlantParts(actuators=actuator_groups(section["actuators"], "arrow.plant.actuators",
                                                 mechanism),
                       encoder=grouped_encoder(robot))
    if "environment" in section:
        environment = environment_from_mapping(section["environment"], "arrow.environment")
        parts.wrenches = [(w.frame, w.axes, w.source) for w in environment.wrenches]
    integrator = IntegratorConfig.from_mapping(section["integrator"], "arrow.plant.integrator")
    return ClosedChainPlant(mechanism, parts, integrator)


def arrow_run(name: str, robot: Arrow | None = None, duration_s: float | None = None
              ) -> tuple[object, RunObjects]:
    """The experiment and its run objects on `arrow_plant` (``robot`` replaces its robot)."""
    experiment = load_experiment(name)
    if duration_s is not None:
        experiment = replace(experiment, duration_s=duration_s)
    robot = robot or load_robot(experiment.robot)
    trajectory = build_trajectory(experiment.trajectory, robot)
    slots = build_slots(experiment.controller_specs(), robot, experiment.period_s)
    plant = arrow_plant(robot)
    plant.reset(trajectory.start_pose())
    return experiment, RunObjects(robot, plant, trajectory, slots)


ROBOT = load_robot("arrow")


def test_plant_starts_closed_at_the_program_zero() -> None:
    """The plant's start state closes every loop and reads back the start pose."""
    plant = arrow_plant(ROBOT)
    X0 = np.array([-0.03, 0.5, 0.03, 0.1, -0.2])
    plant.reset(X0)
    assert plant.truth().loop_closure_gap_m < 1e-12
    assert_allclose(plant.truth().task_position, X0, atol=1e-15)


def test_encoders_read_the_assembled_sliders_plus_their_zero_offsets() -> None:
    """At rest the encoders read the plant's IK plus the encoder offsets, each quantised."""
    plant = arrow_plant(ROBOT)
    X0 = ROBOT.home_pose
    plant.reset(X0)
    true_q = ROBOT.assembled.ik(X0)
    expected = true_q + ROBOT.offsets.encoder_zero()
    resolution = np.array([1e-7] * 6 + [2 * np.pi / 20000] * 2)
    reading = plant.measure().position
    assert np.all(np.abs(reading - expected) <= 0.5 * resolution + 1e-15)
    counts = reading / resolution
    assert_allclose(counts, np.round(counts), atol=1e-6)


def test_gravity_held_by_eq_22_but_for_the_yokes_the_paper_model_omits() -> None:
    """With the sliders held by eq 22's static forces, the nominal-geometry plant sinks as the
    6 x 0.1 kg yokes (plant only) pull it: z = -(m_yokes g / M_zz) t^2 / 2 to 10 %, with M_zz
    the paper model's task mass in z; x and y stay within 0.1 um."""
    from pkm_ros.core.robots.arrow import PlantOffsets

    robot = Arrow("arrow", ROBOT.params, PlantOffsets(), ROBOT.plant_section)
    plant = arrow_plant(robot)
    X0 = robot.home_pose
    plant.reset(X0)
    u = robot.inverse_dynamics_task(X0, np.zeros(5), np.zeros(5))
    steps, dt = 100, 2e-4
    for _ in range(steps):
        plant.step(u, dt)
    drift = plant.truth().task_position - X0
    J = robot.inverse_jacobian(X0)[:6, 2]
    m_zz = robot.platform_mass + float(J @ (robot.actuator_masses * J))
    expected = -0.5 * (6 * robot.params.yoke_mass_kg * robot.g / m_zz) * (steps * dt) ** 2
    assert drift[2] == pytest.approx(expected, rel=0.1)
    assert np.max(np.abs(drift[:2])) < 1e-7


@pytest.mark.parametrize("scheme", ["pidff", "pid_noreg"])
def test_short_closed_loop_run_tracks_the_stroke(scheme: str) -> None:
    """0.2 s of the pass with either scheme tracks the reference to within 0.5 mm and keeps
    the loops closed to 1e-9 m."""
    name = "arrow_pyramid_pidff_pass" if scheme == "pidff" else "arrow_pyramid_pid_noreg_pass"
    experiment, run = arrow_run(name, duration_s=0.2)
    record = simulate(experiment, run)
    assert record.status["level"] == "OK", record.status
    error = record.truth_X - record.reference_X
    assert np.max(np.abs(error[:, :3])) < 5e-4
    assert np.max(record.loop_gap_m) < 1e-9
