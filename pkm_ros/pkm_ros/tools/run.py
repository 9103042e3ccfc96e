"""Run one experiment in a layout and read its record back: what ``pkm run`` and
``pkm compare`` share. rclpy is imported only for the ROS layouts.
"""

from __future__ import annotations

import datetime
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pkm_ros.core.config import check_new_directory, named, node_name
from pkm_ros.core.errors import ConfigError, PkmError, RunStoppedError
from pkm_ros.core.experiment import Experiment, check_run_fits
from pkm_ros.core.record import RunRecord
from pkm_ros.core.simulate import RunObjects, build_run, simulate
from pkm_ros.tools.progress import Progress

LAYOUTS = ("composed", "processes", "core")


@dataclass
class Execution:
    """One finished run.

    Attributes:
        run: The core objects (robot, trajectory, ...) the run was built from.
        record: What was recorded (read back from the bag for the ROS layouts).
        ok: The run completed without an error event.
        message: The plant's final message.
        steps: Control steps completed.
        wall_s: Wall time of the lockstep loop [s].
        bag: The bag directory, None for the core layout.
        period_s: Control period [s].
        timing: A real-time run's statistics (`pkm_ros.core.timing.TimingStats.summary`);
            None in lockstep.
    """

    run: RunObjects
    record: RunRecord
    ok: bool
    message: str
    steps: int
    wall_s: float
    bag: Path | None
    period_s: float
    timing: dict[str, Any] | None = None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.steps * self.period_s / self.wall_s if self.wall_s else 0.0


def default_bag(experiment: Experiment) -> Path:
    """runs/<name>-<UTC time>/bag."""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%S%fZ")
    return Path("runs") / f"{experiment.name}-{stamp}" / "bag"


def execute(experiment: Experiment, layout: str = "composed", bag: Path | None = None,
            storage: str = "mcap", compression: str = "none",
            external_controllers: tuple[str, ...] = ()) -> Execution:
    """Validate, run and record ``experiment``; the ROS layouts always write a bag.

    ``external_controllers`` names the user's controller nodes that drive the run instead of
    the experiment's; the run then uses the user's ROS_DOMAIN_ID, or ROS's default 0, so that
    nodes the user started can meet it.

    Raises:
        PkmError: An invalid experiment, an unknown layout, a bag asked of the core layout
            (which records none), a run predicted to fill more than half of the available
            memory (`check_run_fits`, in every layout) or a bag directory that exists or
            cannot be created, before anything is written.
        RunStoppedError: A ROS run that failed and left a bag with no states to read (a node
            died before step 0).
    """
    if layout not in LAYOUTS:
        raise PkmError(f"unknown layout '{layout}' (expected one of {', '.join(LAYOUTS)})")
    if layout == "core" and bag is not None:
        raise ConfigError("--bag: the core layout records no bag (use --layout composed or "
                          "processes to write one)")
    if layout == "core" and experiment.timing == "realtime":
        raise ConfigError("--timing realtime: the core layout has no wall clock to keep (use "
                          "--layout composed or processes)")
    if layout == "core" and external_controllers:
        raise ConfigError("--external-controller: the core layout runs no ROS graph (use "
                          "--layout composed or processes)")
    for name in external_controllers:
        named("--external-controller", node_name, name)
    check_run_fits(experiment)  # before build_run, whose reference check is O(steps) too
    run = build_run(experiment)
    check_run_fits(experiment, run.robot, run.plant, run.trajectory,  # and its trajectory
                   sum(len(slot.controller.internal_state_names()) for slot in run.slots))
    if layout != "core":
        bag = named("--bag", check_new_directory, bag or default_bag(experiment))
    progress = Progress(experiment.name, experiment.n_steps, experiment.period_s)
    if layout == "core":
        start = time.perf_counter()
        record = simulate(experiment, run, progress)
        wall = time.perf_counter() - start
        progress.close()
        ok = record.status.get("level") == "OK"
        return Execution(run, record, ok, record.status.get("message", ""),
                         int(record.status.get("steps", len(record.t_s) - 1)), wall, None,
                         experiment.period_s)
    from pkm_ros.bags.reader import BagError, read_record
    from pkm_ros.tools.graph import run_composed, run_processes
    from pkm_ros.tools.ros_env import DomainLease

    assert bag is not None
    bag.parent.mkdir(parents=True, exist_ok=True)
    with DomainLease(unset_domain=0 if external_controllers else None):
        if layout == "composed":
            result = run_composed(experiment, bag, storage=storage, compression=compression,
                                  progress=progress, external_controllers=external_controllers)
        else:  # the plant runs in its own process: no progress line
            result = run_processes(experiment, bag, storage=storage, compression=compression,
                                   external_controllers=external_controllers)
    progress.close()
    try:
        record = read_record(bag, run.robot.task_names, run.robot.command_kind)
    except BagError as error:
        if result.ok:
            raise
        # (a node that died before step 0: its reason, not the empty bag's, is the news)
        raise RunStoppedError(f"{result.message} (bag written so far: {bag}: {error})") \
            from None
    return Execution(run, record, result.ok, result.message, result.steps, result.wall_s, bag,
                     experiment.period_s, result.timing)
