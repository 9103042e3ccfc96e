"""The recorder names who drove the run: the plant's start waits for DDS to tell the command
publishers' node names, which it learns after their endpoints."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from support import planar_recorder
from trajectory_msgs.msg import JointTrajectory

from pkm_interfaces_py import topics
from pkm_ros.bags.reader import custom_data
from pkm_ros.nodes import recorder_node
from pkm_ros.nodes.common import OK
from pkm_ros.nodes.recorder_node import COMMAND_PUBLISHERS, GATE_SETTLE_S, RecorderNode


@contextlib.contextmanager
def _recorder_and_controller(bag: Path) -> Iterator[tuple[RecorderNode, Node, dict]]:
    """A planar_p2p_pid recorder writing ``bag``, a node ``late_pd`` publishing what its gate
    waits for, and a switch ``names_known`` of what the recorder's graph queries tell."""
    with planar_recorder(bag) as recorder:
        controller = Node("late_pd", context=recorder.context)
        controller.create_publisher(JointState, recorder.command_topic, 10)
        controller.create_publisher(JointTrajectory, topics.REFERENCE_JOINT, 10)
        controller.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        switch = {"names_known": False}
        graph = recorder.get_publishers_info_by_topic

        def as_dds_tells(topic: str) -> list:
            infos = graph(topic)
            if switch["names_known"]:
                return infos
            return [SimpleNamespace(node_name=recorder_node.UNKNOWN_NODE,
                                    qos_profile=info.qos_profile) for info in infos]

        recorder.get_publishers_info_by_topic = as_dds_tells  # type: ignore[method-assign]
        try:
            yield recorder, controller, switch
        finally:
            controller.destroy_node()


def _ready_after(recorder: RecorderNode, wait_s: float) -> bool:
    """Whether the recorder lets the plant start, asked ``wait_s`` after its gate matched."""
    deadline = time.monotonic() + 10.0
    while recorder._matched_since is None or \
            time.monotonic() - recorder._matched_since < wait_s:
        assert time.monotonic() < deadline, "the recorder's gate never matched"
        recorder.on_discovery()
        recorder.ready()
        time.sleep(0.01)
    return recorder.ready()


def _close(recorder: RecorderNode) -> None:
    recorder.run_ended.set_result(OK)
    recorder.close()


def test_the_start_waits_for_the_command_publishers_names(ros_domain: int,
                                                          tmp_path: Path) -> None:
    """Matched and settled but still nameless, the command publisher holds the start; once
    DDS tells its name the start comes and the bag names it."""
    with _recorder_and_controller(tmp_path / "bag") as (recorder, _, switch):
        assert not _ready_after(recorder, GATE_SETTLE_S + 0.3)
        switch["names_known"] = True
        assert recorder.ready()
        _close(recorder)
    assert custom_data(tmp_path / "bag")[COMMAND_PUBLISHERS] == "late_pd"


def test_a_name_that_never_comes_holds_the_start_only_so_long(ros_domain: int, tmp_path: Path,
                                                              monkeypatch) -> None:
    """A command publisher DDS never names lets the run start after COMMAND_NAMES_WAIT_S, and
    the bag names nobody rather than a guess."""
    monkeypatch.setattr(recorder_node, "COMMAND_NAMES_WAIT_S", GATE_SETTLE_S + 0.3)
    with _recorder_and_controller(tmp_path / "bag") as (recorder, _, _switch):
        assert not _ready_after(recorder, GATE_SETTLE_S + 0.1)
        assert _ready_after(recorder, GATE_SETTLE_S + 0.3)
        _close(recorder)
    assert custom_data(tmp_path / "bag")[COMMAND_PUBLISHERS] == ""


def test_a_forward_command_publisher_is_named_too(ros_domain: int, tmp_path: Path) -> None:
    """A publisher of the forward-command topic (Float64MultiArray) is a command publisher
    the bag names as well."""
    with _recorder_and_controller(tmp_path / "bag") as (recorder, controller, switch):
        switch["names_known"] = True
        forward = Node("forward_pd", context=controller.context)
        forward.create_publisher(Float64MultiArray, recorder.forward_topic, 10)
        try:
            assert _ready_after(recorder, GATE_SETTLE_S)
            _close(recorder)
        finally:
            forward.destroy_node()
    assert custom_data(tmp_path / "bag")[COMMAND_PUBLISHERS] == "forward_pd,late_pd"
