"""/joint_states over real topics: a default-QoS subscriber (as RViz or robot_state_publisher)
receives every joint coordinate at the decimated rate."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import rclpy
from rclpy.context import Context
from sensor_msgs.msg import JointState

from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot


def test_a_default_qos_subscriber_gets_every_joint_at_100_hz(ros_domain: int,
                                                              tmp_path: Path) -> None:
    """A 1.5 s planar run at 2 kHz: /joint_states every 10 ms of sim time (every 20th step), with
    no gap once the viewer has matched (a VOLATILE viewer misses what came before, as in RViz)
    up to the last stamp, each with the names of every joint, passive ones included."""
    experiment = load_experiment("planar_p2p_pid")
    names = build_plant(load_robot(experiment.robot)).joint_coordinate_names
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    received: list[JointState] = []
    try:
        node = rclpy.create_node("joint_states_viewer", context=context)
        node.create_subscription(JointState, "/joint_states", received.append, 10)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        run = subprocess.Popen([sys.executable, "-m", "pkm_ros.tools.cli", "run",
                                "planar_p2p_pid", "--duration", "1.5"], cwd=tmp_path,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120.0
        while run.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for _ in range(20):  # what is still in flight
            executor.spin_once(timeout_sec=0.05)
        assert run.wait(timeout=10) == 0, run.stderr.read()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in received]
    assert len(stamps) >= 50, stamps
    assert stamps == list(range(stamps[0], 1_500_000_001, 10_000_000)), stamps
    assert all(tuple(m.name) == names and len(m.position) == len(m.velocity) == len(names)
               for m in received)
    assert {"d1", "theta2", "d3"} <= set(names)  # the planar stage's passive joints too
