"""The race behind the layouts' intermittent disagreement: a state the plant re-publishes
(its command was late) and the answers to it are recorded once, so a bag does not depend on
wall-clock timing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.graph import run_composed, run_processes

# Answers every state at once except the first, which it answers 1.2 s late: the plant's
# liveness watchdog re-publishes state 0 after 0.5 s and 1.0 s, and each copy is answered.
SLOW_FIRST = """
import time, rclpy
from sensor_msgs.msg import JointState
rclpy.init()
node = rclpy.create_node("slow_first")
commands = node.create_publisher(JointState, "/pkm/command/effort", 10)
answered = set()
def on_state(state):
    stamp = (state.header.stamp.sec, state.header.stamp.nanosec)
    if stamp == (0, 0) and not answered:
        time.sleep(1.2)
    answered.add(stamp)
    commands.publish(JointState(header=state.header, name=list(state.name),
                                effort=[0.0] * len(state.name)))
node.create_subscription(JointState, "/pkm/encoder_state", on_state, 10)
rclpy.spin(node)
"""


@pytest.mark.parametrize("runner", [run_composed, run_processes], ids=["composed", "processes"])
def test_a_re_published_state_is_recorded_once(ros_domain: int, tmp_path: Path,
                                               runner) -> None:
    """With the first command 1.2 s late, the bag still holds each state and each step's
    command exactly once (before, the re-sent copies of t = 0 and their answers were recorded
    too, and only when the machine was slow)."""
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=0.01)
    controller = subprocess.Popen([sys.executable, "-c", SLOW_FIRST],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        result = runner(experiment, tmp_path / "bag", external_controllers=("slow_first",),
                        timeout_s=60.0)
    finally:
        controller.kill()
        controller.wait()
    assert result.ok, result.message
    with AnyReader([tmp_path / "bag"]) as reader:
        stamps: dict[str, list[int]] = {}
        for connection, t_ns, _ in reader.messages():
            stamps.setdefault(connection.topic, []).append(t_ns)
    states, commands = stamps["/pkm/encoder_state"], stamps["/pkm/command/effort"]
    assert len(states) == len(set(states)) == experiment.n_steps + 1
    assert len(commands) == len(set(commands)) >= experiment.n_steps
