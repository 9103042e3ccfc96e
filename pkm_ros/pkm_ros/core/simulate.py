"""The lockstep loop without ROS: the reference the node graph must reproduce bit for bit.

Step k: measure at t_k, controller computes u_k from the state and the reference at t_k, the
command pipeline (validation + delay) yields the applied command, the plant integrates
[t_k, t_k+1). The nodes run the same objects in the same order, so encoder traces agree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pkm_interfaces_py.channels import plant_effort_channels
from pkm_ros.core.command_pipeline import CommandPipeline
from pkm_ros.core.controllers import build_slots
from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.controllers.slot import ControllerSlot
from pkm_ros.core.errors import PkmError
from pkm_ros.core.experiment import Experiment
from pkm_ros.core.loop_faults import CommandFaults, StateFaults
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.plant.base import Plant
from pkm_ros.core.record import RunRecord
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.core.trajectories.base import ReferenceTrajectory
from pkm_ros.core.types import Measurement, Reference, Truth

# the Truth attributes the registry's plant channels carry, recorded row by row as they are
TRUTH_EFFORT_FIELDS = tuple(c.value.removeprefix("truth.") for c in plant_effort_channels())


@dataclass
class RunObjects:
    """Everything one experiment needs, built and validated before the first step."""

    robot: Robot
    plant: Plant
    trajectory: ReferenceTrajectory
    slots: list[ControllerSlot]

    @property
    def controller(self) -> Controller:
        """The first (for most experiments the only) controller."""
        return self.slots[0].controller


def build_run(experiment: Experiment) -> RunObjects:
    """Build robot, plant, trajectory and controller; refuse unreachable references."""
    robot = load_robot(experiment.robot)
    trajectory = build_trajectory(experiment.trajectory, robot)
    trajectory.validate(experiment.period_s, experiment.duration_s)
    slots = build_slots(experiment.controller_specs(), robot, experiment.period_s)
    plant = build_plant(robot)
    plant.reset(trajectory.start_pose())
    return RunObjects(robot, plant, trajectory, slots)


PROGRESS_EVERY_STEPS = 1000


def simulate(experiment: Experiment, run: RunObjects | None = None,
             progress: Callable[[int], None] | None = None) -> RunRecord:
    """Run the experiment in-process and return its record (states 0..N, commands 0..N-1).

    Args:
        experiment: What to run.
        run: Its objects, if already built.
        progress: Called with the step reached every PROGRESS_EVERY_STEPS steps.
    """
    run = run or build_run(experiment)
    robot, plant, trajectory, slots = run.robot, run.plant, run.trajectory, run.slots
    n, n_act, n_task = experiment.n_steps, robot.n_actuators, len(robot.task_names)
    period_ns = experiment.period_ns
    rows = n + 1
    record = RunRecord(
        t_s=np.arange(rows) * period_ns * 1e-9,
        encoder=np.empty((rows, n_act)),
        command=np.full((rows, n_act), np.nan),
        reference_q=np.empty((rows, n_act)),
        reference_q_dot=np.empty((rows, n_act)),
        reference_X=np.empty((rows, n_task)),
        truth_X=np.empty((rows, n_task)),
        truth_q=np.empty((rows, n_act)),
        truth_q_dot=np.empty((rows, n_act)),
        effort=np.zeros((rows, n_act)),
        loop_gap_m=np.empty(rows),
        actuator_names=robot.actuator_names,
        task_names=robot.task_names,
        **{attribute: np.empty((rows, len(getattr(plant, c.names))))
           for c in plant_effort_channels() for attribute in c.record},
        **{c.names: getattr(plant, c.names) for c in plant_effort_channels()
           if c.names in RunRecord.__dataclass_fields__},
    )
    state_names = tuple(name for slot in slots for name in slot.controller.internal_state_names())
    record.controller_state_names = state_names
    record.controller_state = np.full((rows, len(state_names)), np.nan)
    u = np.zeros(n_act)
    pipeline = CommandPipeline(n_act, experiment.command_delay_steps)
    dt = experiment.period_s
    # faults act at the receivers: the plant on the command, each controller on its state
    command_faults = CommandFaults(experiment, robot.actuator_names)
    state_faults = [StateFaults(experiment, slot.name) for slot in slots]
    applied = np.zeros(n_act)
    record.status = {"level": "OK", "message": "done"}
    last = n
    for k in range(rows):
        t = k * period_ns * 1e-9
        reference = trajectory.sample(t)
        measurement = plant.measure()
        _record_row(record, k, measurement, plant.truth(), reference)
        if k == last:
            break
        if progress is not None and k % PROGRESS_EVERY_STEPS == 0:
            progress(k)
        for slot, faults in zip(slots, state_faults, strict=True):
            u[slot.indices] = slot.update(t, faults.apply(k, measurement), reference)
        record.command[k] = u
        applied[:] = u
        if command_faults:
            command_faults.apply(k, applied)
        if state_names:
            record.controller_state[k] = np.concatenate(
                [slot.controller.internal_state() for slot in slots])
        try:
            plant.step(pipeline.push(applied), dt)
        except PkmError as error:
            record.status = {"level": "ERROR", "message": f"t = {(k + 1) * dt:.6f} s: {error}"}
            last = k + 1
    max_gap_m = plant.max_loop_closure_gap_m
    record.loop_gap_m[:] = max_gap_m  # the run's maximum on every row, as read from a bag
    record.status.update(steps=str(last), rejected_commands=str(pipeline.rejected),
                         max_loop_closure_gap_m=repr(max_gap_m),
                         **plant.summary())
    if experiment.faults:
        record.status["fault_events"] = str(
            len(command_faults.events) + sum(len(f.events) for f in state_faults))
    return record.truncated(last + 1) if last < n else record


def _record_row(record: RunRecord, k: int, measurement: Measurement, truth: Truth,
                reference: Reference) -> None:
    record.encoder[k] = measurement.position
    record.reference_q[k] = reference.position
    record.reference_q_dot[k] = reference.velocity
    record.reference_X[k] = reference.task_position
    record.truth_X[k] = truth.task_position
    record.truth_q[k] = truth.actuator_position
    record.truth_q_dot[k] = truth.actuator_velocity
    record.effort[k] = truth.actuator_effort
    for attribute in TRUTH_EFFORT_FIELDS:
        getattr(record, attribute)[k] = getattr(truth, attribute)
