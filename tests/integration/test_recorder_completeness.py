"""The recorder checks its bag against the run: missing commands are an error, not silence."""

from __future__ import annotations

import struct
from pathlib import Path
from types import SimpleNamespace

from support import planar_recorder

from pkm_interfaces_py import topics
from pkm_ros.bags.reader import custom_data
from pkm_ros.core.experiment import load_experiment
from pkm_ros.nodes.common import OK
from pkm_ros.nodes.recorder_node import RECORDING_ERRORS, RecorderNode


def _end_ok(recorder: RecorderNode, steps: int) -> list[str]:
    """Close ``recorder`` after a run of ``steps`` that ended OK; its errors."""
    recorder.run_end_values = {"steps": str(steps)}
    recorder.run_ended.set_result(OK)
    recorder.close()
    return recorder.errors


def _close_after(bag: Path, steps: int, command_stamps: int) -> list[str]:
    """The errors of a recorder closed after a run of ``steps`` that ended OK, with commands
    recorded for ``command_stamps`` of them."""
    with planar_recorder(bag) as recorder:
        controller = SimpleNamespace(record=None)  # a loop publisher of this process
        recorder.attach(recorder.command_topic, controller)
        for k in range(command_stamps):
            # the recorder reads only the stamp after the CDR encapsulation
            controller.record(b"\x00\x01\x00\x00" + struct.pack("<iI", 0, k) + b"u")
        return _end_ok(recorder, steps)


def test_a_run_with_fewer_recorded_commands_than_steps_fails_the_recording(
        ros_domain: int, tmp_path: Path) -> None:
    """A run that ended OK after 10 steps, of which the bag holds commands for 4: the recorder
    reports the gap (and the bag's custom data keeps it)."""
    assert _close_after(tmp_path / "bag", 10, 4) == [
        "/pkm/command/effort: the bag holds commands for 4 of the run's 10 steps"]
    assert "4 of the run's 10 steps" in custom_data(tmp_path / "bag")[RECORDING_ERRORS]


def test_a_complete_run_records_no_error(ros_domain: int, tmp_path: Path) -> None:
    """With a command for every step there is nothing to report."""
    assert _close_after(tmp_path / "bag", 10, 10) == []
    assert RECORDING_ERRORS not in custom_data(tmp_path / "bag")

def _stamped(k: int, period_ns: int) -> bytes:
    """A loop message whose stamp (after the CDR encapsulation) is step ``k``."""
    sec, nanosec = divmod(k * period_ns, 1_000_000_000)
    return b"\x00\x01\x00\x00" + struct.pack("<iI", sec, nanosec) + b"u"


def _record_forward(bag: Path, sequence: list[tuple[str, int]], steps: int) -> list[str]:
    """Hand a recorder encoder states and stampless (Float64MultiArray) commands in the
    order ``sequence`` gives (("state", k) or ("forward", i)), end a run of ``steps`` OK
    and return its errors."""
    period_ns = load_experiment("planar_p2p_pid").period_ns
    with planar_recorder(bag) as recorder:
        plant, controller = SimpleNamespace(record=None), SimpleNamespace(record=None)
        recorder.attach(topics.ENCODER_STATE, plant)
        recorder.attach(recorder.forward_topic, controller)
        for kind, k in sequence:
            if kind == "state":
                plant.record(_stamped(k, period_ns))
            else:
                controller.record(b"\x00\x01\x00\x00" + struct.pack("<id", k, 0.5))
        return _end_ok(recorder, steps)


def _forward_times(bag: Path) -> list[int]:
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections
                       if c.topic == topics.forward_command_topic("effort")]
        return [t for _, t, _ in reader.messages(connections=connections)]


def test_a_stampless_command_is_recorded_at_the_step_it_answers(ros_domain: int,
                                                                tmp_path: Path) -> None:
    """Each Float64MultiArray command is written at the stamp of the state it answers, also
    when it reaches the recorder before that state (over DDS it can): bag times 0, 0.5, 1 ms
    for the answers to states 0, 1, 2 of the 2 kHz stage."""
    sequence = [("state", 0), ("forward", 0), ("forward", 1), ("state", 1), ("state", 2),
                ("forward", 2)]
    errors = _record_forward(tmp_path / "bag", sequence, 2)
    assert _forward_times(tmp_path / "bag") == [0, 500_000, 1_000_000]
    assert not [e for e in errors if "stampless" in e], errors


def test_more_stampless_commands_than_states_fail_the_recording(ros_domain: int,
                                                                tmp_path: Path) -> None:
    """An extra stampless command (one that answered no state: the plant cannot tell it from
    the next answer) is an error of the recording, naming the topic and the counts."""
    sequence = [("state", 0), ("forward", 0), ("forward", 1), ("state", 1), ("forward", 2),
                ("state", 2), ("forward", 3)]
    errors = _record_forward(tmp_path / "bag", sequence, 2)
    assert "/pkm/effort_controller/commands: 4 stampless commands for the run's 3 states" \
        in " | ".join(errors), errors


def test_report_prints_the_recording_errors_and_fails(tmp_path: Path, capsys) -> None:
    """`pkm report` on a bag whose recorder reported missing commands says so, exit 1."""
    import shutil

    import yaml

    from pkm_ros.tools.report import report

    bag = tmp_path / "bag"
    shutil.copytree(Path(__file__).resolve().parents[2] / "bags" / "planar_p2p_pid", bag)
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())
    info = metadata["rosbag2_bagfile_information"]
    info["custom_data"][RECORDING_ERRORS] = "/pkm/command/effort: the bag holds commands for " \
                                            "4 of the run's 10 steps"
    (bag / "metadata.yaml").write_text(yaml.safe_dump(metadata))
    assert report(bag) == 1
    assert "pkm: the bag misses messages: /pkm/command/effort: the bag holds commands for 4 " \
           "of the run's 10 steps" in capsys.readouterr().out
