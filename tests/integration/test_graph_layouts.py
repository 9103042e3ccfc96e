"""The lockstep graph over real topics: both layouts and the pure core agree bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from pkm_ros.bags.reader import read_record
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.simulate import simulate
from pkm_ros.tools.graph import run_composed, run_processes

TASK = ("x", "y")
PER_STEP_TOPICS = ("/clock", "/pkm/encoder_state", "/pkm/command/effort", "/pkm/truth/pose",
                   "/pkm/truth/twist", "/pkm/truth/actuators", "/pkm/reference/joint",
                   "/pkm/reference/task", "/pkm/markers")


def raw_messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """(bag time, serialized bytes) of every message, per topic, in time order."""
    from rosbags.rosbag2 import Reader

    messages: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(bag) as reader:
        for connection, t_ns, data in reader.messages():
            messages.setdefault(connection.topic, []).append((t_ns, bytes(data)))
    return {topic: sorted(values) for topic, values in messages.items()}


def test_composed_processes_and_core_give_identical_encoder_traces(ros_domain: int,
                                                                   tmp_path: Path) -> None:
    """Encoder states, commands and truth poses are bitwise equal in all three loops."""
    experiment = load_experiment("planar_p2p_computed_torque").with_overrides(duration_s=0.1)
    composed = run_composed(experiment, tmp_path / "composed")
    processes = run_processes(experiment, tmp_path / "processes")
    assert composed.ok and processes.ok, (composed.message, processes.message)
    assert composed.steps == processes.steps == 200
    a = read_record(tmp_path / "composed", TASK, "effort")
    b = read_record(tmp_path / "processes", TASK, "effort")
    core = simulate(experiment)
    assert a.encoder.shape == (201, 2)
    assert_array_equal(a.encoder, b.encoder)
    assert_array_equal(a.encoder, core.encoder)
    assert_array_equal(a.command[:-1], b.command[:-1])
    assert_array_equal(a.command[:-1], core.command[:-1])
    assert_array_equal(a.truth_X, core.truth_X)
    assert_array_equal(a.reference_q, core.reference_q)


def test_in_process_recording_holds_what_a_dds_recorder_receives(ros_domain: int,
                                                                  tmp_path: Path) -> None:
    """The composed layout's recorder (handed each message by its publisher) stores the same
    messages, byte for byte, on every loop topic (the decimated /clock and markers included)
    as the processes layout's recorder that subscribes over DDS: nothing lost, nothing
    added."""
    experiment = load_experiment("planar_p2p_computed_torque").with_overrides(duration_s=0.05)
    assert run_composed(experiment, tmp_path / "composed").ok
    assert run_processes(experiment, tmp_path / "processes").ok
    composed, processes = raw_messages(tmp_path / "composed"), raw_messages(tmp_path / "processes")
    assert len(composed["/pkm/encoder_state"]) == 101
    assert len(composed["/pkm/markers"]) == 3  # t = 0, 33.5 ms and the last step (30 Hz)
    for topic in PER_STEP_TOPICS:
        assert composed[topic] == processes[topic], topic
    assert composed["/diagnostics"] == processes["/diagnostics"]


def test_command_delay_parameter_matches_the_core_loop(ros_domain: int, tmp_path: Path,
                                                       write_experiment) -> None:
    """A one-sample command delay set in the experiment gives the core loop's applied efforts."""
    path = write_experiment("planar_p2p_computed_torque", command_delay_steps=1, duration_s=0.05)
    experiment = load_experiment(path)
    result = run_composed(experiment, tmp_path / "bag")
    assert result.ok, result.message
    recorded = read_record(tmp_path / "bag", TASK, "effort")
    core = simulate(experiment)
    assert_array_equal(recorded.effort, core.effort)
    assert_array_equal(recorded.effort[1], np.zeros(2))
    assert_array_equal(recorded.effort[2], np.clip(recorded.command[0], -40, 40))


@pytest.mark.parametrize("name, command_kind", [("stewart_sine_cascade_lag", "voltage"),
                                                ("veloce_p2p_affpd", "effort")])
def test_other_robots_agree_across_layouts(ros_domain: int, tmp_path: Path, name: str,
                                           command_kind: str) -> None:
    """Stewart (voltages, 10 kHz) and VELOCE (torques, 10 kHz) give the core loop's traces."""
    experiment = load_experiment(name).with_overrides(duration_s=0.01)
    robot_tasks = simulate(experiment).task_names
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout)
        assert result.ok and result.steps == 100, (layout, result.message)
    core = simulate(experiment)
    for layout in ("composed", "processes"):
        recorded = read_record(tmp_path / layout, robot_tasks, command_kind)
        assert_array_equal(recorded.encoder, core.encoder)
        assert_array_equal(recorded.command[:-1], core.command[:-1])
        if core.controller_state_names:
            assert_array_equal(recorded.controller_state[:-1], core.controller_state[:-1])


def test_two_controllers_sharing_the_robot_agree_across_layouts(ros_domain: int,
                                                                tmp_path: Path) -> None:
    """planar_open_loop_two_controllers (one node per slider) gives, in both layouts and the
    core loop, the commands and encoder trace of planar_open_loop_force's single controller."""
    experiment = load_experiment("planar_open_loop_two_controllers")
    single = simulate(load_experiment("planar_open_loop_force"))
    core = simulate(experiment)
    assert_array_equal(core.encoder, single.encoder)
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout)
        assert result.ok and result.steps == 100, (layout, result.message)
        recorded = read_record(tmp_path / layout, TASK, "effort")
        assert_array_equal(recorded.encoder, core.encoder)
        assert_array_equal(recorded.command[:-1], core.command[:-1])


def test_impedance_gets_the_force_sensor_over_ros(ros_domain: int, tmp_path: Path) -> None:
    """H-4 impedance control reads the plant's noisy force sensor from its WrenchStamped topic:
    both layouts command what the core loop commands, the bag holds the whole task pose (the
    table angle alpha a PoseStamped cannot carry), and regress replays the recorded wrench."""
    from rosbags.highlevel import AnyReader

    from pkm_ros.tools.regress import regress

    experiment = load_experiment("h4_ellipse_impedance").with_overrides(duration_s=0.05)
    core = simulate(experiment)
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout)
        assert result.ok and result.steps == 50, (layout, result.message)
        recorded = read_record(tmp_path / layout, core.task_names, "effort")
        assert_array_equal(recorded.encoder, core.encoder)
        assert_array_equal(recorded.command[:-1], core.command[:-1])
        assert_array_equal(recorded.truth_X, core.truth_X)
        with AnyReader([tmp_path / layout]) as reader:
            (connection,) = [c for c in reader.connections
                             if c.topic == "/pkm/sensors/wrist/wrench"]
            assert connection.msgtype == "geometry_msgs/msg/WrenchStamped"
            frames = {reader.deserialize(raw, connection.msgtype).header.frame_id
                      for _, _, raw in reader.messages([connection])}
            assert connection.msgcount == 51 and frames == {"table"}
    result = regress(tmp_path / "composed", "impedance")
    assert result.comparison.compared == result.comparison.identical == 50
