"""``pkm report``, ``pkm replay`` and ``pkm regress`` on a recorded bag, and their one-line
errors for bad input."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from support import PKM, one_line_error, pkm

REPO = Path(__file__).resolve().parents[2]
CONTROLLER = [sys.executable, "-m", "pkm_ros.nodes.controller_node", "--ros-args"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory, module_ros_domain: int) -> Path:
    """A full planar_p2p_pid run, from an experiment file deleted after the run; returns the
    run directory (bag/, metrics.json)."""
    root = tmp_path_factory.mktemp("recorded")
    experiment = root / "my_planar_pid.yaml"
    data = yaml.safe_load((REPO / "config" / "experiments" / "planar_p2p_pid.yaml").read_text())
    data["name"] = "my_planar_pid"
    experiment.write_text(yaml.safe_dump(data))
    out = pkm("run", str(experiment), "--bag", "bag", "--metrics-json", "metrics.json", cwd=root)
    assert out.returncode == 0, out.stderr
    experiment.unlink()
    return root


def test_report_computes_the_run_metrics_from_the_bag_alone(recorded: Path,
                                                            tmp_path: Path) -> None:
    """`pkm report` gives `pkm run`'s metrics exactly, with the experiment file deleted."""
    out = pkm("report", str(recorded / "bag"), "--metrics-json", "r.json", "--plot", "r.png",
              cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "my_planar_pid: planar2dof, pid, 2000 Hz, 400 steps recorded" in out.stdout
    assert "settling_time_ms.x" in out.stdout
    assert "partial" not in out.stdout and "unavailable" not in out.stdout
    assert json.loads((tmp_path / "r.json").read_text()) == \
        json.loads((recorded / "metrics.json").read_text())
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_report_of_a_bag_cut_mid_run_gives_the_metrics_of_its_window(recorded: Path,
                                                                     tmp_path: Path) -> None:
    """The run's first 0.1 s without its end status (a killed recorder's bag): exit 0, the
    partial notice, settling and end-point error missing with reasons, the rest computed."""
    from pkm_ros.bags import open_bag
    from pkm_ros.bags.contents import bag_topics, iter_raw
    from pkm_ros.bags.reader import custom_data

    source, cut = recorded / "bag", tmp_path / "cut"
    with open_bag(cut, "mcap", "none", custom_data(source)) as writer:
        ids = {t.name: writer.add_topic(t.name, t.msgtype) for t in bag_topics(source)
               if t.name != "/diagnostics"}
        for topic, t_ns, raw in iter_raw(source, set(ids)):
            if t_ns <= 100_000_000:
                writer.write(ids[topic], t_ns, raw)
    out = pkm("report", "cut", "--metrics-json", "r.json", "--plot", "r.png", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "200 steps recorded" in out.stdout and "no end-of-run status" in out.stdout
    assert ("partial: the bag covers t = 0-0.1 s of the experiment's duration_s = 0.2 s"
            in out.stdout)
    assert ("unavailable: settling_time_ms needs the record to the end of the run (0.2 s); it "
            "ends at 0.1 s") in out.stdout
    assert "unavailable: endpoint_error_um needs the run's last 10 ms" in out.stdout
    metrics = json.loads((tmp_path / "r.json").read_text())
    full = json.loads((recorded / "metrics.json").read_text())
    assert set(metrics.pop("partial")["unavailable"]) == {"settling_time_ms", "endpoint_error_um"}
    assert set(metrics) == set(full) - {"settling_time_ms", "endpoint_error_um"}
    assert metrics["peak_force_n"] == full["peak_force_n"]  # the peak is during the motion
    assert metrics["rms_joint_error_um"] != full["rms_joint_error_um"]  # over 0-0.1 s only
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_report_falls_back_to_the_experiment_path_then_errors_when_it_is_gone(
        recorded: Path, tmp_path: Path) -> None:
    """Without the embedded copy the recorded file is used; if it is gone: one line, exit 2."""
    bag = tmp_path / "bag"
    shutil.copytree(recorded / "bag", bag)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    custom = meta["rosbag2_bagfile_information"]["custom_data"]
    del custom["pkm/experiment_yaml"]
    custom["pkm/experiment"] = str(REPO / "config" / "experiments" / "planar_p2p_pid.yaml")
    (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))
    out = pkm("report", "bag", "--metrics-json", "r.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert json.loads((tmp_path / "r.json").read_text()) == \
        json.loads((recorded / "metrics.json").read_text())
    custom["pkm/experiment"] = str(tmp_path / "gone.yaml")
    (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))
    out = pkm("report", "bag", cwd=tmp_path)
    assert "gone.yaml no longer exists" in one_line_error(out.returncode, out.stderr)


def test_replay_republishes_the_recorded_bytes_paced_by_bag_time(recorded: Path,
                                                                 ros_domain: int) -> None:
    """Every encoder state comes back byte for byte, with /clock, at bag time / rate."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rosbags.rosbag2 import Reader

    from pkm_interfaces_py import convert, qos
    from pkm_ros.nodes.recorder_node import message_class

    bag = recorded / "bag"
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic in ("/pkm/encoder_state", "/clock")]
        recorded_states = [bytes(raw) for c, _, raw in reader.messages(connections=wanted)
                           if c.topic == "/pkm/encoder_state"]
        clocks = next(c.msgcount for c in wanted if c.topic == "/clock")
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = Node("replay_listener", context=context)
    received: dict[str, list[bytes]] = {"/pkm/encoder_state": [], "/clock": []}
    for topic, msgtype in (("/pkm/encoder_state", convert.JointState),
                           ("/clock", message_class("rosgraph_msgs/msg/Clock"))):
        node.create_subscription(msgtype, topic, received[topic].append, qos.LOOP, raw=True)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        replay = subprocess.Popen([*PKM, "replay", str(bag), "--rate", "0.5", "--topics",
                                   "/pkm/encoder_state", "--wait-subscribers", "2"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  env=dict(os.environ))
        deadline = time.monotonic() + 60
        while (replay.poll() is None or len(received["/pkm/encoder_state"]) <
               len(recorded_states)) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        stdout, stderr = replay.communicate(timeout=10)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert replay.returncode == 0, stderr
    assert received["/pkm/encoder_state"] == recorded_states
    assert len(received["/clock"]) == clocks == 201  # /clock at 1 kHz
    assert f"replayed {len(recorded_states) + clocks} messages on 2 topics" in stdout
    wall = float(stdout.split(" s of bag time in ")[1].split(" s wall")[0])
    assert 0.36 <= wall < 10.0  # 0.2 s of bag time at rate 0.5


def test_replay_of_an_unknown_topic_lists_the_bag_topics(recorded: Path, tmp_path: Path) -> None:
    """An unknown --topics name: one line naming it and the bag's topics, before any node."""
    out = pkm("replay", str(recorded / "bag"), "--topics", "/nope", cwd=tmp_path)
    line = one_line_error(out.returncode, out.stderr)
    assert "topic /nope is not in bag" in line and "/pkm/encoder_state" in line


def test_regress_an_external_controller_found_by_node_name(recorded: Path, tmp_path: Path,
                                                           ros_domain: int) -> None:
    """A controller process already in the graph is driven open-loop: identical, then it exits."""
    controller = subprocess.Popen([*CONTROLLER, "-r", "__node:=my_pid", "-p",
                                   "experiment:=planar_p2p_pid"], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, env=dict(os.environ))
    try:
        out = pkm("regress", str(recorded / "bag"), "--controller", "my_pid", cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == "identical: 400 commands"
        controller.wait(timeout=20)  # our end-of-run status told it the run was over
    finally:
        if controller.poll() is None:
            controller.kill()
    assert controller.returncode == 0


def test_regress_external_keyword_only_publishes_and_listens(recorded: Path, tmp_path: Path,
                                                             ros_domain: int) -> None:
    """`--controller external` drives whatever controller runs in the graph."""
    controller = subprocess.Popen([*CONTROLLER, "-p", "experiment:=planar_p2p_pid",
                                   "-p", "scheme:=pid"], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, env=dict(os.environ))
    try:
        out = pkm("regress", str(recorded / "bag"), "--controller", "external", cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == "identical: 400 commands"
    finally:
        if controller.poll() is None:
            controller.kill()


def test_regress_names_the_first_diverging_stamp_and_exits_1(recorded: Path, tmp_path: Path,
                                                             ros_domain: int) -> None:
    """Another kd changes command 1 onwards (the derivative starts at step 1): exit 1."""
    data = yaml.safe_load((REPO / "config" / "experiments" / "planar_p2p_pid.yaml").read_text())
    gains = yaml.safe_load((REPO / "config" / "controllers" / "planar2dof_pid.yaml").read_text())
    data["controller"] = {"scheme": "pid", "gains": {**gains["gains"], "kd": 401.0}}
    variant = tmp_path / "kd401.yaml"
    variant.write_text(yaml.safe_dump(data))
    out = pkm("regress", str(recorded / "bag"), "--controller", "pid", "--experiment",
              str(variant), cwd=tmp_path)
    assert out.returncode == 1, out.stderr
    line = out.stdout.strip()
    assert line.startswith("differs: ") and " of 400 commands; " in line
    assert "first diverging stamp t = 0.000500 s" in line
    largest = float(line.split("largest difference ")[1].split(" N")[0])
    assert largest > 0.0


def test_regress_refuses_an_experiment_of_another_robot(recorded: Path, tmp_path: Path,
                                                        ros_domain: int) -> None:
    """A planar bag against a VELOCE experiment: one line, exit 2."""
    out = pkm("regress", str(recorded / "bag"), "--controller", "pd", "--experiment",
              "veloce_p2p_pd", cwd=tmp_path)
    line = one_line_error(out.returncode, out.stderr)
    assert "recorded on robot 'planar2dof'" in line and "'veloce'" in line


def _bad_bag(kind: str, recorded: Path, tmp_path: Path) -> Path:
    if kind == "missing":
        return tmp_path / "nope"
    if kind == "not a directory":
        path = tmp_path / "file.txt"
        path.write_text("hello")
        return path
    bag = tmp_path / "bag"
    shutil.copytree(recorded / "bag", bag)
    (mcap,) = bag.glob("*.mcap")
    data = bytearray(mcap.read_bytes())
    if kind == "truncated":
        mcap.write_bytes(data[:len(data) // 2])
    elif kind == "corrupt chunk":  # zeros inside the first chunk's records: a CRC mismatch
        from pkm_ros.bags.recovery import _records

        with open(mcap, "rb") as stream:
            chunk = next(offset for offset, opcode, _ in _records(stream, 8) if opcode == 0x06)
        data[chunk + 2000:chunk + 2400] = bytes(400)
        mcap.write_bytes(data)
    elif kind == "unclosed":
        (bag / "metadata.yaml").unlink()
    return bag


@pytest.mark.parametrize("kind, message", [
    ("missing", "bag not found"), ("not a directory", "is not a rosbag2 bag"),
    ("truncated", "keeps its complete chunks: `python -m pkm_ros.bags.recovery reindex"),
    ("corrupt chunk", "is damaged"),
    ("unclosed", "was not closed"),
])
@pytest.mark.parametrize("command", ["report", "replay", "regress"])
def test_bad_bags_are_one_line_errors(recorded: Path, tmp_path: Path, ros_domain: int, capfd,
                                      command: str, kind: str, message: str) -> None:
    """A missing, non-bag, truncated, corrupt or unclosed bag: one line, exit 2, no traceback
    (for a truncated or unclosed one, saying how to recover it)."""
    from pkm_ros.tools.cli import main

    bag = _bad_bag(kind, recorded, tmp_path)
    extra = ["--controller", "pid"] if command == "regress" else []
    if command == "replay":
        extra = ["--as-fast-as-possible"]
    status = main([command, str(bag), *extra])
    line = one_line_error(status, capfd.readouterr().err)
    assert message in line


def test_regress_with_another_scheme_needs_its_gains(recorded: Path, tmp_path: Path,
                                                     ros_domain: int) -> None:
    """A scheme other than the bag's without --experiment: one line naming both schemes."""
    out = pkm("regress", str(recorded / "bag"), "--controller", "computed_torque", cwd=tmp_path)
    line = one_line_error(out.returncode, out.stderr)
    assert "is for scheme 'pid', not 'computed_torque'" in line
