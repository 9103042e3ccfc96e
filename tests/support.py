"""Helpers the tests share (a plain module: ``pythonpath = ["tests"]`` in pyproject)."""

from __future__ import annotations

import subprocess
import sys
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
