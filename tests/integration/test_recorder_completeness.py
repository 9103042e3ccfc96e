"""The recorder checks its bag against the run: missing commands are an error, not silence."""

from __future__ import annotations

import struct
from pathlib import Path
from types import SimpleNamespace

from rclpy.parameter import Parameter

from pkm_ros.bags.reader import custom_data
from pkm_ros.core.experiment import load_experiment
from pkm_ros.nodes.common import OK, ros_context
from pkm_ros.nodes.recorder_node import RECORDING_ERRORS, RecorderNode


def _close_after(bag: Path, steps: int, command_stamps: int) -> list[str]:
    """The errors of a recorder closed after a run of ``steps`` that ended OK, with commands
    recorded for ``command_stamps`` of them."""
    experiment = load_experiment("planar_p2p_pid")
    assert experiment.source is not None
    with ros_context() as context:
        recorder = RecorderNode(context=context, parameter_overrides=[
            Parameter("experiment", value=str(experiment.source)),
            Parameter("bag_path", value=str(bag))])
        try:
            controller = SimpleNamespace(record=None)  # a loop publisher of this process
            recorder.attach(recorder.command_topic, controller)
            for k in range(command_stamps):
                # the recorder reads only the stamp after the CDR encapsulation
                controller.record(b"\x00\x01\x00\x00" + struct.pack("<iI", 0, k) + b"u")
            recorder.run_end_values = {"steps": str(steps)}
            recorder.run_ended.set_result(OK)
            recorder.close()
            return recorder.errors
        finally:
            recorder.destroy_node()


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
