"""Run a whole experiment graph: plant, trajectory, controller and (optionally) recorder.

``composed``: all nodes in this process on one rclpy EventsExecutor (own Context, own
domain). ``processes``: one OS process per node, as containers would run them. The caller
holds a DomainLease so the run's domain is private.
"""

from __future__ import annotations

import contextlib
import json
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import Experiment
from pkm_ros.nodes.common import (
    ARRIVALS_TAG,
    EXIT_RUN_FAILED,
    close_nodes,
    ros_context,
    spin_until_done,
)
from pkm_ros.nodes.lifecycle import LifecycleDriver
from pkm_ros.nodes.markers import MARKERS_RATE_HZ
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
        cpu_s: CPU time of the plant's process over the same span [s] (in the composed
            layout: of every node); nan where unknown.
        timing: A real-time run's statistics (`pkm_ros.core.timing.TimingStats.summary`);
            None in lockstep.
    """

    ok: bool
    message: str
    wall_s: float
    steps: int
    cpu_s: float = float("nan")
    timing: dict[str, Any] | None = None


def node_parameters(experiment: Experiment, bag: Path | None, storage: str = "mcap",
                    compression: str = "none", recorder_subscribes: bool = True,
                    external_controllers: tuple[str, ...] = ()) -> dict[str, dict[str, Any]]:
    """ROS parameters of each node of the graph by node name: plant, trajectory, one per
    controller (its spec's name) unless ``external_controllers`` names the user's controller
    nodes that drive the run instead, recorder (identical in both layouts, except that an
    in-process recorder does not subscribe to the encoder state).

    Every declared participant is waited for before step 0: the plant waits for each
    controller's (and the recorder's) state subscription and for the diagnostics readers of
    our own nodes (an external controller need not read /diagnostics); the recorder waits for
    every controller's command publisher, and for the liveliness of our own nodes, which
    each announce it once they see the plant's (so each would see the plant die). The plant
    publishes /pkm/markers, and the recorder records them, at MARKERS_RATE_HZ."""
    assert experiment.source is not None
    common = {"experiment": str(experiment.source.resolve()), "rate_hz": experiment.rate_hz,
              "duration_s": experiment.duration_s, "timing": experiment.timing}
    specs = () if external_controllers else experiment.controller_specs()
    n_controllers = len(external_controllers) or len(specs)
    recorder = 1 if bag else 0
    ours = [*(spec.name for spec in specs), "trajectory",
            *(("recorder",) if bag is not None else ())]
    params: dict[str, dict[str, Any]] = {
        "plant": {**common,
                  "min_state_subscribers": n_controllers + (
                      recorder if recorder_subscribes else 0),
                  "min_diagnostics_subscribers": len(specs) + 1 + recorder,
                  "participants": [*ours, *external_controllers],
                  "awaited_participants": ours, "markers_rate_hz": MARKERS_RATE_HZ},
        "trajectory": {**common, "min_reference_subscribers": n_controllers + (
            recorder if recorder_subscribes else 0)},
        **{spec.name: {**common, "controller_name": spec.name, "scheme": spec.scheme,
                       "min_command_subscribers": 1 + (recorder if recorder_subscribes else 0)}
           for spec in specs},
    }
    if bag is not None:
        params["recorder"] = {**common, "bag_path": str(bag), "storage": storage,
                              "compression": compression, "command_publishers": n_controllers,
                              "markers_rate_hz": MARKERS_RATE_HZ}
    return params


def run_composed(experiment: Experiment, bag: Path | None = None, storage: str = "mcap",
                 compression: str = "none", timeout_s: float = 600.0,
                 progress: Callable[[int], None] | None = None,
                 external_controllers: tuple[str, ...] = (),
                 node_overrides: Mapping[str, Mapping[str, Any]] | None = None) -> GraphResult:
    """All nodes in this process on one EventsExecutor; the recorder, if any, is handed every
    loop message by its publisher (no DDS subscription, see RecorderNode ``in_process``).
    ``node_overrides``: node name -> parameters set on top of `node_parameters`'."""
    from rclpy.experimental import EventsExecutor

    from pkm_ros.nodes.controller_node import ControllerNode
    from pkm_ros.nodes.plant_node import PlantNode
    from pkm_ros.nodes.recorder_node import RecorderNode
    from pkm_ros.nodes.trajectory_node import TrajectoryNode

    params = node_parameters(experiment, bag, storage, compression, recorder_subscribes=False,
                             external_controllers=external_controllers)
    for name, values in (node_overrides or {}).items():
        params[name].update(values)
    for values in params.values():
        values["autostart"] = False  # brought up below, through the lifecycle services
    # one process, one DDS participant: our nodes cannot die apart, and Fast DDS reports no
    # liveliness between the endpoints of one participant (awaiting it hung the run): the
    # plant watches the external controllers only
    params["plant"]["awaited_participants"] = []
    params["plant"]["participants"] = list(external_controllers)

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
                           for spec in experiment.controller_specs() if spec.name in params]
            trajectory = TrajectoryNode(recorder, context=context,
                                        parameter_overrides=overrides("trajectory"))
            plant = PlantNode(recorder, context=context, parameter_overrides=overrides("plant"))
            nodes = [n for n in (recorder, *controllers, trajectory, plant) if n is not None]
            executor = EventsExecutor(context=context)
            for node in nodes:
                executor.add_node(node)
            runner = Node("pkm_graph", context=context)
            nodes.append(runner)
            executor.add_node(runner)
            refused = LifecycleDriver(runner, lambda t: executor.spin_once(timeout_sec=t)) \
                .bring_up(n.get_name() for n in nodes[:-1])
            if refused is not None:
                name, transition = refused
                node = next(n for n in nodes if n.get_name() == name)
                raise getattr(node, "configure_error", None) or ConfigError(
                    f"{name}: {transition} failed")
            for fault in experiment.faults:  # kill: the node leaves the executor, silent
                if fault.kind != "kill":
                    continue
                victim = next(n for n in nodes if n.get_name() == fault.node)
                plant.at_step.append((fault.window_steps(experiment.period_ns)[0],
                                      lambda victim=victim: executor.remove_node(victim)))
            plant.at_step.sort(key=lambda entry: entry[0])
            spin_until_done(executor, plant, context.ok, timeout_s, progress)
            if recorder is not None:
                executor.spin_until_future_complete(recorder.done, timeout_sec=30.0)
            if plant.outcome is None:
                return GraphResult(False, f"timed out after {timeout_s:g} s", timeout_s,
                                   plant.k)
            level, message, wall, cpu = plant.outcome
            timing = None if plant.timing is None else plant.timing.summary()
            if timing is not None:
                killed = {fault.node for fault in experiment.faults if fault.kind == "kill"}
                for controller in controllers:
                    if controller.get_name() in killed:
                        continue  # (out of the executor: it never hears the end)
                    # its arrival counts are final once it has read the plant's end status
                    executor.spin_until_future_complete(controller.done, timeout_sec=5.0)
                    timing["topics"].update(controller.arrival_topics() or {})
            if recorder is not None and recorder.errors:
                return GraphResult(False, "recorder: " + "; ".join(recorder.errors), wall,
                                   plant.k, cpu, timing)
            return GraphResult(level == DiagnosticStatus.OK, message, wall, plant.k, cpu,
                               timing)
        finally:
            close_nodes(nodes)


