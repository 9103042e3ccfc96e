"""/joint_states over real topics: a default-QoS subscriber (as RViz or robot_state_publisher)
receives every joint coordinate at the decimated rate."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import rclpy
import yaml
from rclpy.context import Context
from sensor_msgs.msg import JointState
from support import pkm

from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot

MODULES = {"plant": "plant_node", "trajectory": "trajectory_node",
           "controller": "controller_node"}


def test_a_declared_viewer_gets_every_joint_at_100_hz_from_step_0(ros_domain: int,
                                                                  tmp_path: Path) -> None:
    """A 0.2 s planar run at 2 kHz whose plant waits for one /joint_states reader
    (`min_joint_states_subscribers`): a default-QoS viewer receives a message every 10 ms of
    sim time (every 20th step) from t = 0 to the last step, each naming every joint
    coordinate, passive ones included."""
    experiment = load_experiment("planar_p2p_pid")
    names = build_plant(load_robot(experiment.robot)).joint_coordinate_names
    assert pkm("params", "planar_p2p_pid", "--out", "params", "--duration", "0.2",
               cwd=tmp_path).returncode == 0
    plant_file = tmp_path / "params" / "plant.yaml"
    data = yaml.safe_load(plant_file.read_text())
    data["plant"]["ros__parameters"]["min_joint_states_subscribers"] = 1
    plant_file.write_text(yaml.safe_dump(data))
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    received: list[JointState] = []
    processes: list[subprocess.Popen[bytes]] = []
    try:
        node = rclpy.create_node("joint_states_viewer", context=context)
        node.create_subscription(JointState, "/joint_states", received.append, 10)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        processes = [subprocess.Popen(
            [sys.executable, "-m", f"pkm_ros.nodes.{module}", "--ros-args", "-r",
             f"__node:={name}", "--params-file", str(tmp_path / "params" / f"{name}.yaml")],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for name, module in MODULES.items()]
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
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in received]
    assert stamps == list(range(0, 200_000_001, 10_000_000)), stamps
    assert all(tuple(m.name) == names and len(m.position) == len(m.velocity) == len(names)
               for m in received)
    assert {"d1", "theta2", "d3"} <= set(names)  # the planar stage's passive joints too
