"""``pkm replay`` over real topics: the recorded QoS offered, every state delivered to a
default-QoS (depth 10) reader with ``--wait-subscribers``, and a reader that stops
acknowledging is a one-line failure, not a silent success."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import PKM, one_line_error, pkm

ENCODER_STATE = "/pkm/encoder_state"
STATES = 401  # planar_p2p_pid: 0.2 s at 2000 Hz, states k = 0..400

# A reader with the default QoS that stops its whole process (DDS threads included) once it
# has taken 20 states: from then on it acknowledges nothing.
STALLING_READER = f"""
import os, signal
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from pkm_interfaces_py import convert
rclpy.init()
node = Node("stalling_reader")
taken = []
def take(raw):
    taken.append(raw)
    if len(taken) == 20:
        os.kill(os.getpid(), signal.SIGSTOP)
node.create_subscription(convert.JointState, "{ENCODER_STATE}", take, QoSProfile(depth=10),
                         raw=True)
print("ready", flush=True)
rclpy.spin(node)
"""


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory, module_ros_domain: int) -> Path:
    """A complete planar_p2p_pid run recorded by ``pkm run --bag`` (401 encoder states; the
    reference bags hold at most 101)."""
    root = tmp_path_factory.mktemp("replay_qos")
    out = pkm("run", "planar_p2p_pid", "--bag", "bag", cwd=root)
    assert out.returncode == 0, out.stderr
    return root / "bag"


def recorded_states(bag: Path) -> list[bytes]:
    """The raw encoder states of the bag, in bag order."""
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic == ENCODER_STATE]
        return [bytes(raw) for _, _, raw in reader.messages(connections=wanted)]


def test_the_bag_holds_401_states(bag: Path) -> None:
    """The fixture is the 401-state run of the issue."""
    assert len(recorded_states(bag)) == STATES


def test_publishers_offer_the_recorded_qos_and_keep_all_with_wait_subscribers(
        bag: Path, ros_domain: int) -> None:
    """Each topic's publisher offers its metadata.yaml offered QoS; with --wait-subscribers
    it is reliable KEEP_ALL with the recorded durability."""
    from rclpy.qos import HistoryPolicy, ReliabilityPolicy

    from pkm_ros.bags.contents import bag_topics
    from pkm_ros.nodes.common import ros_context
    from pkm_ros.tools.replay import ReplayNode

    topics = bag_topics(bag)
    with ros_context() as context:
        recorded = ReplayNode(topics, context=context)
        keeping = ReplayNode(topics, keep_all=True, context=context)
        try:
            for topic in topics:
                (offered,) = topic.qos
                plain = recorded.publishers_by_topic[topic.name].qos_profile
                assert (int(plain.history), plain.depth, int(plain.reliability),
                        int(plain.durability)) == (
                    offered.history.value, offered.depth, offered.reliability.value,
                    offered.durability.value), topic.name
                kept = keeping.publishers_by_topic[topic.name].qos_profile
                assert kept.history == HistoryPolicy.KEEP_ALL, topic.name
                assert kept.reliability == ReliabilityPolicy.RELIABLE, topic.name
                assert int(kept.durability) == offered.durability.value, topic.name
        finally:
            recorded.destroy_node()
            keeping.destroy_node()


@pytest.mark.parametrize("pace, shown", [
    (["--rate", "0.1"], "(rate 0.1, achieved 0.10x"),
    (["--as-fast-as-possible"], "(as fast as possible, achieved "),
])
def test_wait_subscribers_delivers_every_state_to_a_depth_10_reader(
        bag: Path, ros_domain: int, pace: list[str], shown: str) -> None:
    """A plain rclpy subscriber with QoS depth 10 (reliable, volatile) spun in this process
    receives all 401 states, byte for byte, from `pkm replay --wait-subscribers 1` in another
    process, at rate 0.1 and as fast as possible (the issue's 282 and 45 of 401). It takes
    each as it arrives (an EventsExecutor: a SingleThreadedExecutor's one callback per spin
    fell more than its depth of 10 behind on a loaded CI machine, which the README says
    loses messages)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile

    from pkm_interfaces_py import convert

    expected = recorded_states(bag)
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = Node("default_qos_listener", context=context)
    received: list[bytes] = []
    node.create_subscription(convert.JointState, ENCODER_STATE, received.append,
                             QoSProfile(depth=10), raw=True)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    try:
        replay = subprocess.Popen([*PKM, "replay", str(bag), *pace, "--wait-subscribers", "1"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  env=dict(os.environ))
        deadline = time.monotonic() + 120
        while (replay.poll() is None or len(received) < len(expected)) and \
                time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        stdout, stderr = replay.communicate(timeout=30)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert replay.returncode == 0, stderr
    assert f"{len(received)} of {len(expected)}" == f"{STATES} of {STATES}"
    assert received == expected
    assert shown in stdout
    assert "every message acknowledged by its readers" in stdout


def test_a_reader_that_stops_acknowledging_fails_the_replay_in_one_line(
        bag: Path, tmp_path: Path, ros_domain: int) -> None:
    """With --wait-subscribers, a reader stalled mid-replay: exit 2 within the ack timeout,
    one `pkm: error:` line naming the topic, never the success summary."""
    reader = subprocess.Popen([sys.executable, "-c", STALLING_READER], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    try:
        assert reader.stdout is not None and reader.stdout.readline().strip() == "ready"
        start = time.monotonic()
        out = pkm("replay", str(bag), "--rate", "0.1", "--wait-subscribers", "1",
                  "--ack-timeout", "2", cwd=tmp_path, timeout_s=120.0)
        elapsed = time.monotonic() - start
    finally:
        if reader.poll() is None:
            reader.send_signal(signal.SIGCONT)
            reader.kill()
        reader.wait(timeout=30)
    line = one_line_error(out.returncode, out.stderr)
    assert f"a reader of {ENCODER_STATE} did not acknowledge message" in line
    assert "within --ack-timeout 2 s" in line and "not every message was delivered" in line
    assert "replayed" not in out.stdout
    assert elapsed < 60.0