def run_processes(experiment: Experiment, bag: Path | None = None, storage: str = "mcap",
                  compression: str = "none", timeout_s: float = 600.0,
                  on_started: Callable[[dict[str, subprocess.Popen[bytes]]], None] | None = None,
                  external_controllers: tuple[str, ...] = (),
                  node_overrides: Mapping[str, Mapping[str, Any]] | None = None) -> GraphResult:
    """One OS process per node (``python -m pkm_ros.nodes.<node>``), as containers run them.

    A supervisor: every node is polled while the run lasts, and the first one that dies
    (a crash, a signal, a config error) ends the whole graph within ``SUPERVISOR_PERIOD_S``
    with a message naming it, its exit code or signal and its last output lines. The plant
    prints its outcome on stdout at exit; node output goes to ``<bag>/../<node>.log``.

    Args:
        on_started: Called once with the processes by node name after they are started
            (tests use it to kill one).
        external_controllers: Node names of the user's controllers that drive the run
            instead of the experiment's (they are not started here).
        node_overrides: Node name -> parameters set on top of `node_parameters`'.
    """
    params = node_parameters(experiment, bag, storage, compression,
                             external_controllers=external_controllers)
    for name, values in (node_overrides or {}).items():
        params[name].update(values)
    for values in params.values():
        values["autostart"] = False  # brought up by `_bring_up`, through the lifecycle services
    processes: dict[str, subprocess.Popen[bytes]] = {}
    outputs: dict[str, Any] = {}
    files = contextlib.ExitStack()
    try:
        controllers = [spec.name for spec in experiment.controller_specs()]
        for name in ("recorder", *controllers, "trajectory", "plant"):
            if name not in params:
                continue
            command = node_command(name, params[name], name in controllers)
            # a file, not a pipe: a node printing more than a pipe holds never blocks
            outputs[name] = files.enter_context(tempfile.TemporaryFile())  # noqa: SIM115
            processes[name] = subprocess.Popen(command, stdout=outputs[name],
                                               stderr=subprocess.STDOUT)
        if on_started is not None:
            on_started(processes)
        refused = _bring_up(processes, [n for n in processes if n != "plant"] + ["plant"],
                            timeout_s)
        # a node a kill fault ends dies of SIGKILL by design, not as a failure of the run
        killed = {fault.node for fault in experiment.faults if fault.kind == "kill"}
        failed = [] if refused is not None else _supervise(processes, timeout_s, killed)
        overdue = {n for n, p in processes.items() if p.poll() is None}
        _stop(processes.values())
        logs = {}
        for name, output in outputs.items():
            output.seek(0)
            logs[name] = output.read()
        if bag is not None:
            for name, text in logs.items():
                (Path(bag).parent / f"{name}.log").write_bytes(text)
        outcome = _plant_outcome(logs["plant"].decode(errors="replace"))
        if refused is not None:
            name, _, why = refused.partition(": ")
            return GraphResult(False, f"{name}: {why}{_logged_error(logs[name])}", float("nan"),
                               -1)
        if failed == ["(timeout)"]:
            return GraphResult(False, f"timed out after {timeout_s:g} s", timeout_s,
                               outcome.get("steps", -1))
        if failed:
            reason = "; ".join(_exit_reason(n, processes[n].returncode, logs[n], n in overdue)
                               for n in failed)
            if outcome and not outcome["ok"] and "plant" not in failed:
                reason = f"plant: {outcome['message']}; {reason}"  # the cause, first
            return GraphResult(False, reason, outcome.get("wall_s", float("nan")),
                               outcome.get("steps", -1))
        if not outcome:
            return GraphResult(False, "the plant exited without a final status", float("nan"), -1)
        timing = outcome.get("timing")
        if timing is not None:
            for name in controllers:
                if name in logs:  # (an external controller's are not ours to read)
                    timing["topics"].update(
                        _controller_arrivals(logs[name].decode(errors="replace")))
        return GraphResult(outcome["ok"], outcome["message"], outcome["wall_s"], outcome["steps"],
                           outcome.get("cpu_s", float("nan")), timing)
    finally:
        _stop(processes.values())
        files.close()


