"""Publishers whose QoS our readers cannot match end the run with a message, not a log line."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path

from support import wait_for_sim_time

from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.graph import run_processes

# A foreign node: subscribes to the encoder state (so the plant counts it) and publishes on
# TOPIC with rclpy's default QoS or BEST_EFFORT.
FOREIGN = """
import sys, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from geometry_msgs.msg import PoseStamped
topic, reliability = sys.argv[1], sys.argv[2]
rclpy.init()
node = rclpy.create_node("foreign")
profile = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT
                     if reliability == "best_effort" else ReliabilityPolicy.RELIABLE)
msg_type = PoseStamped if topic.endswith("pose") else JointState
node.create_publisher(msg_type, topic, profile)
node.create_subscription(JointState, "/pkm/encoder_state", lambda m: None, 10)
rclpy.spin(node)
"""


def _foreign(topic: str, reliability: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-c", FOREIGN, topic, reliability],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_a_volatile_publisher_on_a_recorded_topic_fails_the_recording(ros_domain: int,
                                                                      tmp_path: Path) -> None:
    """A default-QoS (VOLATILE) publisher on /pkm/truth/pose, appearing after the recorder
    subscribed TRANSIENT_LOCAL to the plant's, fails the run naming the recorder and topic."""
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=3.0)
    result: list = []
    graph = threading.Thread(target=lambda: result.append(
        run_processes(experiment, tmp_path / "bag", timeout_s=120.0)))
    graph.start()
    wait_for_sim_time(0.1, timeout_s=60.0)  # under way: the recorder has subscribed
    foreign = _foreign("/pkm/truth/pose", "reliable")
    try:
        graph.join(timeout=120.0)
    finally:
        foreign.kill()
        foreign.wait()
    assert result and not result[0].ok
    assert "recorder: exit code 4" in result[0].message, result[0].message
    assert "/pkm/truth/pose" in result[0].message


def test_a_best_effort_command_publisher_is_refused_at_once(ros_domain: int,
                                                            tmp_path: Path) -> None:
    """A BEST_EFFORT controller cannot reach the plant's RELIABLE command reader: the run ends
    with the reason within seconds, not after the 30 s command timeout."""
    experiment = load_experiment("planar_p2p_pid")
    foreign = _foreign("/pkm/command/effort", "best_effort")
    try:
        start = time.monotonic()
        result = run_processes(experiment, tmp_path / "bag", external_controllers=("foreign",),
                               timeout_s=60.0)
        elapsed = time.monotonic() - start
    finally:
        foreign.kill()
        foreign.wait()
    assert not result.ok
    assert "command publisher's QoS is incompatible" in result.message, result.message
    assert elapsed < 15.0
