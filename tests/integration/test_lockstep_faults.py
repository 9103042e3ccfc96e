"""Lockstep faults act at the receivers in every layout alike: the runs stay bit-identical
to the core loop, and every fault that acted is in the bag."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.testing import assert_array_equal

from pkm_ros.bags.reader import read_record
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.simulate import simulate
from pkm_ros.tools.graph import run_composed, run_processes

TASK = ("x", "y")
FAULTS = [
    {"kind": "drop", "topic": "command", "probability": 0.3, "at_s": 0.01},
    {"kind": "delay", "topic": "state", "steps": 3, "at_s": 0.02, "duration_s": 0.02},
    {"kind": "freeze", "ms": 5.0, "at_s": 0.06},
]


def fault_messages(bag: Path) -> list[tuple[int, str]]:
    """(stamp, text) of every /pkm/faults message, in stamp order."""
    from rosbags.highlevel import AnyReader

    events = []
    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic == "/pkm/faults"]
        for connection, _, data in reader.messages(connections=connections):
            msg = reader.deserialize(data, connection.msgtype)
            events.append((msg.stamp.sec * 10**9 + msg.stamp.nanosec, msg.frame_id))
    return sorted(events)


def test_faulty_runs_agree_across_layouts_and_record_every_fault(ros_domain: int,
                                                                  tmp_path: Path,
                                                                  write_experiment) -> None:
    """A command drop, a state delay and a freeze change the core loop's trace, and the
    composed and processes layouts give that trace bit for bit, with one /pkm/faults message
    per step a fault acted on (as many as the core loop counts)."""
    path = write_experiment("planar_p2p_computed_torque", name="faulty", duration_s=0.1,
                            faults=FAULTS, fault_seed=7)
    experiment = load_experiment(path)
    core = simulate(experiment)
    clean = simulate(load_experiment("planar_p2p_computed_torque").with_overrides(
        duration_s=0.1))
    assert not np.array_equal(core.encoder, clean.encoder)
    assert_array_equal(core.encoder[:21], clean.encoder[:21])  # nothing acts before 10 ms
    events = int(core.status["fault_events"])
    assert events > 0.3 * 180
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout)
        assert result.ok and result.steps == 200, (layout, result.message)
        recorded = read_record(tmp_path / layout, TASK, "effort")
        assert_array_equal(recorded.encoder, core.encoder)
        assert_array_equal(recorded.command[:-1], core.command[:-1])
        assert_array_equal(recorded.effort, core.effort)
        messages = fault_messages(tmp_path / layout)
        assert len(messages) == events, layout
        assert messages[0][0] >= 10_000_000
        texts = {text for _, text in messages}
        assert texts == {"drop command from controller", "delay state to controller by 3 steps",
                         "freeze controller (command held)"}


def test_a_fault_naming_one_of_two_controllers_leaves_the_other_alone(ros_domain: int,
                                                                      tmp_path: Path,
                                                                      write_experiment) -> None:
    """A command drop on one slider's controller of planar_open_loop_two_controllers holds
    only that slider's force; the composed layout gives the core loop's efforts."""
    base = load_experiment("planar_open_loop_two_controllers")
    first = base.controller_specs()[0].name
    path = write_experiment("planar_open_loop_two_controllers", name="one_faulty",
                            faults=[{"kind": "drop", "topic": "command", "probability": 1.0,
                                     "node": first}])
    experiment = load_experiment(path)
    core, clean = simulate(experiment), simulate(base)
    assert_array_equal(core.command, clean.command)  # the controllers' outputs are unchanged
    assert core.actuator_names == ("d1", "d3")  # the first controller owns d1
    assert_array_equal(core.effort[:, 0], np.zeros(len(core.effort)))
    assert np.any(clean.effort[:, 0] != 0.0)
    assert_array_equal(core.effort[:, 1], clean.effort[:, 1])
    result = run_composed(experiment, tmp_path / "bag")
    assert result.ok, result.message
    recorded = read_record(tmp_path / "bag", TASK, "effort")
    assert_array_equal(recorded.effort, core.effort)
    assert {text for _, text in fault_messages(tmp_path / "bag")} == {
        f"drop command from {first}"}