def _bring_up(processes: dict[str, subprocess.Popen[bytes]], order: list[str],
              timeout_s: float) -> str | None:
    """Configure, then activate, every node process in ``order`` through its lifecycle
    services (the plant last: its activation starts the loop); ``"NAME: why"`` of the first
    that refuses or does not answer, or None (also when a node exits meanwhile: the
    supervisor reports it)."""
    from rclpy.executors import SingleThreadedExecutor

    def gone(name: str) -> str | None:
        # any node's death, not only the one being driven: a plant killed while the others
        # configure would otherwise be noticed only at its own turn, seconds later
        dead = [f"{other} exited with status {code}" for other, process in processes.items()
                if (code := process.poll()) is not None]
        return "; ".join(dead) or None

    with ros_context() as context:
        runner = Node("pkm_graph", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(runner)
        try:
            refused = LifecycleDriver(runner, lambda t: executor.spin_once(timeout_sec=t),
                                      gone).bring_up(order, timeout_s)
            return None if refused is None else f"{refused[0]}: {refused[1]} refused"
        except ConfigError as error:
            if any(process.poll() is not None for process in processes.values()):
                return None  # a node exited: the supervisor says why, as during the run
            return str(error)
        finally:
            executor.shutdown()
            runner.destroy_node()


def _logged_error(log: bytes) -> str:
    """``: MESSAGE`` of the last error a node logged (its refused configure), or ""."""
    for line in reversed(log.decode(errors="replace").splitlines()):
        if line.startswith("[ERROR]") and "]: " in line:
            return ": " + line.split("]: ", 1)[1]
    return ""


# How often the supervisor looks at its nodes [s], and how long the others may take to exit
# once the plant has (they only flush and acknowledge) [s].
SUPERVISOR_PERIOD_S = 0.05
EXIT_GRACE_S = 30.0
# first line of the stack dump Python's faulthandler writes on a native crash
FATAL_ERROR_TAG = "Fatal Python error:"


def node_command(name: str, params: dict[str, Any], controller: bool) -> list[str]:
    """The command line that runs one node of the graph in its own process."""
    module = _NODE_MODULES["controller" if controller else name]
    command = [sys.executable, "-m", module, "--ros-args", "-r", f"__node:={name}"]
    for key, value in params.items():
        command += ["-p", f"{key}:={_ros_arg(value)}"]
    return command


def _supervise(processes: dict[str, subprocess.Popen[bytes]], timeout_s: float,
               killed: Iterable[str | None] = ()) -> list[str]:
    """Wait for the graph to end; the names of the nodes that failed (in the order they did),
    or ``["(timeout)"]``. A node fails when it exits with a status other than 0 or
    EXIT_RUN_FAILED (the plant's outcome says why a run failed), or is killed by a signal
    (except SIGKILL for a node in ``killed``, the victims of kill faults); the first failure
    ends every other node."""
    deadline = time.monotonic() + timeout_s
    plant_ended_at: float | None = None
    expected = {(name, -signal.SIGKILL) for name in killed}
    while True:
        failed = [n for n, p in processes.items()
                  if p.poll() is not None and p.returncode not in (0, EXIT_RUN_FAILED)
                  and (n, p.returncode) not in expected]
        if failed:
            return failed
        now = time.monotonic()
        if plant_ended_at is None and processes["plant"].poll() is not None:
            plant_ended_at = now
        if all(p.poll() is not None for p in processes.values()):
            return []
        if plant_ended_at is not None and now - plant_ended_at > EXIT_GRACE_S:
            return [n for n, p in processes.items() if p.poll() is None]
        if now > deadline:
            return ["(timeout)"]
        time.sleep(SUPERVISOR_PERIOD_S)


def _stop(processes: Iterable[subprocess.Popen[bytes]], grace_s: float = 2.0) -> None:
    """SIGINT every running process (a recorder then closes its bag), SIGKILL after
    ``grace_s``."""
    running = [p for p in processes if p.poll() is None]
    for process in running:
        process.send_signal(signal.SIGINT)
    deadline = time.monotonic() + grace_s
    for process in running:
        try:
            process.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def _exit_reason(name: str, returncode: int, output: bytes, overdue: bool = False,
                 last_lines: int = 3) -> str:
    """One line naming a failed node, its exit code or signal, and its last output lines."""
    if overdue:
        how = f"still running {EXIT_GRACE_S:g} s after the plant ended, stopped"
    elif returncode < 0:
        how = f"killed by {signal.Signals(-returncode).name}"
    else:
        how = f"exit code {returncode}"
    lines = [line for line in output.decode(errors="replace").splitlines() if line.strip()]
    fatal = next((i for i, line in enumerate(lines) if line.startswith(FATAL_ERROR_TAG)), None)
    if fatal is not None:
        # faulthandler's dump: its error line and the innermost frames say where it crashed
        frames = [line.strip() for line in lines[fatal + 1:] if line.lstrip().startswith("File")]
        tail = " | ".join([lines[fatal], *frames[:last_lines - 1]])
    else:
        tail = " | ".join(lines[-last_lines:]) if lines else "no output"
    return f"{name}: {how}: {tail}"


def _controller_arrivals(output: str) -> dict[str, Any]:
    """A real-time controller's arrival statistics (ControllerNode.finish_before_exit), or
    {} (lockstep, or a controller that died)."""
    for line in output.splitlines():
        if line.startswith(ARRIVALS_TAG):
            return json.loads(line[len(ARRIVALS_TAG):])
    return {}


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
