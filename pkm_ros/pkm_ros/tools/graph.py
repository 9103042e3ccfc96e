"""Run a whole experiment graph: plant, trajectory, controller and (optionally) recorder.

``composed``: all nodes in this process on one rclpy EventsExecutor (own Context, own
domain). ``processes``: one OS process per node, as containers would run them. The caller
holds a DomainLease so the run's domain is private.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter

from pkm_ros.core.experiment import Experiment
from pkm_ros.nodes.common import EXIT_RUN_FAILED, close_nodes, ros_context
from pkm_ros.nodes.plant_node import OUTCOME_TAG

_NODE_MODULES = {
    "plant": "pkm_ros.nodes.plant_node",
    "trajectory": "pkm_ros.nodes.trajectory_node",
    "controller": "pkm_ros.nodes.controller_node",
    "recorder": "pkm_ros.nodes.recorder_node",
}


@dataclass
class GraphResult:
    """Outcome of a graph run.

    Attributes:
        ok: The plant finished every step without an error event.
        message: The plant's final status message ("done" or the error).
        wall_s: Wall time from the plant's start to its end [s].
        steps: Control steps completed.
    """

    ok: bool
    message: str
    wall_s: float
    steps: int


def node_parameters(experiment: Experiment, bag: Path | None, storage: str = "mcap",
                    compression: str = "none",
                    recorder_subscribes: bool = True) -> dict[str, dict[str, Any]]:
    """ROS parameters of each node of the graph by node name: plant, trajectory, one per
    controller (its spec's name), recorder (identical in both layouts, except that an
    in-process recorder does not subscribe to the encoder state)."""
    assert experiment.source is not None
    common = {"experiment": str(experiment.source.resolve()), "rate_hz": experiment.rate_hz,
              "duration_s": experiment.duration_s}
    specs = experiment.controller_specs()
    recorder = 1 if bag else 0
    params: dict[str, dict[str, Any]] = {
        "plant": {**common,
                  "min_state_subscribers": len(specs) + (recorder if recorder_subscribes else 0),
                  "min_diagnostics_subscribers": len(specs) + 1 + recorder},
        "trajectory": dict(common),
        **{spec.name: {**common, "controller_name": spec.name, "scheme": spec.scheme}
           for spec in specs},
    }
    if bag is not None:
        params["recorder"] = {**common, "bag_path": str(bag), "storage": storage,
                              "compression": compression}
    return params


def run_composed(experiment: Experiment, bag: Path | None = None, storage: str = "mcap",
                 compression: str = "none", timeout_s: float = 600.0,
                 progress: Callable[[int], None] | None = None) -> GraphResult:
    """All nodes in this process on one EventsExecutor; the recorder, if any, is handed every
    loop message by its publisher (no DDS subscription, see RecorderNode ``in_process``)."""
    from rclpy.experimental import EventsExecutor

    from pkm_ros.nodes.controller_node import ControllerNode
    from pkm_ros.nodes.plant_node import PlantNode
    from pkm_ros.nodes.recorder_node import RecorderNode
    from pkm_ros.nodes.trajectory_node import TrajectoryNode

    params = node_parameters(experiment, bag, storage, compression, recorder_subscribes=False)

    def overrides(name: str) -> list[Parameter]:
        return [Parameter(k, value=v) for k, v in params[name].items()]

    nodes: list[Any] = []
    with ros_context() as context:
        try:
            recorder = RecorderNode(in_process=True, context=context,
                                    parameter_overrides=overrides("recorder")) \
                if bag is not None else None
            controllers = [ControllerNode(spec.scheme, recorder, name=spec.name, context=context,
                                          parameter_overrides=overrides(spec.name))
                           for spec in experiment.controller_specs()]
            trajectory = TrajectoryNode(recorder, context=context,
                                        parameter_overrides=overrides("trajectory"))
            plant = PlantNode(recorder, context=context, parameter_overrides=overrides("plant"))
            nodes = [n for n in (recorder, *controllers, trajectory, plant) if n is not None]
            executor = EventsExecutor(context=context)
            for node in nodes:
                executor.add_node(node)
            deadline = time.monotonic() + timeout_s
            while not plant.done.done() and time.monotonic() < deadline:
                executor.spin_until_future_complete(plant.done, timeout_sec=1.0)
                if progress is not None:
                    progress(plant.k)
            if recorder is not None:
                executor.spin_until_future_complete(recorder.done, timeout_sec=30.0)
            if plant.outcome is None:
                return GraphResult(False, f"timed out after {timeout_s:g} s", timeout_s,
                                   plant.k)
            level, message, wall = plant.outcome
            return GraphResult(level == DiagnosticStatus.OK, message, wall, plant.k)
        finally:
            close_nodes(nodes)


def run_processes(experiment: Experiment, bag: Path | None = None, storage: str = "mcap",
                  compression: str = "none", timeout_s: float = 600.0) -> GraphResult:
    """One OS process per node (``python -m pkm_ros.nodes.<node>``), as containers run them.

    The plant prints its outcome on stdout at exit; node output goes to ``<bag>/../*.log``.
    """
    params = node_parameters(experiment, bag, storage, compression)
    processes: dict[str, subprocess.Popen[bytes]] = {}
    log_dir = Path(bag).parent if bag is not None else None
    try:
        controllers = [spec.name for spec in experiment.controller_specs()]
        for name in ("recorder", *controllers, "trajectory", "plant"):
            if name not in params:
                continue
            module = _NODE_MODULES["controller" if name in controllers else name]
            command = [sys.executable, "-m", module, "--ros-args", "-r", f"__node:={name}"]
            for key, value in params[name].items():
                command += ["-p", f"{key}:={_ros_arg(value)}"]
            processes[name] = subprocess.Popen(command, stdout=subprocess.PIPE,
                                               stderr=subprocess.STDOUT)
        logs: dict[str, bytes] = {}
        try:
            logs["plant"] = processes["plant"].communicate(timeout=timeout_s)[0]
        except subprocess.TimeoutExpired:
            return GraphResult(False, f"timed out after {timeout_s:g} s", timeout_s, -1)
        for name, process in processes.items():
            if name == "plant":
                continue
            try:
                logs[name] = process.communicate(timeout=60.0)[0]
            except subprocess.TimeoutExpired:
                process.kill()
                logs[name] = process.communicate()[0]
        if log_dir is not None:
            for name, text in logs.items():
                (log_dir / f"{name}.log").write_bytes(text)
        # EXIT_RUN_FAILED only says the run ended in error: the plant's outcome says why
        failed = {n: logs[n].decode(errors="replace").strip().splitlines()
                  for n, p in processes.items() if p.returncode not in (0, EXIT_RUN_FAILED)}
        outcome = _plant_outcome(logs["plant"].decode(errors="replace"))
        if failed:
            reason = "; ".join(f"{n}: {lines[-1] if lines else 'exited with an error'}"
                               for n, lines in failed.items())
            return GraphResult(False, reason, outcome.get("wall_s", float("nan")),
                               outcome.get("steps", -1))
        if not outcome:
            return GraphResult(False, "the plant exited without a final status", float("nan"), -1)
        return GraphResult(outcome["ok"], outcome["message"], outcome["wall_s"], outcome["steps"])
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.kill()
                process.wait()


def _plant_outcome(output: str) -> dict[str, Any]:
    """The plant's outcome line (see PlantNode.finish_before_exit), or {}."""
    for line in output.splitlines():
        if line.startswith(OUTCOME_TAG):
            return json.loads(line[len(OUTCOME_TAG):])
    return {}


def _ros_arg(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_ros_arg(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)
