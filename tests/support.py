"""Helpers the tests share (a plain module: ``pythonpath = ["tests"]`` in pyproject)."""

from __future__ import annotations

import contextlib
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import yaml

PKM = [sys.executable, "-m", "pkm_ros.tools.cli"]


def pkm(*args: str, cwd: Path, timeout_s: float = 300.0) -> subprocess.CompletedProcess[str]:
    """Run the ``pkm`` CLI in ``cwd`` with this process's environment (its ROS domain)."""
    return subprocess.run([*PKM, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout_s)


def one_line_error(status: int, stderr: str) -> str:
    """The single ``pkm: error: ...`` line of a refused command (exit code 2, no traceback)."""
    assert status == 2, stderr
    assert "Traceback" not in stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("pkm: error: ")
    return lines[0]


def bag_info(bag: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` of a bag's metadata.yaml."""
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def robot_yaml(name: str) -> dict[str, Any]:
    """A robot's config/robots YAML as a fresh mapping to edit (each call reads the file)."""
    from pkm_ros.core.config import resolve
    from pkm_ros.core.robots import robot_data

    return robot_data(resolve("robots", name))


def wait_for_sim_time(sim_time_s: float, timeout_s: float) -> None:
    """Block until /clock (on this process's ROS domain) reaches ``sim_time_s``: the run is
    under way, every node has matched the plant. Fails the test after ``timeout_s``."""
    import os
    import time

    import rclpy
    from rclpy.context import Context
    from rosgraph_msgs.msg import Clock

    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ.get("ROS_DOMAIN_ID", "0")))
    try:
        node = rclpy.create_node("sim_time_probe", context=context)
        latest = [-1.0]
        node.create_subscription(Clock, "/clock", lambda msg: latest.__setitem__(
            0, msg.clock.sec + msg.clock.nanosec * 1e-9), 10)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + timeout_s
        while latest[0] < sim_time_s:
            assert time.monotonic() < deadline, \
                f"sim time did not reach {sim_time_s} s within {timeout_s} s (at {latest[0]})"
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def moved_plant(experiment_name: str, steps: int = 20, command: float = 0.5) -> Any:
    """The plant of an experiment at its start pose, then ``steps`` periods of a constant
    ``command`` on every actuator (passive joints away from their start values)."""
    import numpy as np

    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.core.plant.assembly import build_plant
    from pkm_ros.core.robots import load_robot
    from pkm_ros.core.trajectories import build_trajectory

    experiment = load_experiment(experiment_name)
    robot = load_robot(experiment.robot)
    plant = build_plant(robot)
    plant.reset(build_trajectory(experiment.trajectory, robot).start_pose())
    for _ in range(steps):
        plant.step(np.full(plant.n_actuators, command), experiment.period_s)
    return plant


GRAPH_MODULES = {"plant": "plant_node", "trajectory": "trajectory_node",
                 "controller": "controller_node"}


def run_graph_from_params(tmp_path: Path, experiment: str, duration_s: float,
                          plant_parameters: dict[str, Any], msg_type: type, topic: str,
                          qos: Any) -> list[Any]:
    """Write an experiment's parameter files (`pkm params`), set ``plant_parameters`` in the
    plant's, run plant, trajectory and controller as processes from the files while a viewer
    node of this process subscribes to ``topic``; return what the viewer received (every node
    must exit 0)."""
    import os
    import time

    import rclpy
    from rclpy.context import Context

    assert pkm("params", experiment, "--out", "params", "--duration", str(duration_s),
               cwd=tmp_path).returncode == 0
    plant_file = tmp_path / "params" / "plant.yaml"
    data = yaml.safe_load(plant_file.read_text())
    data["plant"]["ros__parameters"].update(plant_parameters)
    plant_file.write_text(yaml.safe_dump(data))
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    received: list[Any] = []
    processes: list[subprocess.Popen[bytes]] = []
    try:
        node = rclpy.create_node("viewer", context=context)
        node.create_subscription(msg_type, topic, received.append, qos)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        processes = [subprocess.Popen(
            [sys.executable, "-m", f"pkm_ros.nodes.{module}", "--ros-args", "-r",
             f"__node:={name}", "--params-file", str(tmp_path / "params" / f"{name}.yaml")],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for name, module in GRAPH_MODULES.items()]
        deadline = time.monotonic() + 120.0
        while any(p.poll() is None for p in processes) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for _ in range(20):  # what is still in flight
            executor.spin_once(timeout_sec=0.05)
        assert [p.wait(timeout=10) for p in processes] == [0, 0, 0]
        node.destroy_node()
    finally:
        for process in processes:
            if process.poll() is None:
                process.kill()
        rclpy.try_shutdown(context=context)
    return received


@contextlib.contextmanager
def planar_recorder(bag: Path) -> Iterator[Any]:
    """A planar_p2p_pid RecorderNode writing ``bag`` in a private context (autostarted,
    without a plant: no run), destroyed on exit."""
    from rclpy.parameter import Parameter

    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.nodes.common import ros_context
    from pkm_ros.nodes.recorder_node import RecorderNode

    experiment = load_experiment("planar_p2p_pid")
    assert experiment.source is not None
    with ros_context() as context:
        recorder = RecorderNode(context=context, parameter_overrides=[
            Parameter("experiment", value=str(experiment.source)),
            Parameter("bag_path", value=str(bag))])
        try:
            yield recorder
        finally:
            recorder.destroy_node()
